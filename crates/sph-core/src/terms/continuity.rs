//! Continuity equation (Monaghan 1992, eq. 2.17):
//!     d rho_a / dt = sum_b m_b (v_a - v_b) . grad_a W_ab
//! Two-phase runs use the form of Colagrossi & Landrini (2003, eq. 2.5), where
//! the neighbour enters through its volume V_b = m_b / rho_b, so that an air
//! particle next to water does not see the water's thousandfold mass:
//!     d rho_a / dt = rho_a sum_b V_b (v_a - v_b) . grad_a W_ab
//! Across the interface v_b is replaced by the velocity of the acoustic Riemann
//! problem between the pair (Rezavand, Zhang & Hu 2020, eq. 17),
//!     v* = (Z_a v_a + Z_b v_b) / (Z_a + Z_b),   Z = rho c,
//!     d rho_a / dt += 2 rho_a V_b (v_a - v*) . grad_a W_ab
//! (within one phase v* = (v_a + v_b) / 2 and this is the line above). The water
//! then sees its own velocity there: air flowing past a spray droplet no longer
//! rarefies it (a droplet in the cavity halved its density and stopped the run),
//! and the air sees the water as a wall moving with the water.

use crate::particles::Vec2;

#[inline]
pub fn continuity(m_b: f64, v_ab: &Vec2, grad: &Vec2) -> f64 {
    m_b * v_ab.dot(grad)
}

#[inline]
pub fn continuity_volume(rho_a: f64, m_b: f64, rho_b: f64, v_ab: &Vec2, grad: &Vec2) -> f64 {
    rho_a * (m_b / rho_b) * v_ab.dot(grad)
}

#[inline]
#[allow(clippy::too_many_arguments)]
pub fn continuity_interface(
    rho_a: f64,
    m_b: f64,
    rho_b: f64,
    z_a: f64,
    z_b: f64,
    v_ab: &Vec2,
    grad: &Vec2,
) -> f64 {
    // v_a - v* = Z_b (v_a - v_b) / (Z_a + Z_b)
    2.0 * rho_a * (m_b / rho_b) * (z_b / (z_a + z_b)) * v_ab.dot(grad)
}
