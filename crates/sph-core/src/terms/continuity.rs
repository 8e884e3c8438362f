//! Continuity equation (Monaghan 1992, eq. 2.17):
//!     d rho_a / dt = sum_b m_b (v_a - v_b) . grad_a W_ab

use crate::particles::Vec2;

#[inline]
pub fn continuity(m_b: f64, v_ab: &Vec2, grad: &Vec2) -> f64 {
    m_b * v_ab.dot(grad)
}
