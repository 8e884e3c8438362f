//! Damping (sponge) zones that absorb the sound waves of the weakly-compressible
//! model at the edges of the domain, so that a small domain can stand for an
//! unbounded sea.
//!
//! Inside a zone the fluid is relaxed towards the reference state, at rest with
//! the hydrostatic Tait density, at a rate that rises smoothly from zero at the
//! zone's inner edge (the standard sponge of computational aeroacoustics,
//! sph-methods.md E.1; DualSPHysics and SPHinXsys damp velocity alone, which
//! removes only the velocity half of an acoustic wave):
//!     dv/dt = -sigma(d) v,   drho/dt = -sigma(d) (rho - rho_ref),
//!     sigma(d) = sigma_max (d / L)^n,
//! with d the depth into the zone and L its width. Each step applies the exact
//! solution over dt (a factor exp(-sigma dt)), which is stable for any sigma.
//! A wave crossing the ramp and back is attenuated by
//! exp(-2 sigma_max L / ((n + 1) c0)); the default sigma_max = 8 c0 / L gives
//! exp(-5.3) = 0.5 % for n = 2, and the default L = 20 h spans several
//! wavelengths of the particle-scale noise.

use crate::config::{Case, Side};
use crate::particles::{Kind, Particles, Vec2};
use rayon::prelude::*;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Zone {
    pub side: Side,
    /// Inner edge coordinate (x for left/right, y for bottom/top).
    pub edge: f64,
    pub width: f64,
    pub sigma_max: f64,
    pub profile: f64,
}

impl Zone {
    /// sigma at a point (0 outside the zone).
    #[inline]
    pub fn sigma(&self, p: &Vec2) -> f64 {
        let d = match self.side {
            Side::Left => self.edge - p.x,
            Side::Right => p.x - self.edge,
            Side::Bottom => self.edge - p.y,
            Side::Top => p.y - self.edge,
        };
        if d <= 0.0 {
            0.0
        } else {
            self.sigma_max * (d / self.width).min(1.0).powf(self.profile)
        }
    }
}

/// The zones of a resolved case, with their defaults filled in.
pub fn zones(case: &Case) -> Vec<Zone> {
    let h = case.h();
    let c0 = case.c0();
    let tank = case.tank();
    case.damping
        .iter()
        .map(|z| {
            let width = z.width.unwrap_or(20.0 * h);
            let edge = match z.side {
                Side::Left => width,
                Side::Right => tank.width - width,
                Side::Bottom => width,
                Side::Top => tank.height - width,
            };
            Zone {
                side: z.side,
                edge,
                width,
                sigma_max: z.strength.unwrap_or(8.0 * c0 / width),
                profile: z.profile,
            }
        })
        .collect()
}

/// Relax the fluid in the zones over one step dt. `rho_ref(k, p)` is the
/// reference density of phase k at a point.
pub fn apply(
    zones: &[Zone],
    pt: &mut Particles,
    dt: f64,
    rho_ref: &(dyn Fn(Kind, &Vec2) -> f64 + Sync),
) {
    if zones.is_empty() {
        return;
    }
    pt.vel
        .par_iter_mut()
        .zip(pt.rho.par_iter_mut())
        .zip(pt.pos.par_iter())
        .zip(pt.kind.par_iter())
        .for_each(|(((v, rho), x), k)| {
            if !k.is_fluid() {
                return;
            }
            let sigma = zones.iter().map(|z| z.sigma(x)).fold(0.0, f64::max);
            if sigma > 0.0 {
                let f = (-sigma * dt).exp();
                *v *= f;
                let r0 = rho_ref(*k, x);
                *rho = r0 + (*rho - r0) * f;
            }
        });
}
