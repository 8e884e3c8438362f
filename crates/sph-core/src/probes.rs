//! Sampling the fluid at arbitrary points: Shepard-normalised kernel sums
//! (PySPH's interpolator, `method='shepard'` with volumes):
//!     f(x) = sum_f f_f W(x - x_f) V_f / sum_f W(x - x_f) V_f,   V_f = m_f / rho_f
//! over fluid particles (water and air) only. The denominator (the kernel-support filling, 1 in
//! the bulk) is returned too; a sample whose support is less than
//! [`MIN_SHEPARD`] full is rejected, which avoids the spurious low pressure of a
//! truncated kernel at a wall or free surface (sph-methods.md D.6).
//!
//! Body probes read the surface pressure by default with [`linear_fit`]: the
//! first layer of water against a body it presses into carries a pressure
//! excess, an artefact of the wall (measured on the 30 deg wedge at dx = 2.5 mm:
//! 10 % above the water beyond it, which is flat in the normal direction from
//! 1.5 dx out), and a kernel average half a spacing out reads it, over-stating
//! the force by 9 %. The fit leaves that layer out and carries the water's
//! pressure gradient back to the surface (2.2 %); where the water is too thin
//! for it, the probe falls back to the Shepard sample ([`body_samples`]).

use crate::body::RigidBody;
use crate::cells::{CellList, Mirror};
use crate::config::ProbeMethod;
use crate::kernel::Kernel;
use crate::particles::Vec2;
use crate::solver::Simulation;
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;

/// Smallest kernel-support filling for a valid sample.
pub const MIN_SHEPARD: f64 = 0.5;

/// A pressure sample; the default is a dry one.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    pub pressure: f64,
    /// sum_f W V_f at the point.
    pub shepard: f64,
    pub valid: bool,
}

/// Water nearer the surface than this (in dx) is the first layer, left out of
/// [`linear_fit`]: it sits 0.3 to 0.5 dx from a pressed surface, the next
/// layer from 1 dx.
pub const FIT_SKIP: f64 = 0.75;

/// Centre of the kernel support of [`linear_fit`], in dx from the surface: a
/// support of 2h = 2.6 dx around it then reaches from the surface to 5 dx out.
pub const FIT_CENTRE: f64 = 2.5;

/// Body probes use [`linear_fit`] where the water fills at least this much of
/// its support (on a regular lattice the first layer it leaves out carries
/// 0.5 % of the weight), and a Shepard
/// sample at `body.probe_offset` elsewhere: in a sheet of water thinner than
/// the fit's reach (the jet root, the jet) a first-order fit extrapolates from
/// one side. At 20 deg the unlimited fit read the jet-root peak at Cp 23.3,
/// against 18.6 to 21.0 from the closed forms.
pub const FIT_FULL: f64 = 0.9;

/// Surface pressure by a kernel-weighted linear (moving least squares) fit
///     p(x) ~ a + b . (x - x_s),   minimising sum_f W(x_c - x_f) V_f (p_f - p(x_f))^2,
/// over the fluid particles in the support of x_c = x_s + FIT_CENTRE dx n, less
/// those within FIT_SKIP dx of the surface (`height` gives a point's distance
/// out of the body); the sample is a = p(x_s), limited to the range of the
/// pressures fitted (no new extremum, as a slope limiter does). Exact for a
/// linear field whose surface value lies within that range. A sample is
/// rejected when the support is less than [`MIN_SHEPARD`] full or its particles
/// do not span the plane. `fluid(f)` gives a fluid particle's volume and
/// pressure, and `None` for a wall.
#[allow(clippy::too_many_arguments)]
pub fn linear_fit(
    cells: &CellList,
    pos: &[Vec2],
    kernel: &Kernel,
    mirror: Option<&Mirror>,
    dx: f64,
    surfaces: &[Vec2],
    normals: &[Vec2],
    fluid: impl Fn(usize) -> Option<(f64, f64)> + Sync,
    height: impl Fn(&Vec2) -> f64 + Sync,
) -> Vec<Sample> {
    let s2 = kernel.support().powi(2);
    let dry = |shepard| Sample {
        pressure: 0.0,
        shepard,
        valid: false,
    };
    surfaces
        .par_iter()
        .zip(normals)
        .map(|(xs, n)| {
            let xc = xs + n * (FIT_CENTRE * dx);
            if !cells.contains(&xc) {
                return dry(0.0);
            }
            let mut a = Matrix3::<f64>::zeros();
            let mut b = Vector3::<f64>::zeros();
            let mut den = 0.0;
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            cells.for_each_neighbour(pos, &xc, s2, mirror, |f, r, r2, _| {
                let Some((vol, p)) = fluid(f) else { return };
                // r = x_c - x_f, for an image too.
                let xf = xc - r;
                if height(&xf) < FIT_SKIP * dx {
                    return;
                }
                let wv = kernel.w(r2.sqrt()) * vol;
                // Basis [1, (x_f - x_s) / dx]: a = p(x_s), and a system of order 1.
                let d = (xf - xs) / dx;
                let q = Vector3::new(1.0, d.x, d.y);
                a += q * q.transpose() * wv;
                b += q * (p * wv);
                den += wv;
                (lo, hi) = (lo.min(p), hi.max(p));
            });
            if den < MIN_SHEPARD {
                return dry(den);
            }
            // Normalised by the filling, the moment matrix of a full support
            // has a determinant of order 1; a thin sheet of water gives ~0.
            if (a / den).determinant() < 1e-2 {
                return dry(den);
            }
            match a.lu().solve(&b) {
                Some(c) => Sample {
                    pressure: c[0].clamp(lo, hi),
                    shepard: den,
                    valid: true,
                },
                None => dry(den),
            }
        })
        .collect()
}

/// The body's surface probes, read by its `probe_method`: [`linear_fit`] on
/// the surface where the water fills the fit's support and the Shepard sample
/// finds the surface wet, else (and everywhere with "shepard")
/// [`sample_pressure`] at `probe_offset` dx into the water.
pub fn body_samples(sim: &Simulation, b: &RigidBody) -> Vec<Sample> {
    let shepard = sample_pressure(sim, &b.probe_points());
    if b.config.probe_method == ProbeMethod::Shepard {
        return shepard;
    }
    let (pt, prm) = (&sim.particles, &sim.params);
    let normals: Vec<Vec2> = b.probes.iter().map(|p| b.probe_normal(p)).collect();
    let fit = linear_fit(
        sim.cells(),
        &pt.pos,
        &prm.kernel,
        prm.mirror.as_ref(),
        prm.dx,
        &b.probe_surfaces(),
        &normals,
        |f| {
            let k = pt.kind[f];
            k.is_fluid()
                .then(|| (pt.mass[f] / pt.rho[f], sim.fluid_pressure(f)))
        },
        |x| b.height_above_surface(x),
    );
    // A surface the Shepard sample finds dry stays dry: the fit's support,
    // centred 2.5 dx out, can reach a sheet of water that has left the
    // surface (past the knuckles of a drop test, the spray above a jet root).
    fit.into_iter()
        .zip(shepard)
        .map(|(f, s)| {
            if s.valid && f.valid && f.shepard >= FIT_FULL {
                f
            } else {
                s
            }
        })
        .collect()
}

/// Pressure at each point, from the current fluid state (pressure from the EOS of
/// the current density).
pub fn sample_pressure(sim: &Simulation, points: &[Vec2]) -> Vec<Sample> {
    let cells = sim.cells();
    let pt = &sim.particles;
    let k = &sim.params.kernel;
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
                num += sim.fluid_pressure(f) * wv;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::KernelKind;

    const DX: f64 = 0.01;

    /// Linear-fit samples at `surfaces` on a flat wall y = 0 (normal +y) under
    /// `layers` rows of water on a lattice of spacing DX, first row at 0.5 DX,
    /// whose pressure is `p(x)`.
    fn fit_on_wall(
        layers: usize,
        surfaces: &[Vec2],
        p: impl Fn(&Vec2) -> f64 + Sync,
    ) -> Vec<Sample> {
        let pos: Vec<Vec2> = (0..40)
            .flat_map(|i| {
                (0..layers).map(move |j| Vec2::new((i as f64 + 0.5) * DX, (j as f64 + 0.5) * DX))
            })
            .collect();
        let mut cells = CellList::default();
        let mut order = Vec::new();
        cells.build(&pos, 2.6 * DX, &mut order);
        let sorted: Vec<Vec2> = order.iter().map(|&o| pos[o as usize]).collect();
        let normals = vec![Vec2::new(0.0, 1.0); surfaces.len()];
        linear_fit(
            &cells,
            &sorted,
            &Kernel::new(KernelKind::Wendland, 1.3 * DX),
            None,
            DX,
            surfaces,
            &normals,
            |f| Some((DX * DX, p(&sorted[f]))),
            |x| x.y,
        )
    }

    #[test]
    fn linear_fit_recovers_a_linear_field_past_a_first_layer_excess() {
        let field = |x: &Vec2| 1e4 + 3e4 * x.x - 1e4 * x.y;
        let surfaces = [Vec2::new(0.2, 0.0), Vec2::new(0.137, 0.0)];
        // The first layer 20 % above the field, as a pressed wall leaves it.
        let s = fit_on_wall(12, &surfaces, |x| {
            field(x) * if x.y < DX { 1.2 } else { 1.0 }
        });
        for (x, s) in surfaces.iter().zip(&s) {
            assert!(s.valid);
            assert!(
                (s.pressure - field(x)).abs() < 1e-9 * field(x),
                "{} against {}",
                s.pressure,
                field(x)
            );
        }
    }

    #[test]
    fn linear_fit_makes_no_new_extremum() {
        // Falling steeply away from the wall: the surface value 1e4 lies above
        // every pressure fitted, whose largest is that of the layer at 1.5 dx.
        let s = fit_on_wall(12, &[Vec2::new(0.2, 0.0)], |x| 1e4 - 1e6 * x.y);
        assert!(s[0].valid);
        assert!((s[0].pressure - (1e4 - 1e6 * 1.5 * DX)).abs() < 1e-6);
    }

    #[test]
    fn linear_fit_rejects_a_sheet_thinner_than_its_support() {
        // Two layers: the first is skipped, the second is one row, which does
        // not span the plane (and fills little of a support 2.5 dx out).
        let s = fit_on_wall(2, &[Vec2::new(0.2, 0.0)], |_| 1e4);
        assert!(!s[0].valid);
    }
}
