//! Symmetric pressure gradient (Monaghan 1992, eq. 3.3), which conserves linear
//! and angular momentum pairwise:
//!     dv_a/dt = - sum_b m_b (p_a + p_b) / (rho_a rho_b) grad_a W_ab

use crate::particles::Vec2;

#[inline]
pub fn pressure(m_b: f64, p_a: f64, p_b: f64, rho_a: f64, rho_b: f64, grad: &Vec2) -> Vec2 {
    grad * (-m_b * (p_a + p_b) / (rho_a * rho_b))
}
