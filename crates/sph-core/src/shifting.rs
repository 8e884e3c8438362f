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
//! shift is limited to 0.1 dx. By default positions alone move, as in
//! DualSPHysics; `physics.shifting_correction = "taylor"` moves the density
//! with them to first order, as Lind et al. correct their fields:
//!     rho_a += grad rho_a . dr_a,   grad rho_a = L_a^-1 sum_b V_b (rho_b - rho_a) grad_a W_ab
//! (the renormalised gradient, exact for a linear field), from the same pairs.
//!
//! Each particle's shift is gathered from its neighbours and written by
//! itself, so the result does not depend on the thread count; it is a
//! function of the state, so a restart stays bit-identical.

use crate::cells::CellList;
use crate::config::{Shifting, ShiftingCorrection};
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
/// plain sum_b V_b grad W (for the normal), L, and sum_b V_b (rho_b - rho_a)
/// grad W (L^-1 of it is the density gradient, for the Taylor correction).
#[derive(Default, Clone, Copy)]
pub struct Sums {
    pub grad_c: Vec2,
    pub grad_v: Vec2,
    /// L as [xx, xy, yy] (it is symmetric).
    pub l: [f64; 3],
    pub grad_rho: Vec2,
}

impl Sums {
    /// a's share of a pair, from its [`Terms`] and b's volume: with
    /// g = V_b grad_a W_ab, grad_v += g, grad_c += t g, L -= g (x) r_ab, and
    /// with `grad` (the Taylor correction; a constant where it is inlined) grad_rho += (rho_b - rho_a) g.
    #[inline(always)]
    pub fn add_own(&mut self, t: &Terms, v_b: f64, grad: bool) {
        let g = t.g * v_b;
        self.grad_v += g;
        self.grad_c += g * t.t;
        if grad {
            self.grad_rho += g * t.d;
        }
        self.l[0] -= g.x * t.r.x;
        self.l[1] -= g.x * t.r.y;
        self.l[2] -= g.y * t.r.y;
    }

    /// b's share of the pair whose [`Terms`] are a's, from a's volume:
    /// grad_b W_ba = -grad_a W_ab, and L's term is even in r_ab.
    #[inline(always)]
    pub fn add_theirs(&mut self, t: &Terms, v_a: f64, grad: bool) {
        let g = t.g * v_a;
        self.grad_v -= g;
        self.grad_c -= g * t.t;
        if grad {
            // V_a (rho_a - rho_b) grad_b W_ba = (rho_b - rho_a) V_a grad_a W_ab.
            self.grad_rho += g * t.d;
        }
        self.l[0] -= g.x * t.r.x;
        self.l[1] -= g.x * t.r.y;
        self.l[2] -= g.y * t.r.y;
    }

    pub fn merge(&mut self, o: &Sums) {
        self.grad_v += o.grad_v;
        self.grad_c += o.grad_c;
        self.grad_rho += o.grad_rho;
        for (x, y) in self.l.iter_mut().zip(o.l) {
            *x += y;
        }
    }

    /// The smaller eigenvalue of L.
    pub fn lambda(&self) -> f64 {
        let [a, b, c] = self.l;
        let (m, d) = (0.5 * (a + c), (0.25 * (a - c) * (a - c) + b * b).sqrt());
        m - d
    }

    /// L^-1 g, or None where L is singular.
    fn solve(&self, g: &Vec2) -> Option<Vec2> {
        let [a, b, c] = self.l;
        let det = a * c - b * b;
        (det.abs() > 1e-12).then(|| Vec2::new(c * g.x - b * g.y, -b * g.x + a * g.y) / det)
    }

    /// The renormalised density gradient L^-1 sum_b V_b (rho_b - rho_a) grad_a W_ab
    /// (exact for a linear field; Randles & Libersky 1996), zero where L is
    /// singular.
    pub fn density_gradient(&self) -> Vec2 {
        self.solve(&self.grad_rho).unwrap_or_else(Vec2::zeros)
    }

    /// The outward normal -L^-1 sum V grad W, normalised (zero if undefined).
    pub fn normal(&self) -> Vec2 {
        let g = self.grad_v;
        let n = -self.solve(&g).unwrap_or(g);
        let norm = n.norm();
        if norm > 0.0 {
            n / norm
        } else {
            Vec2::zeros()
        }
    }
}

/// The pair (a, b) counts in the sums: not across an air-water interface.
#[inline(always)]
fn counts(ka: Kind, kb: Kind) -> bool {
    !(ka.is_fluid() && kb.is_fluid() && ka != kb)
}

/// One pair's terms, without the volumes: grad_a W_ab, the tensile bracket,
/// r_ab for L's term -grad_a W_ab (x) r_ab, and rho_b - rho_a.
#[derive(Clone, Copy)]
pub struct Terms {
    g: Vec2,
    t: f64,
    r: Vec2,
    d: f64,
}

/// The kernel and W(dx), from which a pair's [`Terms`] follow.
#[derive(Clone, Copy)]
pub struct Bracket {
    kernel: crate::kernel::Kernel,
    inv_w_dx: f64,
}

impl Bracket {
    pub fn new(prm: &Params) -> Self {
        Bracket {
            kernel: prm.kernel,
            inv_w_dx: 1.0 / prm.kernel.w(prm.dx),
        }
    }

    /// The bracket of a pair of smoothing length `ratio` times the run's h
    /// (variable resolution, `kernel` the pair's): W_ab / W(ratio dx), since
    /// a 2D kernel scales as 1 / h^2 at a fixed r / h.
    #[inline(always)]
    pub fn scaled(&self, kernel: crate::kernel::Kernel, ratio: f64) -> Self {
        Bracket {
            kernel,
            inv_w_dx: self.inv_w_dx * ratio * ratio,
        }
    }

    /// W_ab / W(dx) from F(r).
    #[inline(always)]
    fn ratio(&self, r: f64, f: f64) -> f64 {
        self.kernel.w_given_f(r, f, self.inv_w_dx)
    }

    /// The tensile bracket's factor 1 + R (W/W(dx))^4 of [`Terms`] at four
    /// distances at once, from F (the Wendland kernel's form).
    #[inline(always)]
    pub fn bracket_lanes(&self, r: wide::f64x4, f: wide::f64x4) -> wide::f64x4 {
        let q = self.kernel.w_given_f_lanes(r, f, self.inv_w_dx);
        let q2 = q * q;
        wide::f64x4::ONE + q2 * q2 * R
    }

    /// The pair's terms at distance r, from F(r), grad W = F r_ab and
    /// rho_b - rho_a (a pass that has them adds only W(r) here).
    #[inline(always)]
    pub fn terms(&self, r_ab: &Vec2, r: f64, f: f64, grad: &Vec2, d_rho: f64) -> Terms {
        let q = self.ratio(r, f);
        Terms {
            g: *grad,
            t: 1.0 + R * (q * q) * (q * q),
            r: *r_ab,
            d: d_rho,
        }
    }
}

/// Constants of the pair sums.
#[derive(Clone, Copy)]
struct Pair<'a> {
    bracket: Bracket,
    rho: &'a [f64],
    mass: &'a [f64],
    kind: &'a [Kind],
    /// The density gradient is summed (the Taylor correction is on).
    grad: bool,
}

impl<'a> Pair<'a> {
    fn new(prm: &Params, rho: &'a [f64], mass: &'a [f64], kind: &'a [Kind]) -> Self {
        Pair {
            bracket: Bracket::new(prm),
            rho,
            mass,
            kind,
            grad: prm.shifting_correction == ShiftingCorrection::Taylor,
        }
    }

    /// a's share of the pair with b.
    #[inline(always)]
    fn add(&self, s: &mut Sums, a: usize, b: usize, r_ab: &Vec2, r2: f64) {
        s.add_own(
            &self.terms(a, b, r_ab, r2),
            self.mass[b] / self.rho[b],
            self.grad,
        );
    }

    #[inline(always)]
    fn terms(&self, a: usize, b: usize, r_ab: &Vec2, r2: f64) -> Terms {
        let r = r2.sqrt();
        let f = self.bracket.kernel.f(r);
        let d_rho = if self.grad {
            self.rho[b] - self.rho[a]
        } else {
            0.0
        };
        self.bracket.terms(r_ab, r, f, &(r_ab * f), d_rho)
    }
}

/// The sums of particle a (a fluid particle), gathered from its neighbours.
pub fn sums(
    prm: &Params,
    cells: &CellList,
    pos: &[Vec2],
    rho: &[f64],
    mass: &[f64],
    kind: &[Kind],
    a: usize,
) -> Sums {
    let s2 = prm.kernel.support().powi(2);
    let pair = Pair::new(prm, rho, mass, kind);
    let ka = kind[a];
    let mut s = Sums::default();
    cells.for_each_neighbour(pos, &pos[a], s2, prm.mirror.as_ref(), |b, r_ab, r2, m| {
        if (b != a || m) && counts(ka, kind[b]) {
            pair.add(&mut s, a, b, &r_ab, r2);
        }
    });
    s
}

/// The same sums for every particle (zero but for the water), each pair of a
/// block of cell rows taken once (`CellList::visit_half`, as the single-phase
/// interaction passes do): the same sums as [`sums`] in another order.
pub fn all_sums(
    prm: &Params,
    cells: &CellList,
    pos: &[Vec2],
    rho: &[f64],
    mass: &[f64],
    kind: &[Kind],
    out: &mut [Sums],
) {
    struct Half<'p, 'a> {
        pair: Pair<'a>,
        a: usize,
        own: bool,
        first: usize,
        out: &'p mut [Sums],
        sum: Sums,
    }
    impl crate::cells::Visit for Half<'_, '_> {
        #[inline(always)]
        fn visit(&mut self, b: usize, r_ab: Vec2, r2: f64, m: bool) {
            let k = self.pair.kind;
            if (b != self.a || m) && counts(k[self.a], k[b]) {
                self.pair.add(&mut self.sum, self.a, b, &r_ab, r2);
            }
        }
    }
    impl crate::cells::VisitHalf for Half<'_, '_> {
        #[inline(always)]
        fn visit_both(&mut self, b: usize, r_ab: Vec2, r2: f64) {
            let (k, a) = (self.pair.kind, self.a);
            let theirs = k[b] == Kind::Fluid;
            if !(self.own || theirs) || !counts(k[a], k[b]) {
                return;
            }
            let t = self.pair.terms(a, b, &r_ab, r2);
            let (m, rho) = (self.pair.mass, self.pair.rho);
            if self.own {
                self.sum.add_own(&t, m[b] / rho[b], self.pair.grad);
            }
            if theirs {
                self.out[b - self.first].add_theirs(&t, m[a] / rho[a], self.pair.grad);
            }
        }
    }
    let pair = Pair::new(prm, rho, mass, kind);
    let (s2, mirror) = (prm.kernel.support().powi(2), prm.mirror.as_ref());
    crate::cells::for_blocks(&cells.blocks, out, &|block, out: &mut [Sums]| {
        out.fill(Sums::default());
        let first = block.start;
        for a in block.clone() {
            let own = kind[a] == Kind::Fluid;
            let half = Half {
                pair,
                a,
                own,
                first,
                out: &mut *out,
                sum: Sums::default(),
            };
            let sum = cells.visit_half(pos, a, &block, s2, mirror, own, half).sum;
            out[a - first].merge(&sum);
        }
    });
}

/// The shift of each particle for a step dt (zero for all but the water),
/// with its sums gathered here by [`all_sums`].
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
    sums_out: &mut Vec<Sums>,
    out: &mut [Vec2],
) {
    sums_out.resize(pos.len(), Sums::default());
    all_sums(prm, cells, pos, rho, mass, kind, sums_out);
    displacements_from(prm, vel, kind, &[], dt, sums_out, out);
}

/// The shift of each particle for a step dt from its sums (gathered by
/// [`all_sums`], or taken along by the density pass). With variable
/// resolution `hsml` holds each particle's smoothing length, and D and the
/// cap scale with it (h_a and its spacing h_a dx / h); else it is empty.
pub fn displacements_from(
    prm: &Params,
    vel: &[Vec2],
    kind: &[Kind],
    hsml: &[f64],
    dt: f64,
    sums: &[Sums],
    out: &mut [Vec2],
) {
    let ah = prm.shifting_coef * prm.h * dt;
    let cap = MAX_SHIFT * prm.dx;
    let inv_h = 1.0 / prm.h;
    let surface = prm.shifting == Shifting::Fickian;
    out.par_iter_mut().enumerate().for_each(|(a, d)| {
        *d = Vec2::zeros();
        if kind[a] != Kind::Fluid {
            return;
        }
        let s = sums[a];
        let scale = if hsml.is_empty() {
            1.0
        } else {
            hsml[a] * inv_h
        };
        let cap = cap * scale;
        let mut dr = -s.grad_c * (ah * scale * vel[a].norm());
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
        // The gradient of the Taylor correction is summed too (the shifts
        // themselves do not depend on it).
        case.physics.shifting_correction = ShiftingCorrection::Taylor;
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
            &mut Vec::new(),
            &mut out,
        );
        (sim, out)
    }

    /// The sums of particle a, gathered.
    fn gathered(sim: &crate::Simulation, a: usize) -> Sums {
        let pt = &sim.particles;
        sums(
            &sim.params,
            sim.cells(),
            &pt.pos,
            &pt.rho,
            &pt.mass,
            &pt.kind,
            a,
        )
    }

    /// The height of the water's surface row.
    fn water_top(sim: &crate::Simulation) -> f64 {
        let pt = &sim.particles;
        (0..pt.len())
            .filter(|&i| pt.kind[i] == Kind::Fluid)
            .map(|i| pt.pos[i].y)
            .fold(f64::MIN, f64::max)
    }

    /// With variable resolution a pair of twice the run's h takes the
    /// bracket of a run at twice the spacing: W(r) / W(dx) at the same r / h.
    #[test]
    fn a_coarser_pair_takes_the_bracket_of_its_own_spacing() {
        use crate::kernel::{Kernel, KernelKind};
        let (h, dx) = (0.013, 0.01);
        for kind in [KernelKind::Wendland, KernelKind::CubicSpline] {
            let (fine, coarse) = (Kernel::new(kind, h), Kernel::new(kind, 2.0 * h));
            let run = Bracket {
                kernel: fine,
                inv_w_dx: 1.0 / fine.w(dx),
            };
            let own = Bracket {
                kernel: coarse,
                inv_w_dx: 1.0 / coarse.w(2.0 * dx),
            };
            let scaled = run.scaled(coarse, 2.0);
            for i in 1..50 {
                let r = i as f64 * 0.001;
                let (a, b) = (scaled.ratio(r, coarse.f(r)), own.ratio(r, coarse.f(r)));
                assert!(
                    (a - b).abs() <= 1e-12 * b.max(1.0),
                    "{kind:?} r {r}: {a} {b}"
                );
            }
        }
    }

    /// A particle of twice the run's h is shifted twice as far for the same
    /// sums (D = A h |v| dt), and its cap is twice the run's (0.1 of its
    /// own spacing).
    #[test]
    fn the_shift_scales_with_the_particles_smoothing_length() {
        let (sim, _) = shifts("surface", 0.0);
        let prm = &sim.params;
        let inside = Sums {
            l: [1.0, 0.0, 1.0],
            ..Sums::default()
        };
        let shift = |grad: f64, h: f64| {
            let s = Sums {
                grad_c: Vec2::new(grad, 0.0),
                ..inside
            };
            let mut out = vec![Vec2::zeros()];
            let (vel, kind) = ([Vec2::new(1.0, 0.0)], [Kind::Fluid]);
            displacements_from(prm, &vel, &kind, &[h], 1e-4, &[s], &mut out);
            -out[0].x
        };
        let small = 1e-3 / (prm.shifting_coef * prm.h * 1e-4);
        let (a, b) = (shift(small, prm.h), shift(small, 2.0 * prm.h));
        assert!(
            (a - 1e-3).abs() < 1e-15 && (b - 2e-3).abs() < 1e-15,
            "{a} {b}"
        );
        let (a, b) = (shift(1e9, prm.h), shift(1e9, 2.0 * prm.h));
        assert!((a - MAX_SHIFT * prm.dx).abs() < 1e-15, "cap {a}");
        assert!((b - 2.0 * MAX_SHIFT * prm.dx).abs() < 1e-15, "cap {b}");
    }

    #[test]
    fn the_density_gradient_is_exact_for_a_linear_field() {
        // The Taylor correction's gradient, L^-1 sum V (rho_b - rho_a) grad W,
        // renormalised: exact for a linear field wherever L is regular (the
        // lattice inside, and its surface row, where lambda is about 1/2).
        let (mut sim, _) = shifts("surface", 1.0);
        let g = Vec2::new(30.0, -70.0);
        let pt = &mut sim.particles;
        for i in 0..pt.len() {
            pt.rho[i] = 1000.0 + g.dot(&pt.pos[i]);
        }
        let mut checked = 0;
        for a in 0..sim.particles.len() {
            if sim.particles.kind[a] != Kind::Fluid {
                continue;
            }
            let s = gathered(&sim, a);
            let e = (s.density_gradient() - g).norm() / g.norm();
            assert!(
                e < 1e-9,
                "{a}: {:?} at {:?}",
                s.density_gradient(),
                sim.particles.pos[a]
            );
            checked += 1;
        }
        assert!(checked > 50);
    }

    #[test]
    fn a_regular_lattice_is_not_shifted_inside_and_its_surface_only_along_it() {
        let (sim, out) = shifts("surface", 1.0);
        let pt = &sim.particles;
        let top = water_top(&sim);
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
        let top = water_top(&sim);
        let dx = sim.params.dx;
        let (mut inside, mut surface) = (Vec::new(), Vec::new());
        for i in 0..pt.len() {
            if pt.kind[i] != Kind::Fluid {
                continue;
            }
            let s = gathered(&sim, i);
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

    #[test]
    fn the_half_pass_gives_the_gathered_sums() {
        // A disturbed tank with its walls, so that the pairs are not symmetric.
        let (mut sim, _) = shifts("surface", 1.0);
        for (i, x) in sim.particles.pos.iter_mut().enumerate() {
            let k = i as f64;
            *x += Vec2::new((k * 0.37).sin(), (k * 0.73).cos()) * (0.1 * 0.05);
        }
        let pt = &sim.particles;
        let mut all = vec![Sums::default(); pt.len()];
        all_sums(
            &sim.params,
            sim.cells(),
            &pt.pos,
            &pt.rho,
            &pt.mass,
            &pt.kind,
            &mut all,
        );
        let mut worst: f64 = 0.0;
        for (a, h) in all.iter().enumerate() {
            if pt.kind[a] != Kind::Fluid {
                continue;
            }
            let g = gathered(&sim, a);
            worst = worst
                .max((g.grad_c - h.grad_c).norm())
                .max((g.grad_v - h.grad_v).norm())
                .max((g.grad_rho - h.grad_rho).norm());
            for q in 0..3 {
                worst = worst.max((g.l[q] - h.l[q]).abs());
            }
        }
        assert!(worst < 1e-10, "largest difference {worst}");
    }
}
