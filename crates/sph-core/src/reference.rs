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

/// The free-fall drop test of Zhao, Faltinsen & Aarsnes (1996, 21st Symp. Naval
/// Hydrodynamics, Fig. 15): a 30 deg wedge of breadth 0.50 m with knuckles and
/// vertical sides, on a 1.0 m long rig of 241 kg, entering at 6.15 m/s. The
/// figures were read by eye from the paper's figure (wedge.md; +-0.05 m/s and
/// +-250 N on the 0.20 m force-measuring section).
pub mod zhao1996 {
    /// Rig mass per metre of span (kg/m).
    pub const MASS: f64 = 241.0;
    /// Entry speed at first contact (m/s).
    pub const SPEED: f64 = 6.15;
    /// Length of the force-measuring section (m): force per metre = F / 0.2.
    pub const SECTION: f64 = 0.20;
    /// Measured drop velocity: (t s, V m/s, downward).
    pub const VELOCITY: [(f64, f64); 11] = [
        (0.0, 6.15),
        (0.0025, 6.14),
        (0.005, 6.08),
        (0.0075, 5.97),
        (0.010, 5.80),
        (0.0125, 5.58),
        (0.015, 5.35),
        (0.0175, 5.15),
        (0.020, 5.02),
        (0.0225, 4.94),
        (0.025, 4.90),
    ];
    /// Measured vertical force on the 0.2 m section, and the paper's fully
    /// nonlinear 2D solution with the measured velocity: (t s, F N, F_2D N).
    pub const SECTION_FORCE: [(f64, f64, f64); 12] = [
        (0.0, 0.0, 0.0),
        (0.0025, 1400.0, 1400.0),
        (0.005, 2800.0, 2850.0),
        (0.0075, 3900.0, 4200.0),
        (0.010, 4500.0, 5500.0),
        (0.0125, 4900.0, 6200.0),
        (0.0145, 5150.0, 6550.0),
        (0.0155, 5100.0, 6650.0),
        (0.0175, 3700.0, 5000.0),
        (0.020, 2600.0, 3500.0),
        (0.0225, 2300.0, 3100.0),
        (0.025, 1900.0, 2800.0),
    ];

    /// Linear interpolation at t in a table of `n` points (t_k, y_k), held
    /// constant outside it.
    fn interp(t: f64, n: usize, at: impl Fn(usize) -> (f64, f64)) -> f64 {
        let k = (1..n - 1).find(|&k| at(k).0 > t).unwrap_or(n - 1);
        let ((t0, y0), (t1, y1)) = (at(k - 1), at(k));
        let s = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
        y0 + s * (y1 - y0)
    }

    /// Measured force per metre of span at t (N/m), linear between the points.
    pub fn force_per_metre(t: f64) -> f64 {
        let f = |k: usize| (SECTION_FORCE[k].0, SECTION_FORCE[k].1 / SECTION);
        interp(t, SECTION_FORCE.len(), f)
    }

    /// The paper's nonlinear 2D force per metre at t (N/m).
    pub fn force_2d_per_metre(t: f64) -> f64 {
        let f = |k: usize| (SECTION_FORCE[k].0, SECTION_FORCE[k].2 / SECTION);
        interp(t, SECTION_FORCE.len(), f)
    }

    /// Measured velocity at t (m/s, downward).
    pub fn velocity(t: f64) -> f64 {
        interp(t, VELOCITY.len(), |k| VELOCITY[k])
    }

    /// The velocity a strictly 2D body of 241 kg/m would have under the measured
    /// section force per metre and gravity: V(t) = V0 + g t - (1/M) int F dt.
    /// The rig itself slows less (its 0.4 m dummy sections at the ends feel less
    /// than the middle section), so this is the 2D-consistent reference; the two
    /// differ by 0.18 m/s at 25 ms.
    pub fn velocity_2d_from_measured_force(t: f64, g: f64) -> f64 {
        let n = 2000;
        let h = t / n as f64;
        let impulse: f64 = (0..n)
            .map(|i| {
                0.5 * h * (force_per_metre(i as f64 * h) + force_per_metre((i + 1) as f64 * h))
            })
            .sum();
        SPEED + g * t - impulse / MASS
    }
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

#[cfg(test)]
mod drop_tests {
    use super::zhao1996 as z;

    /// The digitised figures hang together: the rig's measured deceleration,
    /// M (g - dV/dt) per metre, is within 25 % of the measured section force per
    /// metre around the peak (the rig's ends feel less, so it is smaller), and
    /// the 2D velocity from that force ends 0.1 to 0.3 m/s below the measured one.
    #[test]
    fn drop_test_figures_are_consistent() {
        for t in [0.010, 0.0125, 0.015] {
            let dvdt = (z::velocity(t + 0.0025) - z::velocity(t - 0.0025)) / 0.005;
            let rig = z::MASS * (9.81 - dvdt);
            let ratio = rig / z::force_per_metre(t);
            assert!((0.75..1.0).contains(&ratio), "t = {t}: rig/section {ratio}");
        }
        let gap = z::velocity(0.025) - z::velocity_2d_from_measured_force(0.025, 9.81);
        assert!((0.1..0.3).contains(&gap), "2D velocity gap {gap}");
        assert_eq!(z::velocity(0.0), 6.15);
        assert!((z::force_2d_per_metre(0.0155) - 33250.0).abs() < 1e-9);
    }
}
