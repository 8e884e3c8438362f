//! Tait equation of state (Batchelor 1967; Monaghan 1994):
//!     p = B [(rho / rho0)^gamma - 1],   B = rho0 c0^2 / gamma.
//! With c0 at least ten times the fastest flow speed, density varies by about 1 %
//! (Monaghan 1994), which is what makes the fluid "weakly" compressible.

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tait {
    pub rho0: f64,
    pub c0: f64,
    pub gamma: f64,
    /// B = rho0 c0^2 / gamma.
    pub b: f64,
}

impl Tait {
    pub fn new(rho0: f64, c0: f64, gamma: f64) -> Self {
        Tait {
            rho0,
            c0,
            gamma,
            b: rho0 * c0 * c0 / gamma,
        }
    }

    #[inline]
    pub fn pressure(&self, rho: f64) -> f64 {
        let r = rho / self.rho0;
        // gamma = 7 (water, the default) by multiplication: powf costs ten times more.
        let rg = if self.gamma == 7.0 {
            let r3 = r * r * r;
            r3 * r3 * r
        } else {
            r.powf(self.gamma)
        };
        self.b * (rg - 1.0)
    }

    /// The inverse: rho(p) = rho0 (1 + p/B)^(1/gamma). Pressures at or below -B
    /// (a vacuum) are clamped to a tiny positive density.
    #[inline]
    pub fn density(&self, p: f64) -> f64 {
        let x = (1.0 + p / self.b).max(1e-6);
        self.rho0 * x.powf(1.0 / self.gamma)
    }

    /// Local sound speed c = c0 (rho/rho0)^((gamma-1)/2).
    #[inline]
    pub fn sound_speed(&self, rho: f64) -> f64 {
        self.c0 * (rho / self.rho0).powf(0.5 * (self.gamma - 1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip() {
        let eos = Tait::new(1000.0, 50.0, 7.0);
        for rho in [980.0, 999.0, 1000.0, 1003.5, 1020.0] {
            let p = eos.pressure(rho);
            assert!((eos.density(p) - rho).abs() < 1e-9 * rho, "rho {rho}");
        }
        assert_eq!(eos.pressure(1000.0), 0.0);
        assert!((eos.b - 1000.0 * 2500.0 / 7.0).abs() < 1e-9);
    }

    #[test]
    fn linear_limit_is_c0_squared() {
        // dp/drho at rho0 equals c0^2.
        let eos = Tait::new(1000.0, 40.0, 7.0);
        let e = 1e-4;
        let slope = (eos.pressure(1000.0 + e) - eos.pressure(1000.0 - e)) / (2.0 * e);
        assert!((slope - 1600.0).abs() < 1e-3, "{slope}");
        assert!((eos.sound_speed(1000.0) - 40.0).abs() < 1e-12);
    }
}
