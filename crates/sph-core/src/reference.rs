//! Reference solutions for a symmetric wedge entering calm water at constant
//! speed V without gravity (shared/reference/wedge.md). Coordinates: z up,
//! z = 0 at the undisturbed surface, keel at z = -V t; Cp = p / (rho V^2 / 2);
//! xi = x / c across the wetted half-width c; kappa = pi / (2 tan beta).
//! On the face, z/(V t) = -1 + (pi/2) xi (Wagner's wetted width, c = kappa V t).

use std::f64::consts::{FRAC_PI_2, PI};

/// kappa = pi / (2 tan beta), beta in degrees.
pub fn kappa(beta_deg: f64) -> f64 {
    FRAC_PI_2 / beta_deg.to_radians().tan()
}

/// Wagner's wetted half-width c = kappa V t (Wagner 1932).
pub fn wetted_half_width(beta_deg: f64, v: f64, t: f64) -> f64 {
    kappa(beta_deg) * v * t
}

/// z/(V t) on the wedge face at xi = x/c.
pub fn z_over_vt(xi: f64) -> f64 {
    -1.0 + FRAC_PI_2 * xi
}

/// xi = x/c at z/(V t) on the wedge face.
pub fn xi_of(z_over_vt: f64) -> f64 {
    (z_over_vt + 1.0) / FRAC_PI_2
}

/// Linear Wagner pressure on the equivalent flat plate: Cp = 2 kappa / sqrt(1 - xi^2).
pub fn cp_wagner(beta_deg: f64, xi: f64) -> f64 {
    2.0 * kappa(beta_deg) / (1.0 - xi * xi).sqrt()
}

/// Wagner's outer solution with the quadratic Bernoulli term:
/// Cp = 2 kappa / sqrt(1 - xi^2) - xi^2 / (1 - xi^2).
pub fn cp_outer_quadratic(beta_deg: f64, xi: f64) -> f64 {
    cp_wagner(beta_deg, xi) - xi * xi / (1.0 - xi * xi)
}

/// Korobkin's modified Logvinovich model, symmetric wedge, constant V:
/// Cp = 2 kappa / sqrt(1 - xi^2) - 1 - xi^2 cos^2(beta) / (1 - xi^2).
pub fn cp_mlm(beta_deg: f64, xi: f64) -> f64 {
    let c2 = beta_deg.to_radians().cos().powi(2);
    cp_wagner(beta_deg, xi) - 1.0 - xi * xi * c2 / (1.0 - xi * xi)
}

/// The jet-root (inner solution) maximum, Cp = kappa^2: an upper bound on the peak.
pub fn cp_max_jet_root(beta_deg: f64) -> f64 {
    kappa(beta_deg).powi(2)
}

/// Peak of the outer + quadratic solution: Cp = 1 + kappa^2 at xi = sqrt(1 - 1/kappa^2).
pub fn outer_quadratic_peak(beta_deg: f64) -> (f64, f64) {
    let k = kappa(beta_deg);
    ((1.0 - 1.0 / (k * k)).sqrt(), 1.0 + k * k)
}

/// Peak of the modified Logvinovich pressure, found on a fine grid: (xi, Cp).
pub fn mlm_peak(beta_deg: f64) -> (f64, f64) {
    (1..100_000)
        .map(|i| {
            let xi = i as f64 / 100_000.0;
            (xi, cp_mlm(beta_deg, xi))
        })
        .fold((0.0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a })
}

/// The similarity solution's peak at 30 deg (Zhao & Faltinsen 1993; Faltinsen 2005
/// Table 8.3): (z/(V t), Cp).
pub const SIMILARITY_30DEG_PEAK: (f64, f64) = (0.4243, 6.93);

/// Linear Wagner force per unit span, both sides: F/(rho V^3 t) = pi^3 / (4 tan^2 beta).
pub fn force_coefficient_wagner(beta_deg: f64) -> f64 {
    PI.powi(3) / (4.0 * beta_deg.to_radians().tan().powi(2))
}

/// Modified Logvinovich force per unit span, F/(rho V^3 t): the pressure
/// (negative values clipped to zero) integrated over -c < x < c.
pub fn force_coefficient_mlm(beta_deg: f64) -> f64 {
    // F = (rho V^2 / 2) c int_{-1}^{1} Cp dxi, with c = kappa V t.
    let n = 200_000;
    let integral: f64 = (0..n)
        .map(|i| {
            let xi = (i as f64 + 0.5) / n as f64;
            cp_mlm(beta_deg, xi).max(0.0) / n as f64
        })
        .sum::<f64>()
        * 2.0;
    0.5 * kappa(beta_deg) * integral
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed forms against the values in wedge.md.
    #[test]
    fn closed_forms_match_the_reference_sheet() {
        assert!((cp_max_jet_root(30.0) - 7.40).abs() < 0.005);
        assert!((force_coefficient_wagner(30.0) - 23.26).abs() < 0.01);
        // Keel Cp = 2 kappa = 5.44 at 30 deg, inside the sheet's 4.5 to 5.5 range of the
        // nonlinear forms once the -1 of MLM is taken: 4.44.. 5.44.
        assert!((cp_wagner(30.0, 0.0) - 5.441).abs() < 0.001);
        let f = force_coefficient_mlm(30.0);
        assert!((13.0..18.0).contains(&f), "MLM force coefficient {f}");
        let (xi, cp) = outer_quadratic_peak(30.0);
        assert!((cp_outer_quadratic(30.0, xi) - cp).abs() < 1e-9);
        assert!((z_over_vt(xi_of(0.4243)) - 0.4243).abs() < 1e-12);
        // The similarity peak lies 3 to 7 % below the jet-root bound.
        let ratio = SIMILARITY_30DEG_PEAK.1 / cp_max_jet_root(30.0);
        assert!((0.93..0.97).contains(&ratio));
    }
}
