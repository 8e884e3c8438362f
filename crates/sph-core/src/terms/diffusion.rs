//! Density diffusion (delta-SPH), added to the continuity equation:
//!     d rho_a/dt += delta h c0 sum_b psi_ab . grad_a W_ab V_b,   V_b = m_b / rho_b
//! Molteni & Colagrossi (2009): psi_ab = 2 (rho_a - rho_b) r_ab / (r^2 + eta^2).
//! Fourtakas et al. (2019) subtract the hydrostatic density difference
//!     rho^H_ab = rho0 [(1 + rho0 g.r_ab / B)^(1/gamma) - 1]
//! so that a still, stratified column is an equilibrium of the term. Applied
//! between fluid particles of one phase only.

use crate::particles::Vec2;

/// Molteni & Colagrossi pair term; `drho_h` is the hydrostatic part to remove
/// (0 for the plain form): rho_a - rho_b - drho_h.
#[inline]
pub fn molteni(
    delta_h_c0: f64,
    rho_a: f64,
    rho_b: f64,
    drho_h: f64,
    m_b: f64,
    r_ab: &Vec2,
    grad: &Vec2,
    eta2: f64,
) -> f64 {
    let r2 = r_ab.norm_squared();
    2.0 * delta_h_c0 * (rho_a - rho_b - drho_h) * r_ab.dot(grad) / (r2 + eta2) * (m_b / rho_b)
}

/// Hydrostatic density difference rho^H_a - rho^H_b for the Fourtakas form, from the
/// Tait law with pressure rho0 g_depth: with g pointing down, a lower particle is denser.
/// `g_dot_rab` = g . (r_a - r_b); `rho0_over_b` = rho0 / B.
#[inline]
pub fn hydrostatic_difference(rho0: f64, gamma: f64, rho0_over_b: f64, g_dot_rab: f64) -> f64 {
    // Hydrostatics: p_a - p_b = rho0 g . r_ab; Tait inverted about rho0.
    let x = 1.0 + rho0_over_b * g_dot_rab;
    rho0 * (x.max(1e-6).powf(1.0 / gamma) - 1.0)
}
