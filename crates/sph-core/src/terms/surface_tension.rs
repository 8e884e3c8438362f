//! Surface tension at the air-water interface: the continuum surface force of
//! Brackbill, Kothe & Zemach (1992) in the SPH form of Morris (2000), with the
//! colour function c = 1 in water, 0 in air:
//!     n_a = sum_b V_b (c_b - c_a) grad_a W_ab               (n = grad c)
//!     kappa_a = - div(n / |n|)
//!             = - 2 sum_b V_b (nh_b - nh_a) . grad_a W_ab / sum_b V_b |r_ab| |grad_a W_ab|
//! (the normalised divergence of Adami, Hu & Adams 2010, eq. 12: exact for a
//! circle on a truncated support; only particles with a well-defined normal,
//! |n| h > 0.01, enter the sum), and the force per volume, towards the centre of
//! curvature (a bubble, kappa = -1/R, is squeezed),
//!     f_a = sigma kappa_a n_a,   dv_a/dt = f_a 2 / (rho_w + rho_air)
//! The density-weighted share of Brackbill et al. (their eq. 43, the force
//! scaled by 2 rho_a / (rho_w + rho_air)) gives both phases the same
//! acceleration across the interface: without it the air side, a thousand
//! times lighter, would be flung off.

use crate::particles::Vec2;

/// One pair's contribution to the colour gradient of a.
#[inline]
pub fn normal_pair(v_b: f64, c_a: f64, c_b: f64, grad: &Vec2) -> Vec2 {
    grad * (v_b * (c_b - c_a))
}

/// One pair's contributions to the curvature's numerator and denominator.
#[inline]
pub fn curvature_pair(v_b: f64, nh_a: &Vec2, nh_b: &Vec2, r: f64, grad: &Vec2) -> (f64, f64) {
    (v_b * (nh_b - nh_a).dot(grad), v_b * r * grad.norm())
}
