//! XSPH position correction (Monaghan 1989):
//!     dx_a/dt = v_a - eps sum_b m_b v_ab / rho_ab W_ab,   rho_ab = (rho_a + rho_b)/2
//! This returns one pair's contribution to the sum (without -eps).

use crate::particles::Vec2;

#[inline]
pub fn xsph(m_b: f64, rho_a: f64, rho_b: f64, v_ab: &Vec2, w: f64) -> Vec2 {
    v_ab * (m_b * w / (0.5 * (rho_a + rho_b)))
}
