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
//!
//! Relaxing to rest also stops the slow flow that a body drives through the
//! whole sea (the displacement flow of a wedge decays like 1/r in 2D): the
//! zones then act as a nearer wall. With `relax_to = "mean"` the velocity
//! relaxes instead towards the particle's own running mean,
//!     dm/dt = (v - m) / tau,     dv/dt = -sigma(d) (v - m),
//! so that what changes faster than tau (sound) is damped and the slow flow
//! passes, while the density still relaxes to the reference (the zone absorbs
//! the volume the body displaces). This is the idea of relaxing towards a
//! running local mean at an open boundary (Negi, Ramachandran & Haftu 2020,
//! CMAME 372:113119), applied here as a sponge. Measured on the wedge
//! (scripts/wedge_domain.py, dx = 5 mm): a sea half as wide and deep as the
//! reference gives a force history within 1.2 % of it with tau = end/8 = 1.8 ms
//! (3.4 % at 1 ms, 3.1 % at 5 ms), against 6.5 % with zones relaxing to rest.
//! A pulse with no flow behind it is absorbed less (R_p 0.06 at tau = 10 ms
//! against 0.003 at rest): a unipolar pulse carries slow content that the
//! mean follows. So rest stays the default, and a case with a moving body
//! asks for the mean.

use crate::config::{Case, RelaxTo, Side};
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
    /// Time constant of the running mean the velocity relaxes to (s); None: rest.
    pub mean_time: Option<f64>,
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
                mean_time: match z.relax_to {
                    RelaxTo::Rest => None,
                    RelaxTo::Mean => Some(z.mean_time.unwrap_or(case.end_time() / 8.0)),
                },
            }
        })
        .collect()
}

/// The time constant of the running mean, if a zone relaxes to it (validation
/// makes all such zones share one).
pub fn mean_time(zones: &[Zone]) -> Option<f64> {
    zones.iter().find_map(|z| z.mean_time)
}

/// Relax the fluid in the zones over one step dt. `rho_ref(k, p)` is the
/// reference density of phase k at a point. With a running mean, first bring
/// every fluid particle's mean (`pt.vmean`) up to this step's velocity, by the
/// exact factor of dm/dt = (v - m)/tau over dt.
pub fn apply(
    zones: &[Zone],
    pt: &mut Particles,
    dt: f64,
    rho_ref: &(dyn Fn(Kind, &Vec2) -> f64 + Sync),
) {
    if zones.is_empty() {
        return;
    }
    if let Some(tau) = mean_time(zones) {
        let w = 1.0 - (-dt / tau).exp();
        pt.vmean
            .par_iter_mut()
            .zip(pt.vel.par_iter())
            .for_each(|(m, v)| *m += (v - *m) * w);
    }
    let (pos, kind, mean) = (&pt.pos, &pt.kind, &pt.vmean);
    relax(
        zones,
        &mut pt.vel,
        &mut pt.rho,
        pos,
        kind,
        mean,
        dt,
        rho_ref,
    );
    // The Verlet scheme's second chain is relaxed alike, or its next step
    // would restore what the zone took out.
    if !pt.vel_prev.is_empty() {
        relax(
            zones,
            &mut pt.vel_prev,
            &mut pt.rho_prev,
            pos,
            kind,
            mean,
            dt,
            rho_ref,
        );
    }
}

/// Relax velocities towards the running mean (or rest) and densities towards
/// the reference, by exp(-sigma dt).
#[allow(clippy::too_many_arguments)]
fn relax(
    zones: &[Zone],
    vel: &mut [Vec2],
    rho: &mut [f64],
    pos: &[Vec2],
    kind: &[Kind],
    mean: &[Vec2],
    dt: f64,
    rho_ref: &(dyn Fn(Kind, &Vec2) -> f64 + Sync),
) {
    vel.par_iter_mut()
        .zip(rho.par_iter_mut())
        .zip(pos.par_iter())
        .zip(kind.par_iter())
        .enumerate()
        .for_each(|(i, (((v, rho), x), k))| {
            if !k.is_fluid() {
                return;
            }
            let sigma = zones.iter().map(|z| z.sigma(x)).fold(0.0, f64::max);
            if sigma > 0.0 {
                let f = (-sigma * dt).exp();
                let m = mean.get(i).copied().unwrap_or_else(Vec2::zeros);
                *v = m + (*v - m) * f;
                let r0 = rho_ref(*k, x);
                *rho = r0 + (*rho - r0) * f;
            }
        });
}
