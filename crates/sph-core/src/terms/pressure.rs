//! Symmetric pressure gradient (Monaghan 1992, eq. 3.3), which conserves linear
//! and angular momentum pairwise:
//!     dv_a/dt = - sum_b m_b (p_a + p_b) / (rho_a rho_b) grad_a W_ab
//!             = - (1 / rho_a) sum_b V_b (p_a + p_b) grad_a W_ab
//! The second line is the two-phase form of Colagrossi & Landrini (2003): the
//! neighbour enters through its volume, so the same term holds across an
//! air-water interface (a uniform pressure gives no force wherever
//! sum_b V_b grad W vanishes, whichever phase the neighbours are).

use crate::particles::Vec2;

/// `inv_rho_ab` = 1 / (rho_a rho_b), from per-particle inverse densities, so
/// the pair needs no division (with the viscous terms' shared division, 4 %
/// of the dam break's step: 496 against 515 ns per particle-step).
#[inline]
pub fn pressure(m_b: f64, p_a: f64, p_b: f64, inv_rho_ab: f64, grad: &Vec2) -> Vec2 {
    grad * (-m_b * (p_a + p_b) * inv_rho_ab)
}

/// The pressure term of a pair across the air-water interface, with the
/// interface pressure of the linearised (acoustic) Riemann problem between the
/// two particles (Rezavand, Zhang & Hu 2020, JCP 402:109092, eq. 16), in place
/// of (p_a + p_b) / 2:
///     p* = (Z_b p_a + Z_a p_b) / (Z_a + Z_b),   Z = rho c (acoustic impedance)
///     dv_a/dt = - sum_b m_b 2 p* / (rho_a rho_b) grad_a W_ab
/// With one sound speed for both phases this is the density-weighted pair
/// pressure of Hu & Adams (2006). For water and air, Z_w / Z_a is 80 to 800, and
/// p* is the air's pressure seen from either side: the water's hydrostatic
/// gradient no longer reaches the air through the kernel (which would
/// accelerate it by rho_w g / rho_a), and the water feels the air as a surface
/// at the air's pressure. Symmetric in a and b: momentum is conserved.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn interface(
    m_b: f64,
    p_a: f64,
    p_b: f64,
    rho_a: f64,
    rho_b: f64,
    z_a: f64,
    z_b: f64,
    grad: &Vec2,
) -> Vec2 {
    let p_star = (z_b * p_a + z_a * p_b) / (z_a + z_b);
    grad * (-m_b * 2.0 * p_star / (rho_a * rho_b))
}
