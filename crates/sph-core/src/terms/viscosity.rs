//! Viscous terms.

use crate::particles::Vec2;

/// Laminar viscosity (Morris, Fox & Zhu 1997 in the form of Lo & Shao 2002):
///     dv_a/dt = sum_b m_b 4 nu / (rho_a + rho_b) (r_ab . grad_a W_ab) / (r^2 + eta^2) v_ab
/// With rho_a = rho_b this is Morris' sum m_b (mu_a + mu_b)/(rho_a rho_b) ..., whose
/// continuum limit is nu laplacian(v). (A factor 2 nu in place of 4 nu would give half
/// the physical viscosity.) eta^2 = 0.01 h^2 keeps r -> 0 finite.
/// `inv_den` = 1 / ((rho_a + rho_b) (r^2 + eta^2)), which the artificial term
/// shares: one division per pair serves both.
#[inline]
pub fn laminar(m_b: f64, nu: f64, r_ab: &Vec2, v_ab: &Vec2, grad: &Vec2, inv_den: f64) -> Vec2 {
    v_ab * (m_b * 4.0 * nu * r_ab.dot(grad) * inv_den)
}

/// Monaghan (1992) artificial viscosity, active for approaching pairs only:
///     Pi_ab = -alpha c0 mu_ab / rho_mean,  mu_ab = h v_ab . r_ab / (r^2 + eta^2)  (v_ab . r_ab < 0)
///     dv_a/dt = - sum_b m_b Pi_ab grad_a W_ab
/// Its equivalent kinematic viscosity in 2D is alpha h c0 / 8.
/// `inv_den` = 1 / ((rho_a + rho_b) (r^2 + eta^2)), as for [`laminar`].
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn artificial(
    m_b: f64,
    alpha: f64,
    c0: f64,
    h: f64,
    r_ab: &Vec2,
    v_ab: &Vec2,
    grad: &Vec2,
    inv_den: f64,
) -> Vec2 {
    // Only approaching pairs (v_ab . r_ab < 0) are damped. Clamped rather than
    // branched on: half the pairs approach, in no pattern a branch predictor
    // can learn, and the mispredicted branch cost the dam break 12 % of its step.
    let vr = v_ab.dot(r_ab).min(0.0);
    // Pi_ab with rho_mean = (rho_a + rho_b) / 2.
    let pi = -2.0 * alpha * c0 * h * vr * inv_den;
    grad * (-m_b * pi)
}

/// Laminar viscosity valid across phases (Morris, Fox & Zhu 1997, with the
/// inter-particle harmonic viscosity of Hu & Adams 2006):
///     dv_a/dt = sum_b m_b 2 mu_ab / (rho_a rho_b) (r_ab . grad_a W_ab) / (r^2 + eta^2) v_ab,
///     mu_ab = 2 mu_a mu_b / (mu_a + mu_b)
/// Within one phase (mu = rho0 nu) it is `laminar` to O(drho / rho); at an
/// air-water pair the harmonic mean keeps the air's small viscosity, where the
/// arithmetic mean would give the air fifty times its own.
#[inline]
pub fn laminar_mu(
    m_b: f64,
    mu_ab: f64,
    rho_a: f64,
    rho_b: f64,
    r_ab: &Vec2,
    v_ab: &Vec2,
    grad: &Vec2,
    eta2: f64,
) -> Vec2 {
    let r2 = r_ab.norm_squared();
    v_ab * (m_b * 2.0 * mu_ab * r_ab.dot(grad) / ((rho_a * rho_b) * (r2 + eta2)))
}

/// The harmonic mean 2 mu_a mu_b / (mu_a + mu_b) (0 when both vanish).
#[inline]
pub fn harmonic(mu_a: f64, mu_b: f64) -> f64 {
    let s = mu_a + mu_b;
    if s > 0.0 {
        2.0 * mu_a * mu_b / s
    } else {
        0.0
    }
}
