//! Symmetric pressure gradient (Monaghan 1992, eq. 3.3), which conserves linear
//! and angular momentum pairwise:
//!     dv_a/dt = - sum_b m_b (p_a + p_b) / (rho_a rho_b) grad_a W_ab
//!             = - (1 / rho_a) sum_b V_b (p_a + p_b) grad_a W_ab
//! The second line is the two-phase form of Colagrossi & Landrini (2003): the
//! neighbour enters through its volume, so the same term holds across an
//! air-water interface (a uniform pressure gives no force wherever
//! sum_b V_b grad W vanishes, whichever phase the neighbours are).

use crate::particles::Vec2;

#[inline]
pub fn pressure(m_b: f64, p_a: f64, p_b: f64, rho_a: f64, rho_b: f64, grad: &Vec2) -> Vec2 {
    grad * (-m_b * (p_a + p_b) / (rho_a * rho_b))
}

/// The pressure term of a pair across the air-water interface, with the
/// density-weighted inter-particle pressure of Hu & Adams (2006) and Adami, Hu &
/// Adams (2013, eq. 6) in place of (p_a + p_b) / 2:
///     p_ab = (rho_b p_a + rho_a p_b) / (rho_a + rho_b),
///     dv_a/dt = - sum_b m_b 2 p_ab / (rho_a rho_b) grad_a W_ab
/// For a density ratio of 1000, p_ab is the air's pressure seen from either side
/// (as is Rezavand et al.'s 2020 acoustic Riemann pressure with one sound speed,
/// whose impedance weights are then the densities). The water's hydrostatic
/// gradient then no longer reaches the air through the kernel (which would
/// accelerate it by rho_w g / rho_a), and the water feels the air as a surface
/// at the air's pressure. Still symmetric in a and b: momentum is conserved.
#[inline]
pub fn interface(m_b: f64, p_a: f64, p_b: f64, rho_a: f64, rho_b: f64, grad: &Vec2) -> Vec2 {
    let p_ab = (rho_b * p_a + rho_a * p_b) / (rho_a + rho_b);
    grad * (-m_b * 2.0 * p_ab / (rho_a * rho_b))
}
