//! Particle shifting (`physics.shifting`): after each step the water's
//! particles are moved a little down the gradient of their own concentration,
//! so that the lattice stays regular and the pressure with it (Lind, Xu,
//! Stansby & Rogers 2012, JCP 231:1499, Fickian shifting):
//!     dr_a = -D grad C_a,   D = A h |v_a| dt              (Skillen et al. 2013)
//!     grad C_a = sum_b V_b [1 + R (W_ab / W(dx))^4] grad_a W_ab,   R = 0.2
//! The bracket (Monaghan's 2000 tensile correction, as in Lind et al. and in
//! the delta-plus-SPH of Sun, Colagrossi, Marrone & Zhang 2017, CMAME 315:25)
//! pushes apart pairs closer than the lattice spacing, which is what the
//! tensile instability makes where the water is in tension.
//!
//! At a free surface the concentration falls off, and plain shifting pushes
//! the surface particles out of the water (`fickian_no_surface`, kept as a
//! failure mode). The surface treatment of delta-plus-SPH classifies each
//! particle by lambda_a, the smaller eigenvalue of
//!     L_a = sum_b V_b (r_b - r_a) (x) grad_a W_ab     (1 inside, about 0.5 on a surface)
//! (Marrone et al. 2010, JCP 229:3652): lambda < 0.4 (the surface row, spray)
//! is not shifted; 0.4 <= lambda < 0.75 is shifted along the surface only,
//! dr - (dr . n) n, with the normal n = -L^-1 sum_b V_b grad W normalised;
//! the rest is shifted in full. The sums run over the particle's own phase
//! and the walls, so a wall completes the support and an air-water interface
//! counts as a surface; the air is not shifted (Mokos et al. 2015). Each
//! shift is limited to 0.1 dx, and positions alone move: the fields are not
//! corrected by a Taylor step (as in DualSPHysics).
//!
//! Each particle's shift is gathered from its neighbours and written by
//! itself, so the result does not depend on the thread count; it is a
//! function of the state, so a restart stays bit-identical.

use crate::cells::CellList;
use crate::config::Shifting;
use crate::params::Params;
use crate::particles::{Kind, Vec2};
use rayon::prelude::*;

/// Monaghan's tensile-correction coefficient R and exponent (Lind et al. 2012).
const R: f64 = 0.2;
/// lambda below which a particle is on the surface, and below which it is
/// near it (Sun et al. 2017).
const SURFACE: f64 = 0.4;
const NEAR: f64 = 0.75;
/// The largest shift in one step, over dx.
const MAX_SHIFT: f64 = 0.1;

/// What the gather of one particle gives: grad C with the tensile bracket, the
/// plain sum_b V_b grad W (for the normal), and L.
#[derive(Default, Clone, Copy)]
pub struct Sums {
    pub grad_c: Vec2,
    pub grad_v: Vec2,
    /// L as [xx, xy, yy] (it is symmetric).
    pub l: [f64; 3],
}

impl Sums {
    /// The smaller eigenvalue of L.
    pub fn lambda(&self) -> f64 {
        let [a, b, c] = self.l;
        let (m, d) = (0.5 * (a + c), (0.25 * (a - c) * (a - c) + b * b).sqrt());
        m - d
    }

    /// The outward normal -L^-1 sum V grad W, normalised (zero if undefined).
    pub fn normal(&self) -> Vec2 {
        let [a, b, c] = self.l;
        let det = a * c - b * b;
        let g = self.grad_v;
        let n = if det.abs() > 1e-12 {
            -Vec2::new(c * g.x - b * g.y, -b * g.x + a * g.y) / det
        } else {
            -g
        };
        let norm = n.norm();
        if norm > 0.0 {
            n / norm
        } else {
            Vec2::zeros()
        }
    }
}

/// The sums of particle a (a fluid particle).
pub fn sums(
    prm: &Params,
    cells: &CellList,
    pos: &[Vec2],
    rho: &[f64],
    mass: &[f64],
    kind: &[Kind],
    a: usize,
) -> Sums {
    let kernel = prm.kernel;
    let s2 = kernel.support().powi(2);
    let w_dx = kernel.w(prm.dx);
    let ka = kind[a];
    let mut s = Sums::default();
    cells.for_each_neighbour(pos, &pos[a], s2, prm.mirror.as_ref(), |b, r_ab, r2, m| {
        let kb = kind[b];
        if (b == a && !m) || (kb.is_fluid() && kb != ka) {
            return;
        }
        let r = r2.sqrt();
        let f = kernel.f(r);
        let v_b = mass[b] / rho[b];
        let grad = r_ab * (f * v_b);
        let q = kernel.w(r) / w_dx;
        s.grad_v += grad;
        s.grad_c += grad * (1.0 + R * (q * q) * (q * q));
        let fv = -f * v_b;
        s.l[0] += fv * r_ab.x * r_ab.x;
        s.l[1] += fv * r_ab.x * r_ab.y;
        s.l[2] += fv * r_ab.y * r_ab.y;
    });
    s
}

/// The shift of each particle for a step dt (zero for all but the water).
#[allow(clippy::too_many_arguments)]
pub fn displacements(
    prm: &Params,
    cells: &CellList,
    pos: &[Vec2],
    vel: &[Vec2],
    rho: &[f64],
    mass: &[f64],
    kind: &[Kind],
    dt: f64,
    out: &mut [Vec2],
) {
    let ah = prm.shifting_coef * prm.h * dt;
    let cap = MAX_SHIFT * prm.dx;
    let surface = prm.shifting == Shifting::Fickian;
    out.par_iter_mut().enumerate().for_each(|(a, d)| {
        *d = Vec2::zeros();
        if kind[a] != Kind::Fluid {
            return;
        }
        let s = sums(prm, cells, pos, rho, mass, kind, a);
        let mut dr = -s.grad_c * (ah * vel[a].norm());
        if surface {
            let lambda = s.lambda();
            if lambda < SURFACE {
                return;
            }
            if lambda < NEAR {
                let n = s.normal();
                dr -= n * dr.dot(&n);
            }
        }
        let len = dr.norm();
        *d = if len > cap { dr * (cap / len) } else { dr };
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Case;

    /// A still tank of the hydrostatic case, shifted once with a made-up speed.
    fn shifts(overrides: &str, speed: f64) -> (crate::Simulation, Vec<Vec2>) {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../cases/hydrostatic.toml"
        ))
        .unwrap();
        let mut case: Case = toml::from_str(&format!("{text}\n")).unwrap();
        case.resolution.dx = 0.05;
        case.physics.shifting = match overrides {
            "surface" => Shifting::Fickian,
            _ => Shifting::FickianNoSurface,
        };
        let sim = crate::Simulation::new(&case).unwrap();
        let pt = &sim.particles;
        let vel = vec![Vec2::new(speed, 0.0); pt.len()];
        let mut out = vec![Vec2::zeros(); pt.len()];
        displacements(
            &sim.params,
            sim.cells(),
            &pt.pos,
            &vel,
            &pt.rho,
            &pt.mass,
            &pt.kind,
            1e-3,
            &mut out,
        );
        (sim, out)
    }

    #[test]
    fn a_regular_lattice_is_not_shifted_inside_and_its_surface_only_along_it() {
        let (sim, out) = shifts("surface", 1.0);
        let pt = &sim.particles;
        let top = (0..pt.len())
            .filter(|&i| pt.kind[i] == Kind::Fluid)
            .map(|i| pt.pos[i].y)
            .fold(f64::MIN, f64::max);
        let dx = sim.params.dx;
        for (i, &d) in out.iter().enumerate() {
            if pt.kind[i] != Kind::Fluid {
                assert_eq!(d, Vec2::zeros());
                continue;
            }
            // Inside (walls complete the support): sum V grad W vanishes on a
            // lattice up to the density's own hydrostatic variation.
            if pt.pos[i].y < top - 2.5 * dx {
                assert!(d.norm() < 1e-3 * dx, "{i}: {d:?} at {:?}", pt.pos[i]);
            }
            // The surface row is shifted along the surface only; the row
            // below it (lambda 0.90, shifted in full) rises by a twelfth of
            // what the untreated surface row does (next test).
            let x = pt.pos[i].x;
            let clear = x > 3.0 * dx && x < sim.params.tank.0 - 3.0 * dx;
            if clear && (pt.pos[i].y - top).abs() < 0.1 * dx {
                assert!(d.y.abs() < 1e-9 * dx, "{i}: {d:?} at {:?}", pt.pos[i]);
            }
            assert!(d.y < 3e-3 * dx, "{i}: {d:?} at {:?}", pt.pos[i]);
        }
    }

    #[test]
    fn without_the_surface_treatment_the_surface_is_pushed_out() {
        let (sim, out) = shifts("none", 1.0);
        let pt = &sim.particles;
        let up = (0..pt.len())
            .filter(|&i| pt.kind[i] == Kind::Fluid)
            .map(|i| out[i].y)
            .fold(f64::MIN, f64::max);
        // D |grad C| at the surface: A h |v| dt 0.45 / dx = 0.023 dx here.
        assert!(up > 1.5e-2 * sim.params.dx, "largest upward shift {up}");
    }

    #[test]
    fn lambda_is_one_inside_and_about_a_half_on_a_surface() {
        let (sim, _) = shifts("surface", 1.0);
        let pt = &sim.particles;
        let top = (0..pt.len())
            .filter(|&i| pt.kind[i] == Kind::Fluid)
            .map(|i| pt.pos[i].y)
            .fold(f64::MIN, f64::max);
        let dx = sim.params.dx;
        let (mut inside, mut surface) = (Vec::new(), Vec::new());
        for i in 0..pt.len() {
            if pt.kind[i] != Kind::Fluid {
                continue;
            }
            let s = sums(
                &sim.params,
                sim.cells(),
                &pt.pos,
                &pt.rho,
                &pt.mass,
                &pt.kind,
                i,
            );
            let x = pt.pos[i].x;
            if x < 3.0 * dx || x > sim.params.tank.0 - 3.0 * dx {
                continue;
            }
            if (pt.pos[i].y - top).abs() < 0.1 * dx {
                surface.push(s.lambda());
                let n = s.normal();
                assert!(n.y > 0.99, "surface normal {n:?}");
            } else if pt.pos[i].y < top - 2.5 * dx {
                inside.push(s.lambda());
            }
        }
        assert!(!inside.is_empty() && !surface.is_empty());
        for l in &inside {
            assert!((l - 1.0).abs() < 0.05, "inside lambda {l}");
        }
        for l in &surface {
            assert!(*l > SURFACE && *l < 0.6, "surface lambda {l}");
        }
    }
}
