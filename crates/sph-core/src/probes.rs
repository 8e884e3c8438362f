//! Sampling the fluid at arbitrary points: Shepard-normalised kernel sums
//! (PySPH's interpolator, `method='shepard'` with volumes):
//!     f(x) = sum_f f_f W(x - x_f) V_f / sum_f W(x - x_f) V_f,   V_f = m_f / rho_f
//! over fluid particles (water and air) only. The denominator (the kernel-support filling, 1 in
//! the bulk) is returned too; a sample whose support is less than
//! [`MIN_SHEPARD`] full is rejected, which avoids the spurious low pressure of a
//! truncated kernel at a wall or free surface (sph-methods.md D.6).

use crate::particles::Vec2;
use crate::solver::Simulation;
use rayon::prelude::*;

/// Smallest kernel-support filling for a valid sample.
pub const MIN_SHEPARD: f64 = 0.5;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub pressure: f64,
    /// sum_f W V_f at the point.
    pub shepard: f64,
    pub valid: bool,
}

/// Pressure at each point, from the current fluid state (pressure from the EOS of
/// the current density).
pub fn sample_pressure(sim: &Simulation, points: &[Vec2]) -> Vec<Sample> {
    let cells = sim.cells();
    let pt = &sim.particles;
    let k = &sim.params.kernel;
    let prm = &sim.params;
    let s2 = k.support().powi(2);
    points
        .par_iter()
        .map(|x| {
            if !cells.contains(x) {
                return Sample {
                    pressure: 0.0,
                    shepard: 0.0,
                    valid: false,
                };
            }
            let (mut num, mut den) = (0.0, 0.0);
            cells.for_each_neighbour(&pt.pos, x, s2, sim.params.mirror.as_ref(), |f, _, r2, _| {
                if !pt.kind[f].is_fluid() {
                    return;
                }
                let wv = k.w(r2.sqrt()) * pt.mass[f] / pt.rho[f];
                num += prm.pressure(pt.kind[f], pt.rho[f]) * wv;
                den += wv;
            });

            let valid = den >= MIN_SHEPARD;
            Sample {
                pressure: if valid { num / den } else { 0.0 },
                shepard: den,
                valid,
            }
        })
        .collect()
}
