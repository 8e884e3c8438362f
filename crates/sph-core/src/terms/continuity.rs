//! Continuity equation (Monaghan 1992, eq. 2.17):
//!     d rho_a / dt = sum_b m_b (v_a - v_b) . grad_a W_ab
//! Two-phase runs use the form of Colagrossi & Landrini (2003, eq. 2.5), where
//! the neighbour enters through its volume V_b = m_b / rho_b, so that an air
//! particle next to water does not see the water's thousandfold mass:
//!     d rho_a / dt = rho_a sum_b V_b (v_a - v_b) . grad_a W_ab

use crate::particles::Vec2;

#[inline]
pub fn continuity(m_b: f64, v_ab: &Vec2, grad: &Vec2) -> f64 {
    m_b * v_ab.dot(grad)
}

#[inline]
pub fn continuity_volume(rho_a: f64, m_b: f64, rho_b: f64, v_ab: &Vec2, grad: &Vec2) -> f64 {
    rho_a * (m_b / rho_b) * v_ab.dot(grad)
}
