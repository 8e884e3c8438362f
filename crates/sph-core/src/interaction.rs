//! The interaction passes: gather loops over each particle's neighbours. The
//! momentum pass sums pressure, viscosity and XSPH; the density pass sums
//! continuity and density diffusion (it runs after the velocity update, see
//! `solver`).
//!
//! In the gather, each particle only reads its neighbours and writes its own
//! derivatives, so the loop is parallel without atomics and its result does
//! not depend on the number of threads. The single-phase passes by default
//! take each pair of a block of cell rows once instead, writing both
//! particles, which are in the block's own task (`half_pass`, below; the same
//! independence of the thread count). With a symmetry plane, the neighbours
//! include the mirror images of the particles near it
//! (`CellList::for_each_neighbour`).
//!
//! Two-phase runs (Colagrossi & Landrini 2003): the pressure term is the same
//! symmetric (p_a + p_b) form within a phase and takes the pressure of the
//! pair's acoustic Riemann problem across the interface (`pressure::interface`,
//! Rezavand et al. 2020); continuity takes the neighbour's volume, and across
//! the interface the Riemann velocity (`continuity::continuity_interface`);
//! walls show the air a pressure extrapolated from the air alone (walls.rs);
//! the viscosity takes the harmonic mean of the two phases' viscosities; and
//! density diffusion and XSPH act only between particles of one phase (across
//! the interface they would smear the thousandfold density jump).

use crate::cells::{for_blocks, visit_both_each, CellList, Mirror, SplitAt, Visit, VisitHalf};
use crate::config::{DensityDiffusion, PairLoop, ShiftingCorrection, WallModel};
use crate::eos::Tait;
use crate::kernel::{Kernel, WendlandF};
use crate::levels::Levels;
use crate::params::Params;
use crate::particles::{Kind, Vec2};
use crate::shifting;
use crate::terms::{continuity, diffusion, pressure, riemann, surface_tension, viscosity, xsph};
use rayon::prelude::*;
use wide::f64x4;

/// Read-only particle fields of the pass (sorted by cell).
#[derive(Clone, Copy)]
pub struct Fields<'a> {
    pub pos: &'a [Vec2],
    pub vel: &'a [Vec2],
    /// The velocity the continuity equation sees: `vel`, or in the fused
    /// symplectic scheme v predicted to the half step (the pressure and
    /// viscous terms keep v^n there: Euler on a dissipation is stable to
    /// mu dt = 2, the predictor only to 0.58).
    pub vel_half: &'a [Vec2],
    pub rho: &'a [f64],
    /// The density that density diffusion acts on: rho, or in the Verlet scheme
    /// rho^{n-1}, since a leapfrog grows any diffusion it centres (Euler over
    /// the leapfrog's span from the older chain is stable), and in the fused
    /// symplectic scheme rho^n, not the predicted rho^{n+1/2} (the predictor
    /// keeps a diffusion stable only to mu dt = 0.58, Euler from rho^n to 2).
    pub rho_diffused: &'a [f64],
    /// 1 / rho, so that the pressure term needs no division per pair.
    pub inv_rho: &'a [f64],
    pub p: &'a [f64],
    /// The pressure a wall particle shows the air (two-phase; else `p`).
    pub p_air: &'a [f64],
    pub mass: &'a [f64],
    pub kind: &'a [Kind],
    /// Velocity a wall particle shows to the viscous term (no-slip ghost velocity).
    pub ghost: &'a [Vec2],
    /// A wall particle's outward normal (Adami walls; zero otherwise).
    pub wall_normal: &'a [Vec2],
    /// The levels of a variable-resolution run (None: uniform).
    pub levels: Option<LevelFields<'a>>,
}

/// A neighbour's velocity, mirrored for an image.
#[inline]
fn seen(v: &Vec2, mirrored: bool, m: Option<&Mirror>) -> Vec2 {
    match (mirrored, m) {
        (true, Some(m)) => m.image_vel(v),
        _ => *v,
    }
}

/// Viscous acceleration of a by b: laminar and artificial, with `kb` the phase
/// whose viscosity b shows (a wall shows a's own). `vv` is v_a minus the
/// velocity b shows (a wall's ghost velocity). Always inlined: called out of
/// line from the neighbour loop (the compiler declined) it and the
/// hydrostatic difference cost the dam break 8 % of its throughput.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn viscous<const TWO_PHASE: bool>(
    prm: &Params,
    ka: Kind,
    kb: Kind,
    m_b: f64,
    rho_a: f64,
    rho_b: f64,
    r_ab: &Vec2,
    vv: &Vec2,
    grad: &Vec2,
    sm: &Smoothing,
) -> Vec2 {
    let mut acc = Vec2::zeros();
    let (eta2, h) = (sm.eta2, sm.kernel.h);
    // One division serves both terms (their denominators are the same).
    let inv_den = || 1.0 / ((rho_a + rho_b) * (r_ab.norm_squared() + eta2));
    if !TWO_PHASE {
        let inv_den = inv_den();
        if prm.nu > 0.0 {
            acc += viscosity::laminar(m_b, prm.nu, r_ab, vv, grad, inv_den);
        }
        if prm.alpha > 0.0 {
            acc += viscosity::artificial(m_b, prm.alpha, prm.eos.c0, h, r_ab, vv, grad, inv_den);
        }
    } else {
        let mu = viscosity::harmonic(prm.mu(ka), prm.mu(kb));
        if mu > 0.0 {
            acc += viscosity::laminar_mu(m_b, mu, rho_a, rho_b, r_ab, vv, grad, eta2);
        }
        if prm.alpha > 0.0 {
            let c = 0.5 * (prm.c0_of(ka) + prm.c0_of(kb));
            acc += viscosity::artificial(m_b, prm.alpha, c, h, r_ab, vv, grad, inv_den());
        }
    }
    acc
}

/// The smoothing of a pair: its kernel (of h_ab = (h_a + h_b) / 2 with
/// variable resolution, `levels.rs`), eta^2 = 0.01 h_ab^2, and h_ab / h,
/// which scales the density diffusion's delta h c0.
#[derive(Clone, Copy)]
pub struct Smoothing {
    pub kernel: Kernel,
    pub eta2: f64,
    pub ratio: f64,
}

impl Smoothing {
    /// The run's own (uniform) smoothing.
    fn uniform(prm: &Params) -> Self {
        Smoothing {
            kernel: prm.kernel,
            eta2: prm.eta2,
            ratio: 1.0,
        }
    }

    /// The smoothing of a pair of smoothing lengths.
    #[inline(always)]
    fn of_pair(lv: &Levels, h_a: f64, h_b: f64) -> Self {
        let kernel = lv.kernel(h_a, h_b);
        Smoothing {
            kernel,
            eta2: 0.01 * kernel.h * kernel.h,
            ratio: kernel.h * lv.inv_h0(),
        }
    }
}

/// What a pass of a variable-resolution run needs besides the fields: the
/// levels, each particle's smoothing length, and the largest near each
/// cell (`levels.rs`).
#[derive(Clone, Copy)]
pub struct LevelFields<'a> {
    pub levels: &'a Levels,
    pub h: &'a [f64],
    pub near: &'a [f64],
}

impl LevelFields<'_> {
    /// The smoothing of the pair (a, b), if they are within its support.
    #[inline(always)]
    pub fn pair(&self, a: usize, b: usize, r2: f64) -> Option<Smoothing> {
        let (h_a, h_b) = (self.h[a], self.h[b]);
        let s = h_a + h_b;
        (r2 < s * s).then(|| Smoothing::of_pair(self.levels, h_a, h_b))
    }

    /// How far particle a, at `x`, looks.
    #[inline(always)]
    pub fn reach(
        &self,
        cells: &CellList,
        a: usize,
        x: &Vec2,
        mirror: Option<&Mirror>,
    ) -> crate::levels::Reach {
        self.levels.reach(cells, self.near, self.h[a], x, mirror)
    }
}

/// Constants of the pair terms, shared by the passes.
#[derive(Clone, Copy)]
struct Pairs<'a> {
    prm: &'a Params,
    f: &'a Fields<'a>,
    mirror: Option<&'a Mirror>,
    /// Two-phase with the acoustic Riemann interface terms.
    riemann: bool,
    /// Riemann pair terms within a phase and with walls (`physics.riemann`).
    acoustic: bool,
    use_xsph: bool,
    dbc: bool,
    water: Diffusivity,
    air: Option<Diffusivity>,
    /// Renormalised density gradients (Antuono diffusion only).
    grad_rho: &'a [Vec2],
    /// The kernel support squared: a neighbour is closer than this.
    s2: f64,
    /// The constants of the pairs taken [`L`] at a time, where the case
    /// allows (`Lanes::of`).
    lanes: Option<Lanes>,
    /// The uniform smoothing, and the levels of a variable-resolution run.
    uniform: Smoothing,
    levels: Option<LevelFields<'a>>,
}

impl<'a> Pairs<'a> {
    fn new<const TWO_PHASE: bool>(
        prm: &'a Params,
        f: &'a Fields<'a>,
        grad_rho: &'a [Vec2],
    ) -> Self {
        Pairs {
            prm,
            f,
            mirror: prm.mirror.as_ref(),
            riemann: TWO_PHASE && prm.air.is_some_and(|a| a.riemann),
            acoustic: prm.riemann,
            use_xsph: prm.xsph_eps > 0.0,
            dbc: prm.wall_model == WallModel::Dbc,
            water: Diffusivity::of(prm, &prm.eos),
            air: prm.air.map(|a| Diffusivity::of(prm, &a.eos)),
            grad_rho,
            s2: prm.kernel.support().powi(2),
            lanes: if TWO_PHASE { None } else { Lanes::of(prm) },
            uniform: Smoothing::uniform(prm),
            levels: f.levels,
        }
    }

    /// Momentum (pressure and viscosity) and XSPH terms of fluid particle a
    /// from one neighbour b of mass `m_b` at distance r (W is evaluated only
    /// for XSPH), with grad W of the pair. Returned, not added into
    /// references: the sums then stay in registers. Between two particles of
    /// one phase both terms are m_b times a vector odd in a <-> b, so with
    /// `m_b` = 1 the result U serves both: a gets m_b U and b gets -m_a U.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn momentum<const TWO_PHASE: bool>(
        &self,
        a: usize,
        b: usize,
        r_ab: &Vec2,
        m: bool,
        r: f64,
        grad: &Vec2,
        m_b: f64,
        sm: &Smoothing,
    ) -> (Vec2, Vec2) {
        let (prm, f, mirror) = (self.prm, self.f, self.mirror);
        let (ka, va, rho_a, p_a) = (f.kind[a], f.vel[a], f.rho[a], f.p[a]);
        let (rho_b, kb) = (f.rho[b], f.kind[b]);
        let fluid_b = kb.is_fluid();

        let p_b = if TWO_PHASE && ka == Kind::Air && !fluid_b {
            f.p_air[b]
        } else {
            f.p[b]
        };
        // `riemann` already implies TWO_PHASE, but only the const lets the
        // compiler drop the test from single-phase loops (2.4 % of the step).
        let mut acc = if TWO_PHASE && self.riemann && fluid_b && kb != ka {
            let (z_a, z_b) = (rho_a * prm.c0_of(ka), rho_b * prm.c0_of(kb));
            pressure::interface(m_b, p_a, p_b, rho_a, rho_b, z_a, z_b, grad)
        } else if self.acoustic && (kb == ka || !fluid_b) {
            let v_ab = va - seen(&f.vel[b], m, mirror);
            let du = if fluid_b {
                riemann::approach(&v_ab, r_ab, r, 1.0)
            } else {
                riemann::wall_approach(&v_ab, &seen(&f.wall_normal[b], m, mirror), r_ab, r)
            };
            let sum = riemann::pressure_sum(p_a, p_b, du, prm.eos_of(ka));
            pressure::pressure(m_b, sum, 0.0, f.inv_rho[a] * f.inv_rho[b], grad)
        } else {
            pressure::pressure(m_b, p_a, p_b, f.inv_rho[a] * f.inv_rho[b], grad)
        };
        let mut xs = Vec2::zeros();

        // Viscosity: fluid pairs, and walls only when no-slip (ghost velocity).
        if fluid_b {
            let vv = va - seen(&f.vel[b], m, mirror);
            acc += viscous::<TWO_PHASE>(prm, ka, kb, m_b, rho_a, rho_b, r_ab, &vv, grad, sm);
            if self.use_xsph && kb == ka {
                xs = -xsph::xsph(m_b, rho_a, rho_b, &vv, sm.kernel.w(r));
            }
        } else if !prm.slips(kb, &f.pos[b]) {
            let vv = va - seen(&f.ghost[b], m, mirror);
            acc += viscous::<TWO_PHASE>(prm, ka, ka, m_b, rho_a, rho_b, r_ab, &vv, grad, sm);
        }
        (acc, xs)
    }

    /// Continuity and density diffusion of particle a (fluid, or a DBC wall)
    /// from one neighbour b; `d` is the diffusivity of a's phase.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn density<const TWO_PHASE: bool>(
        &self,
        d: &Diffusivity,
        a: usize,
        b: usize,
        r_ab: &Vec2,
        m: bool,
        r: f64,
        grad: &Vec2,
        sm: &Smoothing,
    ) -> f64 {
        let (prm, f, mirror) = (self.prm, self.f, self.mirror);
        let (ka, kb) = (f.kind[a], f.kind[b]);
        let (fluid_a, fluid_b) = (ka.is_fluid(), kb.is_fluid());
        let (m_b, rho_a, rho_b) = (f.mass[b], f.rho[a], f.rho[b]);
        let v_ab = f.vel_half[a] - seen(&f.vel_half[b], m, mirror);
        let mut dr = if TWO_PHASE && self.riemann && fluid_a && fluid_b && kb != ka {
            let (z_a, z_b) = (rho_a * prm.c0_of(ka), rho_b * prm.c0_of(kb));
            continuity::continuity_interface(rho_a, m_b, rho_b, z_a, z_b, &v_ab, grad)
        } else if TWO_PHASE {
            continuity::continuity_volume(rho_a, m_b, rho_b, &v_ab, grad)
        } else {
            continuity::continuity(m_b, &v_ab, grad)
        };
        // Walls show their density from the water's law: the air keeps the
        // classic continuity with them.
        if self.acoustic && fluid_a && (kb == ka || (!fluid_b && (!TWO_PHASE || ka == Kind::Fluid)))
        {
            let (rho_a, rho_b) = (f.rho_diffused[a], f.rho_diffused[b]);
            let k = riemann::along(r_ab, r, grad);
            let rho_h = d.rho0_g_c2.dot(r_ab);
            dr += riemann::density(rho_a, rho_b, rho_h, m_b, d.c0_rho0, k);
        }
        if fluid_a && kb == ka {
            let (dhc, eta2) = (d.delta_h_c0 * sm.ratio, sm.eta2);
            let (rho_a, rho_b) = (f.rho_diffused[a], f.rho_diffused[b]);
            match prm.diffusion {
                DensityDiffusion::None => {}
                DensityDiffusion::Molteni => {
                    dr += diffusion::molteni(dhc, rho_a, rho_b, 0.0, m_b, r_ab, grad, eta2);
                }
                DensityDiffusion::Fourtakas => {
                    let rho_h = d.hydrostatic.difference(prm.gravity.dot(r_ab));
                    dr += diffusion::molteni(dhc, rho_a, rho_b, rho_h, m_b, r_ab, grad, eta2);
                }
                DensityDiffusion::Antuono => {
                    let g_b = seen(&self.grad_rho[b], m, mirror);
                    dr += diffusion::molteni(dhc, rho_a, rho_b, 0.0, m_b, r_ab, grad, eta2);
                    dr += diffusion::antuono_correction(
                        dhc,
                        &self.grad_rho[a],
                        &g_b,
                        m_b,
                        rho_b,
                        grad,
                    );
                }
            }
        }
        dr
    }

    /// Both shares of the density terms of two single-phase fluid particles:
    /// continuity m_b v_ab . grad W_ab is m_b times a term even in a <-> b, and
    /// the diffusion terms share one division (`diffusion::molteni_pair`).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn density_both(
        &self,
        a: usize,
        b: usize,
        r_ab: &Vec2,
        r: f64,
        grad: &Vec2,
        sm: &Smoothing,
    ) -> (f64, f64) {
        let (prm, f, d) = (self.prm, self.f, &self.water);
        let (m_a, m_b) = (f.mass[a], f.mass[b]);
        let c = continuity::continuity(1.0, &(f.vel_half[a] - f.vel_half[b]), grad);
        let (rho_a, rho_b) = (f.rho_diffused[a], f.rho_diffused[b]);
        let (dhc, eta2) = (d.delta_h_c0 * sm.ratio, sm.eta2);
        let molteni = |h_ab, h_ba| {
            diffusion::molteni_pair(dhc, rho_a, rho_b, h_ab, h_ba, m_a, m_b, r_ab, grad, eta2)
        };
        let (da, db) = match prm.diffusion {
            DensityDiffusion::None => (0.0, 0.0),
            DensityDiffusion::Molteni => molteni(0.0, 0.0),
            DensityDiffusion::Fourtakas => {
                let (h_ab, h_ba) = d.hydrostatic.both_ways(prm.gravity.dot(r_ab));
                molteni(h_ab, h_ba)
            }
            DensityDiffusion::Antuono => {
                let (ga, gb) = (&self.grad_rho[a], &self.grad_rho[b]);
                let (da, db) = molteni(0.0, 0.0);
                (
                    da + diffusion::antuono_correction(dhc, ga, gb, m_b, rho_b, grad),
                    db + diffusion::antuono_correction(dhc, gb, ga, m_a, rho_a, &-grad),
                )
            }
        };
        let (mut da, mut db) = (m_b * c + da, m_a * c + db);
        if self.acoustic {
            let k = riemann::along(r_ab, r, grad);
            let rho_h = d.rho0_g_c2.dot(r_ab);
            // b's share: r_ba = -r_ab and grad_b W = -grad, so k is the same
            // and the jump changes sign.
            let (ja, jb) = riemann::density_both(rho_a, rho_b, rho_h, d.c0_rho0, k);
            da += ja * m_b;
            db += jb * m_a;
        }
        (da, db)
    }

    /// The diffusivity of particle a's phase.
    fn diffusivity<const TWO_PHASE: bool>(&self, a: usize) -> Diffusivity {
        match (TWO_PHASE, self.f.kind[a], self.air) {
            (true, Kind::Air, Some(d)) => d,
            _ => self.water,
        }
    }

    /// The density rate of particle a (zero for walls that do not evolve one).
    fn density_sum<const TWO_PHASE: bool>(&self, cells: &CellList, a: usize) -> f64 {
        let f = self.f;
        let fluid_a = f.kind[a].is_fluid();
        if !fluid_a && !self.dbc {
            return 0.0;
        }
        let sums = DensitySum::<TWO_PHASE> {
            pairs: self,
            a,
            fluid_a,
            d: self.diffusivity::<TWO_PHASE>(a),
            dr: 0.0,
        };
        match self.reach(cells, a) {
            None => cells.visit_neighbours(f.pos, &f.pos[a], self.s2, self.mirror, sums),
            Some(r) => cells.visit_span(f.pos, &f.pos[a], r.span, r.s2, self.mirror, sums),
        }
        .dr
    }

    /// How far particle a looks in a variable-resolution run (None: the
    /// uniform support).
    #[inline(always)]
    fn reach(&self, cells: &CellList, a: usize) -> Option<crate::levels::Reach> {
        let l = self.levels?;
        Some(l.reach(cells, a, &self.f.pos[a], self.mirror))
    }

    /// The smoothing of the pair (a, b), and whether they are within its
    /// support.
    #[inline(always)]
    fn smoothing(&self, a: usize, b: usize, r2: f64) -> Option<Smoothing> {
        match self.levels {
            None => Some(self.uniform),
            Some(l) => l.pair(a, b, r2),
        }
    }

    /// The sums of fluid particle a over its neighbours: acceleration
    /// (pressure, viscosity, gravity), XSPH velocity, and with DENSITY also the
    /// density rate, from the same kernel evaluation (the Verlet scheme's one
    /// pass; else 0).
    #[inline(always)]
    fn fluid_sums<const TWO_PHASE: bool, const DENSITY: bool>(
        &self,
        cells: &CellList,
        a: usize,
    ) -> (Vec2, Vec2, f64) {
        let (prm, f) = (self.prm, self.f);
        let sums = FluidSums::<TWO_PHASE, DENSITY> {
            pairs: self,
            a,
            d: self.diffusivity::<TWO_PHASE>(a),
            acc: Vec2::zeros(),
            xs: Vec2::zeros(),
            dr: 0.0,
        };
        let s = match self.reach(cells, a) {
            None => cells.visit_neighbours(f.pos, &f.pos[a], self.s2, self.mirror, sums),
            Some(r) => cells.visit_span(f.pos, &f.pos[a], r.span, r.s2, self.mirror, sums),
        };
        (s.acc + prm.gravity, s.xs * prm.xsph_eps, s.dr)
    }
}

/// The running sums of [`Pairs::fluid_sums`], as a neighbour visitor whose
/// pair terms are always inlined into the neighbour loop (`cells::Visit`).
struct FluidSums<'p, 'a, const TWO_PHASE: bool, const DENSITY: bool> {
    pairs: &'p Pairs<'a>,
    a: usize,
    d: Diffusivity,
    acc: Vec2,
    xs: Vec2,
    dr: f64,
}

impl<const TWO_PHASE: bool, const DENSITY: bool> Visit for FluidSums<'_, '_, TWO_PHASE, DENSITY> {
    #[inline(always)]
    fn visit(&mut self, b: usize, r_ab: Vec2, r2: f64, m: bool) {
        let (pairs, a) = (self.pairs, self.a);
        if b == a && !m {
            return;
        }
        let Some(sm) = pairs.smoothing(a, b, r2) else {
            return;
        };
        let r = r2.sqrt();
        let fk = sm.kernel.f(r);
        let grad = r_ab * fk;
        let m_b = pairs.f.mass[b];
        let (da, dxs) = pairs.momentum::<TWO_PHASE>(a, b, &r_ab, m, r, &grad, m_b, &sm);
        self.acc += da;
        self.xs += dxs;
        if DENSITY {
            self.dr += pairs.density::<TWO_PHASE>(&self.d, a, b, &r_ab, m, r, &grad, &sm);
        }
    }
}

/// The running sum of [`Pairs::density_sum`], as a neighbour visitor.
struct DensitySum<'p, 'a, const TWO_PHASE: bool> {
    pairs: &'p Pairs<'a>,
    a: usize,
    fluid_a: bool,
    d: Diffusivity,
    dr: f64,
}

impl<const TWO_PHASE: bool> Visit for DensitySum<'_, '_, TWO_PHASE> {
    #[inline(always)]
    fn visit(&mut self, b: usize, r_ab: Vec2, r2: f64, m: bool) {
        let (pairs, a) = (self.pairs, self.a);
        if (b == a && !m) || (!self.fluid_a && !pairs.f.kind[b].is_fluid()) {
            return;
        }
        let Some(sm) = pairs.smoothing(a, b, r2) else {
            return;
        };
        let r = r2.sqrt();
        let grad = r_ab * sm.kernel.f(r);
        self.dr += pairs.density::<TWO_PHASE>(&self.d, a, b, &r_ab, m, r, &grad, &sm);
    }
}

/// The momentum pass: pressure gradient, viscosity, gravity and the XSPH
/// correction, at the mid-step state (x^{n+1/2}, rho^{n+1/2}, v^n).
pub fn forces(prm: &Params, cells: &CellList, f: &Fields, acc: &mut [Vec2], xsph_out: &mut [Vec2]) {
    // Compiled twice, so that a single-phase run carries none of the
    // two-phase tests in its inner loop (measured: within the noise, 607
    // against 610 ns per particle-step on the dam break).
    if prm.air.is_some() {
        forces_of::<true>(&Pairs::new::<true>(prm, f, &[]), cells, acc, xsph_out)
    } else if prm.pair_loop == PairLoop::Gather {
        forces_of::<false>(&Pairs::new::<false>(prm, f, &[]), cells, acc, xsph_out)
    } else {
        let out = Out {
            acc,
            xs: xsph_out,
            dr: &mut [],
            sh: &mut [],
        };
        let pairs = Pairs::new::<false>(prm, f, &[]);
        if pairs.levels.is_some() {
            half_pass::<true, false, NO_SHIFT, true>(&pairs, cells, out)
        } else {
            half_pass::<true, false, NO_SHIFT, false>(&pairs, cells, out)
        }
    }
}

fn forces_of<const TWO_PHASE: bool>(
    pairs: &Pairs,
    cells: &CellList,
    acc: &mut [Vec2],
    xsph_out: &mut [Vec2],
) {
    let f = pairs.f;
    acc.par_iter_mut()
        .zip(xsph_out.par_iter_mut())
        .enumerate()
        .for_each(|(a, (acc_a, xsph_a))| {
            (*acc_a, *xsph_a) = if f.kind[a].is_fluid() {
                let (acc, xs, _) = pairs.fluid_sums::<TWO_PHASE, false>(cells, a);
                (acc, xs)
            } else {
                (Vec2::zeros(), Vec2::zeros())
            };
        });
}

/// Per-phase constants of density diffusion: delta h c0, and the hydrostatic
/// density difference of the Fourtakas form.
#[derive(Clone, Copy)]
struct Diffusivity {
    delta_h_c0: f64,
    hydrostatic: diffusion::Hydrostatic,
    /// The Riemann continuity's constants: c0 / rho0, and rho0 g / c0^2
    /// (the linear hydrostatic density difference per metre).
    c0_rho0: f64,
    rho0_g_c2: Vec2,
}

impl Diffusivity {
    fn of(prm: &Params, eos: &Tait) -> Self {
        Diffusivity {
            delta_h_c0: prm.delta * prm.h * eos.c0,
            hydrostatic: diffusion::Hydrostatic::new(eos.rho0, eos.gamma, eos.rho0 / eos.b),
            c0_rho0: eos.c0 / eos.rho0,
            rho0_g_c2: prm.gravity * (eos.rho0 / (eos.c0 * eos.c0)),
        }
    }
}

/// Whether [`density_rate`] can take particle shifting's sums along: the
/// single-phase pass that takes each pair once.
pub fn takes_shifting_sums(prm: &Params) -> bool {
    prm.air.is_none() && prm.pair_loop != PairLoop::Gather
}

/// What a single-phase pass takes along for particle shifting: nothing, its
/// sums, or its sums with the density gradient of the Taylor correction.
const NO_SHIFT: u8 = 0;
const SHIFT_SUMS: u8 = 1;
const SHIFT_TAYLOR: u8 = 2;

/// The density pass: continuity and density diffusion, at (x^{n+1}, v^{n+1}).
/// DBC walls also evolve a density, from their fluid neighbours.
/// `grad_rho` holds the renormalised density gradients for the Antuono form
/// (see [`density_gradients`]); other forms ignore it. Where `shift` is not
/// empty (only if [`takes_shifting_sums`]) the pass also writes particle
/// shifting's sums (`shifting::all_sums`) from the same pairs: one neighbour
/// loop instead of two.
pub fn density_rate(
    prm: &Params,
    cells: &CellList,
    f: &Fields,
    grad_rho: &[Vec2],
    drho: &mut [f64],
    shift: &mut [shifting::Sums],
) {
    assert!(shift.is_empty() || takes_shifting_sums(prm));
    if prm.air.is_some() {
        let pairs = Pairs::new::<true>(prm, f, grad_rho);
        drho.par_iter_mut()
            .enumerate()
            .for_each(|(a, d)| *d = pairs.density_sum::<true>(cells, a));
    } else if prm.pair_loop == PairLoop::Gather {
        let pairs = Pairs::new::<false>(prm, f, grad_rho);
        drho.par_iter_mut()
            .enumerate()
            .for_each(|(a, d)| *d = pairs.density_sum::<false>(cells, a));
    } else {
        let pairs = Pairs::new::<false>(prm, f, grad_rho);
        let out = Out {
            acc: &mut [],
            xs: &mut [],
            dr: drho,
            sh: shift,
        };
        half_pass_with_shifting::<false, true>(&pairs, cells, out)
    }
}

/// [`half_pass`] taking shifting's sums along where `out.sh` is not empty,
/// with the Taylor correction's density gradient where the case has it.
fn half_pass_with_shifting<const MOMENTUM: bool, const DENSITY: bool>(
    pairs: &Pairs,
    cells: &CellList,
    out: Out,
) {
    let taylor = pairs.prm.shifting_correction == ShiftingCorrection::Taylor;
    if pairs.levels.is_some() {
        if out.sh.is_empty() {
            half_pass::<MOMENTUM, DENSITY, NO_SHIFT, true>(pairs, cells, out)
        } else if taylor {
            half_pass::<MOMENTUM, DENSITY, SHIFT_TAYLOR, true>(pairs, cells, out)
        } else {
            half_pass::<MOMENTUM, DENSITY, SHIFT_SUMS, true>(pairs, cells, out)
        }
    } else if out.sh.is_empty() {
        half_pass::<MOMENTUM, DENSITY, NO_SHIFT, false>(pairs, cells, out)
    } else if taylor {
        half_pass::<MOMENTUM, DENSITY, SHIFT_TAYLOR, false>(pairs, cells, out)
    } else {
        half_pass::<MOMENTUM, DENSITY, SHIFT_SUMS, false>(pairs, cells, out)
    }
}

/// The one-pass form of both passes, for the Verlet and the fused symplectic
/// schemes (`solver`): the momentum, XSPH and density sums of each particle
/// at one state, from one loop over its neighbours (one kernel evaluation per
/// pair instead of two); with `shift` not empty (only if
/// [`takes_shifting_sums`]), particle shifting's sums from the same pairs.
#[allow(clippy::too_many_arguments)]
pub fn forces_and_density(
    prm: &Params,
    cells: &CellList,
    f: &Fields,
    grad_rho: &[Vec2],
    acc: &mut [Vec2],
    xsph_out: &mut [Vec2],
    drho: &mut [f64],
    shift: &mut [shifting::Sums],
) {
    assert!(shift.is_empty() || takes_shifting_sums(prm));
    if prm.air.is_some() {
        fused_of::<true>(
            &Pairs::new::<true>(prm, f, grad_rho),
            cells,
            acc,
            xsph_out,
            drho,
        )
    } else if prm.pair_loop == PairLoop::Gather {
        fused_of::<false>(
            &Pairs::new::<false>(prm, f, grad_rho),
            cells,
            acc,
            xsph_out,
            drho,
        )
    } else {
        let pairs = Pairs::new::<false>(prm, f, grad_rho);
        let out = Out {
            acc,
            xs: xsph_out,
            dr: drho,
            sh: shift,
        };
        half_pass_with_shifting::<true, true>(&pairs, cells, out)
    }
}

fn fused_of<const TWO_PHASE: bool>(
    pairs: &Pairs,
    cells: &CellList,
    acc: &mut [Vec2],
    xsph_out: &mut [Vec2],
    drho: &mut [f64],
) {
    let f = pairs.f;
    acc.par_iter_mut()
        .zip(xsph_out.par_iter_mut())
        .zip(drho.par_iter_mut())
        .enumerate()
        .for_each(|(a, ((acc_a, xsph_a), drho_a))| {
            (*acc_a, *xsph_a, *drho_a) = if f.kind[a].is_fluid() {
                pairs.fluid_sums::<TWO_PHASE, true>(cells, a)
            } else {
                let dr = pairs.density_sum::<TWO_PHASE>(cells, a);
                (Vec2::zeros(), Vec2::zeros(), dr)
            };
        });
}

// The single-phase passes take each pair once (Newton's third law) within a
// block of cell rows (`CellList::blocks`): particle a visits the neighbours
// b > a of its block and adds b's share of the pair to b itself, and gathers
// alone from the other blocks, whose particles gather from a in turn. Each
// block is one task that writes only its own particles, so there are no
// atomics, and since the blocks follow from the particles and not from the
// threads, neither do the sums' order nor their bits. The pair terms are those
// of the gather: a pair of fluid particles evaluates `momentum` once with unit
// mass (its terms are odd in a <-> b) and the density terms by `density_both`.
// Two-phase runs keep the gather above.

/// The outputs of a pass, cut into blocks (an unused one is empty).
struct Out<'o> {
    acc: &'o mut [Vec2],
    xs: &'o mut [Vec2],
    dr: &'o mut [f64],
    sh: &'o mut [shifting::Sums],
}

impl SplitAt for Out<'_> {
    fn split_at(self, k: usize) -> (Self, Self) {
        fn cut<T>(s: &mut [T], k: usize) -> (&mut [T], &mut [T]) {
            s.split_at_mut(if s.is_empty() { 0 } else { k })
        }
        let (acc0, acc1) = cut(self.acc, k);
        let (xs0, xs1) = cut(self.xs, k);
        let (dr0, dr1) = cut(self.dr, k);
        let (sh0, sh1) = cut(self.sh, k);
        (
            Out {
                acc: acc0,
                xs: xs0,
                dr: dr0,
                sh: sh0,
            },
            Out {
                acc: acc1,
                xs: xs1,
                dr: dr1,
                sh: sh1,
            },
        )
    }
}

/// A single-phase pass over the blocks: with MOMENTUM the acceleration and
/// XSPH velocity of the fluid, with DENSITY the density rate (fluid, and DBC
/// walls), with SHIFT ([`SHIFT_SUMS`], [`SHIFT_TAYLOR`]) particle shifting's
/// sums of the water.
fn half_pass<const MOMENTUM: bool, const DENSITY: bool, const SHIFT: u8, const VARRES: bool>(
    pairs: &Pairs,
    cells: &CellList,
    out: Out,
) {
    let (prm, f) = (pairs.prm, pairs.f);
    // Each level's lanes, by its own h (variable resolution only).
    let level_lanes: Vec<(f64, Option<Lanes>)> = match pairs.levels {
        Some(l) if VARRES && pairs.lanes.is_some() => (0..l.levels.n)
            .map(|k| {
                let h = l.levels.h[k];
                let kernel = l.levels.kernel(h, h);
                (h, Lanes::of_level(prm, &kernel, h * l.levels.inv_h0()))
            })
            .collect(),
        _ => Vec::new(),
    };
    let level_lanes = &level_lanes;
    for_blocks(&cells.blocks, out, &|block, out| {
        // The block's own copy of the field slices and pair constants: read
        // through the shared `&Pairs`, each pointer was loaded again after
        // every store into a partner's sums, which the compiler cannot tell
        // apart from them (2.0 % of the default step's instructions, 4.4 % of
        // Verlet's; bit-identical results).
        let fields = *f;
        let local = Pairs {
            f: &fields,
            ..*pairs
        };
        let pairs = &local;
        let Out { acc, xs, dr, sh } = out;
        acc.fill(Vec2::zeros());
        xs.fill(Vec2::zeros());
        dr.fill(0.0);
        sh.fill(shifting::Sums::default());
        let run_bracket = shifting::Bracket::new(prm);
        let first = block.start;
        let zero = f64x4::ZERO;
        for a in block.clone() {
            let fluid_a = f.kind[a].is_fluid();
            // With levels, the lanes of a's level where a has its level's
            // own h (away from the bands), for its neighbours of that h.
            let (lanes, h_a) = match pairs.levels {
                Some(l) if VARRES => {
                    let h_a = l.h[a];
                    let own = level_lanes.iter().find(|(h, _)| *h == h_a);
                    (own.and_then(|o| o.1), h_a)
                }
                _ => (pairs.lanes, 0.0),
            };
            // A wall takes no acceleration, and without DBC no density, but
            // it gives the later fluid of its block their share of the pair.
            let outside = fluid_a || (DENSITY && pairs.dbc);
            let lanes_smoothing = match pairs.levels {
                Some(l) if VARRES => Smoothing::of_pair(l.levels, h_a, h_a),
                _ => pairs.uniform,
            };
            let sums = HalfSums::<MOMENTUM, DENSITY, SHIFT, VARRES> {
                pairs,
                a,
                fluid_a,
                first,
                acc: &mut *acc,
                xs: &mut *xs,
                dr: &mut *dr,
                sh: &mut *sh,
                bracket: if VARRES {
                    run_bracket.scaled(lanes_smoothing.kernel, lanes_smoothing.ratio)
                } else {
                    run_bracket
                },
                run_bracket,
                lanes,
                h_a,
                lanes_smoothing,
                sum_acc: Vec2::zeros(),
                sum_xs: Vec2::zeros(),
                sum_dr: 0.0,
                sum_sh: shifting::Sums::default(),
                lanes_ax: zero,
                lanes_ay: zero,
                lanes_dr: zero,
                lanes_sh: [zero; 9],
            };
            let s = match pairs.levels {
                Some(l) if VARRES => {
                    let r = l.reach(cells, a, &f.pos[a], pairs.mirror);
                    let m = pairs.mirror;
                    cells.visit_half_span(f.pos, a, &block, r.span, r.s2, m, outside, sums)
                }
                _ => cells.visit_half(f.pos, a, &block, pairs.s2, pairs.mirror, outside, sums),
            };
            let sa = s.sum_acc + Vec2::new(s.lanes_ax.reduce_add(), s.lanes_ay.reduce_add());
            let (sx, sd) = (s.sum_xs, s.sum_dr + s.lanes_dr.reduce_add());
            let mut ss = s.sum_sh;
            if SHIFT != NO_SHIFT && pairs.lanes.is_some() {
                let l = s.lanes_sh.map(|v| v.reduce_add());
                ss.merge(&shifting::Sums {
                    grad_v: Vec2::new(l[0], l[1]),
                    grad_c: Vec2::new(l[2], l[3]),
                    grad_rho: Vec2::new(l[4], l[5]),
                    l: [l[6], l[7], l[8]],
                });
            }
            let i = a - first;
            if MOMENTUM {
                acc[i] += sa;
                xs[i] += sx;
            }
            if DENSITY {
                dr[i] += sd;
            }
            if SHIFT != NO_SHIFT {
                sh[i].merge(&ss);
            }
        }
        if MOMENTUM {
            for (i, a) in block.enumerate() {
                if f.kind[a].is_fluid() {
                    acc[i] += prm.gravity;
                    xs[i] *= prm.xsph_eps;
                }
            }
        }
    });
}

/// The floor of a pass that takes each pair once: [`half_pass`]'s loop over
/// the same blocks summing only kernel values, sum_b W_ab, into `out` (the
/// same sums as the gather's `Simulation::bare_kernel_sum`, in another order).
pub fn bare_half_sum(prm: &Params, cells: &CellList, pos: &[Vec2], out: &mut [f64]) {
    struct Sum<'p> {
        kernel: crate::kernel::Kernel,
        first: usize,
        out: &'p mut [f64],
        sum: f64,
    }
    impl Visit for Sum<'_> {
        #[inline(always)]
        fn visit(&mut self, _: usize, _: Vec2, r2: f64, _: bool) {
            self.sum += self.kernel.w(r2.sqrt());
        }
    }
    impl VisitHalf for Sum<'_> {
        #[inline(always)]
        fn visit_both(&mut self, b: usize, _: Vec2, r2: f64) {
            let w = self.kernel.w(r2.sqrt());
            self.sum += w;
            self.out[b - self.first] += w;
        }
    }
    let (s2, mirror) = (prm.kernel.support().powi(2), prm.mirror.as_ref());
    let out = Out {
        acc: &mut [],
        xs: &mut [],
        dr: out,
        sh: &mut [],
    };
    for_blocks(&cells.blocks, out, &|block, out| {
        let (dr, first) = (out.dr, block.start);
        dr.fill(0.0);
        for a in block.clone() {
            let sum = Sum {
                kernel: prm.kernel,
                first,
                out: &mut *dr,
                // a itself (r = 0), which the half loop does not visit.
                sum: prm.kernel.w(0.0),
            };
            let s = cells.visit_half(pos, a, &block, s2, mirror, true, sum).sum;
            dr[a - first] += s;
        }
    });
}

/// The sums of particle a in a half-stencil pass, and its block's outputs for
/// the shares of its later neighbours in the block.
struct HalfSums<
    'p,
    'a,
    const MOMENTUM: bool,
    const DENSITY: bool,
    const SHIFT: u8,
    const VARRES: bool,
> {
    pairs: &'p Pairs<'a>,
    a: usize,
    fluid_a: bool,
    /// The block's first particle: `acc[b - first]` is b's.
    first: usize,
    acc: &'p mut [Vec2],
    xs: &'p mut [Vec2],
    dr: &'p mut [f64],
    sh: &'p mut [shifting::Sums],
    /// Shifting's tensile bracket of the lanes' pairs (a's own h with
    /// levels), and of the run's h (which `shift` scales to each pair's).
    bracket: shifting::Bracket,
    run_bracket: shifting::Bracket,
    /// The lanes' constants for a's pairs (`Pairs::lanes`; with levels,
    /// its level's if a has its level's own h, `h_a`, else none).
    lanes: Option<Lanes>,
    h_a: f64,
    /// The smoothing of the lanes' pairs (a's own h with levels).
    lanes_smoothing: Smoothing,
    sum_acc: Vec2,
    sum_xs: Vec2,
    sum_dr: f64,
    sum_sh: shifting::Sums,
    /// a's sums from the pairs taken [`L`] at a time, lane by lane.
    lanes_ax: f64x4,
    lanes_ay: f64x4,
    lanes_dr: f64x4,
    /// a's shifting sums from the lanes (SHIFT), as `shifting::Sums`:
    /// grad_v, grad_c, grad_rho (x, y each) and L.
    lanes_sh: [f64x4; 9],
}

impl<const MOMENTUM: bool, const DENSITY: bool, const SHIFT: u8, const VARRES: bool>
    HalfSums<'_, '_, MOMENTUM, DENSITY, SHIFT, VARRES>
{
    /// a's share of the pair with b (a fluid; or a DBC wall with DENSITY).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn own(&mut self, b: usize, r_ab: &Vec2, m: bool, r: f64, grad: &Vec2, sm: &Smoothing) {
        let (pairs, a) = (self.pairs, self.a);
        if MOMENTUM && self.fluid_a {
            let m_b = pairs.f.mass[b];
            let (da, dxs) = pairs.momentum::<false>(a, b, r_ab, m, r, grad, m_b, sm);
            self.sum_acc += da;
            self.sum_xs += dxs;
        }
        if DENSITY {
            self.sum_dr += pairs.density::<false>(&pairs.water, a, b, r_ab, m, r, grad, sm);
        }
    }

    /// The smoothing of the pair with b, if b is within its support: the
    /// run's own, or with levels the pair's (`LevelFields::pair`).
    #[inline(always)]
    fn smoothing(&self, b: usize, r2: f64) -> Option<Smoothing> {
        match self.pairs.levels {
            Some(l) if VARRES => l.pair(self.a, b, r2),
            _ => Some(self.pairs.uniform),
        }
    }

    /// b's share of the pair with a, added into the block's outputs.
    #[inline(always)]
    fn theirs(&mut self, b: usize, r_ab: &Vec2, r: f64, grad: &Vec2, u: &Smoothing) {
        let (pairs, a) = (self.pairs, self.a);
        let j = b - self.first;
        let (r_ba, grad_ba) = (-r_ab, -grad);
        if MOMENTUM && pairs.f.kind[b].is_fluid() {
            let m_a = pairs.f.mass[a];
            let (db, dxs) = pairs.momentum::<false>(b, a, &r_ba, false, r, &grad_ba, m_a, u);
            self.acc[j] += db;
            self.xs[j] += dxs;
        }
        if DENSITY {
            self.dr[j] += pairs.density::<false>(&pairs.water, b, a, &r_ba, false, r, &grad_ba, u);
        }
    }

    /// Particle shifting's shares of the pair (SHIFT): a's if `own`, b's if
    /// `theirs`, from grad W = F r_ab of the pair's smoothing `sm`. The pass
    /// is single-phase, so the fluid is the water and every pair counts (as
    /// `shifting::all_sums` takes them).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn shift(
        &mut self,
        b: usize,
        r_ab: &Vec2,
        r: f64,
        fr: f64,
        grad: &Vec2,
        sm: &Smoothing,
        own: bool,
        theirs: bool,
    ) {
        let f = self.pairs.f;
        let a = self.a;
        let g = SHIFT == SHIFT_TAYLOR;
        let d_rho = if g { f.rho[b] - f.rho[a] } else { 0.0 };
        let bracket = if VARRES {
            self.run_bracket.scaled(sm.kernel, sm.ratio)
        } else {
            self.bracket
        };
        let t = bracket.terms(r_ab, r, fr, grad, d_rho);
        if own {
            self.sum_sh.add_own(&t, f.mass[b] * f.inv_rho[b], g);
        }
        if theirs {
            self.sh[b - self.first].add_theirs(&t, f.mass[a] * f.inv_rho[a], g);
        }
    }
}

impl<const MOMENTUM: bool, const DENSITY: bool, const SHIFT: u8, const VARRES: bool> Visit
    for HalfSums<'_, '_, MOMENTUM, DENSITY, SHIFT, VARRES>
{
    /// A neighbour of another block, or an image: a's share only.
    #[inline(always)]
    fn visit(&mut self, b: usize, r_ab: Vec2, r2: f64, m: bool) {
        let fluid_b = self.pairs.f.kind[b].is_fluid();
        if (b == self.a && !m) || !(self.fluid_a || fluid_b) {
            return;
        }
        let Some(sm) = self.smoothing(b, r2) else {
            return;
        };
        let r = r2.sqrt();
        let fr = sm.kernel.f(r);
        let grad = r_ab * fr;
        self.own(b, &r_ab, m, r, &grad, &sm);
        if SHIFT != NO_SHIFT && self.fluid_a {
            self.shift(b, &r_ab, r, fr, &grad, &sm, true, false);
        }
    }
}

impl<const MOMENTUM: bool, const DENSITY: bool, const SHIFT: u8, const VARRES: bool> VisitHalf
    for HalfSums<'_, '_, MOMENTUM, DENSITY, SHIFT, VARRES>
{
    // The momentum passes: the density pass alone has too little arithmetic
    // a pair to pay for the lanes that fall outside the support.
    const RUNS: bool = MOMENTUM;

    /// The later neighbours of a fluid particle in a momentum pass, [`L`]
    /// candidates at a time where the case allows; the last group ends at e
    /// and its lanes before s are masked (so it must start in the block).
    #[inline(always)]
    fn visit_both_run(&mut self, pos: &[Vec2], x: &Vec2, s: usize, e: usize, s2: f64) {
        match (self.lanes, self.pairs.levels) {
            (Some(c), _) if !VARRES && self.fluid_a && e > s && e >= self.first + L => {
                let mut k = s;
                while k < e {
                    self.lanes(&c, pos, x, (k.min(e - L), k), s2);
                    k += L;
                }
            }
            // With levels a group goes to the lanes where its candidates
            // all have a's h (so the pair's support is 2 h_a), else one by one.
            (Some(c), Some(l)) if VARRES && self.fluid_a && e > s && e >= self.first + L => {
                let s2_own = 4.0 * self.h_a * self.h_a;
                let mut k = s;
                while k < e {
                    let start = k.min(e - L);
                    if l.h[k..start + L].iter().all(|&h| h == self.h_a) {
                        self.lanes(&c, pos, x, (start, k), s2_own);
                    } else {
                        visit_both_each(self, pos, x, k, start + L, s2);
                    }
                    k += L;
                }
            }
            _ => visit_both_each(self, pos, x, s, e, s2),
        }
    }

    /// A later neighbour of the block: the pair once, for both.
    #[inline(always)]
    fn visit_both(&mut self, b: usize, r_ab: Vec2, r2: f64) {
        let (pairs, a) = (self.pairs, self.a);
        let fluid_b = pairs.f.kind[b].is_fluid();
        let dbc = pairs.dbc;
        let Some(sm) = self.smoothing(b, r2) else {
            return;
        };
        let r = r2.sqrt();
        let fr = sm.kernel.f(r);
        let grad = r_ab * fr;
        // (A wall-wall pair has neither share: `shift` then writes nothing,
        // and the compiler drops its terms; a test here measured 0.5 % more
        // instructions.)
        if SHIFT != NO_SHIFT {
            self.shift(b, &r_ab, r, fr, &grad, &sm, self.fluid_a, fluid_b);
        }
        match (self.fluid_a, fluid_b) {
            (true, true) => {
                if MOMENTUM {
                    let (u, x) = pairs.momentum::<false>(a, b, &r_ab, false, r, &grad, 1.0, &sm);
                    let (m_a, m_b) = (pairs.f.mass[a], pairs.f.mass[b]);
                    self.sum_acc += u * m_b;
                    let j = b - self.first;
                    self.acc[j] -= u * m_a;
                    // Skipped when XSPH is off: x is then zero, but the
                    // compiler cannot tell (1 % of the dam break's instructions).
                    if pairs.use_xsph {
                        self.sum_xs += x * m_b;
                        self.xs[j] -= x * m_a;
                    }
                }
                if DENSITY {
                    let (da, db) = pairs.density_both(a, b, &r_ab, r, &grad, &sm);
                    self.sum_dr += da;
                    self.dr[b - self.first] += db;
                }
            }
            // Fluid and wall: the fluid's share, and a DBC wall's density.
            (true, false) => {
                self.own(b, &r_ab, false, r, &grad, &sm);
                if DENSITY && dbc {
                    let j = b - self.first;
                    self.dr[j] +=
                        pairs.density::<false>(&pairs.water, b, a, &-r_ab, false, r, &-grad, &sm);
                }
            }
            (false, true) => {
                if DENSITY && dbc {
                    self.own(b, &r_ab, false, r, &grad, &sm);
                }
                self.theirs(b, &r_ab, r, &grad, &sm);
            }
            (false, false) => {}
        }
    }
}

// The momentum passes (the default scheme's, and the fused pass of the
// Verlet and fused symplectic schemes) take the pairs of a fluid particle
// with its later neighbours in the block L candidates at a time: the
// candidates of a row are consecutive particles, so each field of a group is
// one load of L values, and the pair terms are written once for all lanes
// with no branch on the distance (lanes out of the support come out as
// zero), in `wide`'s f64x4 vectors. The lanes hold the pairs of two fluid
// particles, most of the pairs, with the classic or the Riemann terms and
// shifting's sums; a wall neighbour goes through `visit_both`, and the
// density terms of a pair whose Fourtakas difference lies outside its
// series' range through `density_both`. a's sums are kept per lane and added
// up at the end, so their order (and bits) differ from the one-by-one loop,
// and between SSE2 and AVX builds, but not between thread counts.
// Measured (docs/performance.md, Lanes and after): 0.93 of the Verlet step
// on one thread and 0.95 on two; the default scheme's momentum pass in
// lanes, 0.94 of the 5 mm wedge's step and 0.95 of the drop test's. The
// default scheme's density pass keeps the one-by-one loop: it has too
// little arithmetic a pair to pay for the lanes that fall outside the
// support (in lanes the step took 1.02 to 1.06 times as long; with
// shifting's sums along, 4 % fewer instructions but no less time:
// docs/pressure.md, Cost). With the Riemann terms, shifting and its Taylor
// correction the fused pass in lanes takes 4713 instructions a particle-step
// on the 5 mm drop test, against 6058 one by one (and 6346 for the two
// passes of the default scheme, before its momentum pass took the lanes).

/// Candidates per group (four f64 lanes: one AVX register, two SSE2 ones).
const L: usize = 4;

/// 1 in the lanes of the bits set in the index, else 0.
const LANES_ON: [f64x4; 16] = {
    let mut t = [f64x4::ZERO; 16];
    let mut m = 0;
    while m < 16 {
        let (b0, b1, b2, b3) = (m & 1, (m >> 1) & 1, (m >> 2) & 1, (m >> 3) & 1);
        t[m] = f64x4::new([b0 as f64, b1 as f64, b2 as f64, b3 as f64]);
        m += 1;
    }
    t
};

/// The constants of the lane terms: the single-phase momentum of `momentum`
/// with unit mass, and the density terms of `density_both`.
#[derive(Clone, Copy)]
struct Lanes {
    f: WendlandF,
    eta2: f64,
    /// 4 nu (laminar viscosity; 0 without).
    nu4: f64,
    /// 2 alpha c0 h (artificial viscosity; 0 without).
    art: f64,
    /// 2 delta h c0 (density diffusion; 0 without).
    dhc2: f64,
    /// The Fourtakas form's hydrostatic difference.
    hydrostatic: Option<diffusion::Hydrostatic>,
    gravity: Vec2,
    /// The Riemann pair terms' constants (`physics.riemann`).
    riemann: Option<RiemannLanes>,
}

/// rho0 c0 and ETA / c0 of `riemann::pressure_sum`, c0 / rho0 and rho0 g / c0^2
/// of `riemann::density_both`.
#[derive(Clone, Copy)]
struct RiemannLanes {
    z0: f64,
    eta_c0: f64,
    c0_rho0: f64,
    rho0_g_c2: Vec2,
}

impl Lanes {
    /// The lanes' constants, or None where a case needs terms they do not
    /// have (XSPH, the Antuono diffusion, a kernel other than Wendland's).
    fn of(prm: &Params) -> Option<Self> {
        Self::of_level(prm, &prm.kernel, 1.0)
    }

    /// The same for the pairs of two particles of smoothing length
    /// `kernel.h`, `ratio` times the run's h (a resolution level's own).
    fn of_level(prm: &Params, kernel: &Kernel, ratio: f64) -> Option<Self> {
        let f = kernel.wendland_f()?;
        if prm.xsph_eps > 0.0 || prm.diffusion == DensityDiffusion::Antuono {
            return None;
        }
        let d = Diffusivity::of(prm, &prm.eos);
        Some(Lanes {
            f,
            eta2: 0.01 * kernel.h * kernel.h,
            nu4: 4.0 * prm.nu,
            art: 2.0 * prm.alpha * prm.eos.c0 * kernel.h,
            dhc2: match prm.diffusion {
                DensityDiffusion::None => 0.0,
                _ => 2.0 * d.delta_h_c0 * ratio,
            },
            hydrostatic: (prm.diffusion == DensityDiffusion::Fourtakas).then_some(d.hydrostatic),
            gravity: prm.gravity,
            riemann: prm.riemann.then_some(RiemannLanes {
                z0: prm.eos.rho0 * prm.eos.c0,
                eta_c0: riemann::ETA / prm.eos.c0,
                c0_rho0: d.c0_rho0,
                rho0_g_c2: d.rho0_g_c2,
            }),
        })
    }
}

impl<const MOMENTUM: bool, const DENSITY: bool, const SHIFT: u8, const VARRES: bool>
    HalfSums<'_, '_, MOMENTUM, DENSITY, SHIFT, VARRES>
{
    /// One group: the candidates `start..start + L` of fluid particle a, of
    /// which those from `lo` on are a's later neighbours in the block.
    #[inline(always)]
    fn lanes(&mut self, c: &Lanes, pos: &[Vec2], x: &Vec2, (start, lo): (usize, usize), s2: f64) {
        let (f, a) = (self.pairs.f, self.a);
        let group = start..start + L;
        let load = |v: &[f64]| -> f64x4 { f64x4::new(v.try_into().unwrap()) };
        // The x and y components of a group's vectors, as two lanes.
        let load_xy = |v: &[Vec2]| -> (f64x4, f64x4) {
            let v: &[Vec2; L] = v.try_into().unwrap();
            (
                f64x4::new([v[0].x, v[1].x, v[2].x, v[3].x]),
                f64x4::new([v[0].y, v[1].y, v[2].y, v[3].y]),
            )
        };
        let (px, py) = load_xy(&pos[group.clone()]);
        let (rx, ry) = (f64x4::splat(x.x) - px, f64x4::splat(x.y) - py);
        let r2 = rx * rx + ry * ry;
        let near = r2.simd_lt(f64x4::splat(s2)).to_bitmask() & (0xf << (lo - start)) & 0xf;
        let kind: &[Kind; L] = f.kind[group.clone()].try_into().unwrap();
        let mut fluid_b = 0u32;
        for (l, k) in kind.iter().enumerate() {
            fluid_b |= (k.is_fluid() as u32) << l;
        }
        let (fluid, mut wall) = (near & fluid_b, near & !fluid_b);
        let (rxs, rys, r2s) = (rx.to_array(), ry.to_array(), r2.to_array());
        while wall != 0 {
            let l = wall.trailing_zeros() as usize;
            wall &= wall - 1;
            self.visit_both(start + l, Vec2::new(rxs[l], rys[l]), r2s[l]);
        }
        if fluid == 0 {
            return;
        }
        // grad W of each fluid lane, zero in the others.
        let r = r2.sqrt();
        let fk = c.f.lanes(r) * LANES_ON[fluid as usize];
        // (riemann::approach and riemann::along divide by r; a's own lane,
        // masked, has r = 0.)
        let r_safe = r.fast_max(f64x4::splat(f64::MIN_POSITIVE));
        let (gx, gy) = (rx * fk, ry * fk);
        let (vbx, vby) = load_xy(&f.vel[group.clone()]);
        let va = f.vel[a];
        let (vx, vy) = (f64x4::splat(va.x) - vbx, f64x4::splat(va.y) - vby);
        let m_b = load(&f.mass[group.clone()]);
        let m_a = f.mass[a];
        let j = start - self.first;
        let r_dot_grad = rx * gx + ry * gy;
        if MOMENTUM {
            // pressure::pressure + viscosity::laminar + viscosity::artificial.
            let rho_b = load(&f.rho[group.clone()]);
            let p_b = load(&f.p[group.clone()]);
            let ir_b = load(&f.inv_rho[group.clone()]);
            let (rho_a, p_a, ir_a) = (f.rho[a], f.p[a], f.inv_rho[a]);
            let inv_den = f64x4::ONE / ((rho_b + rho_a) * (r2 + c.eta2));
            let lam = r_dot_grad * inv_den * c.nu4;
            let v_dot_r = vx * rx + vy * ry;
            let mut sum = p_b + p_a;
            if let Some(rl) = &c.riemann {
                // riemann::approach and riemann::pressure_sum.
                let du = -v_dot_r / r_safe;
                let beta = (du.fast_max(f64x4::ZERO) * rl.eta_c0).fast_min(f64x4::ONE);
                sum += beta * du * rl.z0;
            }
            let vr = v_dot_r.fast_min(f64x4::ZERO);
            let k = -sum * (ir_b * ir_a) + vr * inv_den * c.art;
            let (ux, uy) = (gx * k + vx * lam, gy * k + vy * lam);
            self.lanes_ax += ux * m_b;
            self.lanes_ay += uy * m_b;
            let (bx, by) = ((ux * m_a).to_array(), (uy * m_a).to_array());
            let acc: &mut [Vec2; L] = (&mut self.acc[j..j + L]).try_into().unwrap();
            for l in 0..L {
                acc[l].x -= bx[l];
                acc[l].y -= by[l];
            }
        }
        if DENSITY {
            // continuity::continuity + diffusion::molteni_pair.
            let rd_b = load(&f.rho_diffused[group.clone()]);
            let rd_a = f.rho_diffused[a];
            let (mut h_ab, mut h_ba, mut outside) = (f64x4::ZERO, f64x4::ZERO, 0u32);
            if let Some(h) = &c.hydrostatic {
                let in_series;
                (h_ab, h_ba, in_series) = h.both_ways_lanes(rx * c.gravity.x + ry * c.gravity.y);
                outside = fluid & !in_series;
            }
            // The continuity's velocity (`Fields::vel_half`): the same
            // memory but in the fused symplectic scheme.
            let (vx, vy) = if std::ptr::eq(f.vel_half, f.vel) {
                (vx, vy)
            } else {
                let (bx, by) = load_xy(&f.vel_half[group.clone()]);
                let va = f.vel_half[a];
                (f64x4::splat(va.x) - bx, f64x4::splat(va.y) - by)
            };
            let cont = vx * gx + vy * gy;
            let k = r_dot_grad * c.dhc2 / ((r2 + c.eta2) * rd_b * rd_a);
            let mut da = m_b * cont + k * (-rd_b - h_ab + rd_a) * m_b * rd_a;
            let mut db = cont * m_a + k * (rd_b - h_ba - rd_a) * m_a * rd_b;
            if let Some(rl) = &c.riemann {
                // riemann::along and riemann::density_both.
                let k_al = r_dot_grad / r_safe;
                let rho_h = rx * rl.rho0_g_c2.x + ry * rl.rho0_g_c2.y;
                let jump = (f64x4::splat(rd_a) - rd_b - rho_h) * k_al * rl.c0_rho0;
                let inv = f64x4::ONE / (rd_b * rd_a);
                da += jump * (inv * rd_a * rd_a) * m_b;
                db -= jump * (inv * rd_b * rd_b) * m_a;
            }
            let keep = LANES_ON[(fluid & !outside) as usize];
            self.lanes_dr += da * keep;
            let db = (db * keep).to_array();
            let dr: &mut [f64; L] = (&mut self.dr[j..j + L]).try_into().unwrap();
            for l in 0..L {
                dr[l] += db[l];
            }
            while outside != 0 {
                let l = outside.trailing_zeros() as usize;
                outside &= outside - 1;
                let r_ab = Vec2::new(rxs[l], rys[l]);
                let grad = Vec2::new(gx.to_array()[l], gy.to_array()[l]);
                let r = r2s[l].sqrt();
                let own = &self.lanes_smoothing;
                let (da, db) = self.pairs.density_both(a, start + l, &r_ab, r, &grad, own);
                self.sum_dr += da;
                self.dr[j + l] += db;
            }
        }
        if SHIFT != NO_SHIFT {
            // Shifting's shares of both (`HalfSums::shift`, Sums::add_own and
            // add_theirs), zero in the lanes that are not fluid neighbours.
            let t = self.bracket.bracket_lanes(r, fk);
            let v_b = m_b * load(&f.inv_rho[group.clone()]);
            let v_a = m_a * f.inv_rho[a];
            let d_rho = if SHIFT == SHIFT_TAYLOR {
                load(&f.rho[group.clone()]) - f64x4::splat(f.rho[a])
            } else {
                f64x4::ZERO
            };
            let (gx_b, gy_b) = (gx * v_b, gy * v_b);
            let s = &mut self.lanes_sh;
            s[0] += gx_b;
            s[1] += gy_b;
            s[2] += gx_b * t;
            s[3] += gy_b * t;
            if SHIFT == SHIFT_TAYLOR {
                s[4] += gx_b * d_rho;
                s[5] += gy_b * d_rho;
            }
            s[6] -= gx_b * rx;
            s[7] -= gx_b * ry;
            s[8] -= gy_b * ry;
            let (gx_a, gy_a) = ((gx * v_a).to_array(), (gy * v_a).to_array());
            let (t, d_rho) = (t.to_array(), d_rho.to_array());
            let sh: &mut [shifting::Sums; L] = (&mut self.sh[j..j + L]).try_into().unwrap();
            for l in 0..L {
                let (g, o) = (Vec2::new(gx_a[l], gy_a[l]), &mut sh[l]);
                o.grad_v -= g;
                o.grad_c -= g * t[l];
                if SHIFT == SHIFT_TAYLOR {
                    o.grad_rho += g * d_rho[l];
                }
                o.l[0] -= g.x * rxs[l];
                o.l[1] -= g.x * rys[l];
                o.l[2] -= g.y * rys[l];
            }
        }
    }
}

/// Renormalised density gradients of the fluid (Antuono et al. 2010), over
/// neighbours of the particle's own phase only.
pub fn density_gradients(prm: &Params, cells: &CellList, f: &Fields, out: &mut [Vec2]) {
    let s2 = prm.kernel.support().powi(2);
    let mirror = prm.mirror.as_ref();
    out.par_iter_mut().enumerate().for_each(|(a, g_a)| {
        let ka = f.kind[a];
        if !ka.is_fluid() {
            *g_a = Vec2::zeros();
            return;
        }
        let (mut mat, mut g) = ([0.0; 4], Vec2::zeros());
        cells.for_each_neighbour(f.pos, &f.pos[a], s2, mirror, |b, r_ab, r2, m| {
            if f.kind[b] != ka || (b == a && !m) {
                return;
            }
            let grad = r_ab * prm.kernel.f(r2.sqrt());
            let rho = f.rho_diffused;
            let (dm, dg) = diffusion::gradient_pair(rho[a], rho[b], f.mass[b], &r_ab, &grad);
            for q in 0..4 {
                mat[q] += dm[q];
            }
            g += dg;
        });
        *g_a = diffusion::renormalised_gradient(mat, g);
    });
}

/// Surface tension (terms/surface_tension.rs), added to `acc`: one gather for
/// the colour gradient n (into `normal`), one for the curvature and the force.
pub fn surface_tension(
    prm: &Params,
    cells: &CellList,
    f: &Fields,
    normal: &mut [Vec2],
    acc: &mut [Vec2],
) {
    let Some(air) = prm.air.filter(|a| a.sigma > 0.0) else {
        return;
    };
    let s2 = prm.kernel.support().powi(2);
    let mirror = prm.mirror.as_ref();
    let colour = |k: Kind| if k == Kind::Fluid { 1.0 } else { 0.0 };
    normal.par_iter_mut().enumerate().for_each(|(a, n_a)| {
        let ka = f.kind[a];
        *n_a = Vec2::zeros();
        if !ka.is_fluid() {
            return;
        }
        cells.for_each_neighbour(f.pos, &f.pos[a], s2, mirror, |b, r_ab, r2, m| {
            let kb = f.kind[b];
            if !kb.is_fluid() || kb == ka || (b == a && !m) {
                return;
            }
            let grad = r_ab * prm.kernel.f(r2.sqrt());
            *n_a +=
                surface_tension::normal_pair(f.mass[b] / f.rho[b], colour(ka), colour(kb), &grad);
        });
    });
    let n_min = 0.01 / prm.h;
    let share = 2.0 / (prm.eos.rho0 + air.eos.rho0);
    let normal = &*normal;
    acc.par_iter_mut().enumerate().for_each(|(a, acc_a)| {
        let n_a = normal[a];
        if !f.kind[a].is_fluid() || n_a.norm() <= n_min {
            return;
        }
        let nh_a = n_a.normalize();
        let (mut num, mut den) = (0.0, 0.0);
        cells.for_each_neighbour(f.pos, &f.pos[a], s2, mirror, |b, r_ab, r2, m| {
            if !f.kind[b].is_fluid() || (b == a && !m) || normal[b].norm() <= n_min {
                return;
            }
            let r = r2.sqrt();
            let grad = r_ab * prm.kernel.f(r);
            let nh_b = seen(&normal[b], m, mirror).normalize();
            let (dn, dd) =
                surface_tension::curvature_pair(f.mass[b] / f.rho[b], &nh_a, &nh_b, r, &grad);
            num += dn;
            den += dd;
        });
        if den > 0.0 {
            let kappa = -2.0 * num / den;
            *acc_a += n_a * (air.sigma * kappa * share);
        }
    });
}

/// The force of the fluid on the body particles, summed pair by pair from the
/// fluid's momentum equation (action and reaction): for each body particle w,
///     F_w = - sum_f m_f a_f(from w),  a_f(from w) = pressure (+ viscous, no-slip) term
/// The result is per unit span (2D), for the modelled particles only (with a
/// symmetry plane, the half body), with its moment about `centre`
/// (M_z = sum_w (x_w - centre) x F_w, anticlockwise).
///
/// Returned per body particle of `own` (all of them, or a domain's own), in
/// particle order: [`sum_loads`] adds them in that order, so that the total
/// does not depend on the thread count (nor, gathered in rank order, on the
/// ranks).
pub fn body_loads(
    prm: &Params,
    cells: &CellList,
    f: &Fields,
    centre: Vec2,
    own: std::ops::Range<usize>,
) -> Vec<(Vec2, f64)> {
    let s2 = prm.kernel.support().powi(2);
    let mirror = prm.mirror.as_ref();
    let pairs = Pairs::new::<false>(prm, f, &[]);
    own.into_par_iter()
        .filter(|&w| f.kind[w] == Kind::Body)
        .map(|w| {
            let mut fw = Vec2::zeros();
            // Pairs seen from the fluid side: r_fw = x_f - x_w. The body particle's
            // neighbours include images of fluid across the plane, which act on it too.
            let visit = |b: usize, r_wf: Vec2, r2: f64, m: bool| {
                let kf = f.kind[b];
                if !kf.is_fluid() {
                    return;
                }
                let Some(sm) = pairs.smoothing(w, b, r2) else {
                    return;
                };
                let r_fw = -r_wf;
                let grad = r_fw * sm.kernel.f(r2.sqrt());
                let (m_w, rho_w, rho_f) = (f.mass[w], f.rho[w], f.rho[b]);
                let p_w = if kf == Kind::Air { f.p_air[w] } else { f.p[w] };
                // The pair pressure of the fluid's own momentum term (Pairs::momentum).
                let sum = if prm.riemann {
                    let v_fw = seen(&f.vel[b], m, mirror) - f.vel[w];
                    let du = riemann::wall_approach(&v_fw, &f.wall_normal[w], &r_fw, r2.sqrt());
                    riemann::pressure_sum(f.p[b], p_w, du, prm.eos_of(kf))
                } else {
                    f.p[b] + p_w
                };
                let mut a = pressure::pressure(m_w, sum, 0.0, 1.0 / (rho_f * rho_w), &grad);
                if !prm.slips(Kind::Body, &f.pos[w]) {
                    let vv = seen(&f.vel[b], m, mirror) - f.ghost[w];
                    a += if prm.air.is_some() {
                        viscous::<true>(prm, kf, kf, m_w, rho_f, rho_w, &r_fw, &vv, &grad, &sm)
                    } else {
                        viscous::<false>(prm, kf, kf, m_w, rho_f, rho_w, &r_fw, &vv, &grad, &sm)
                    };
                }
                fw -= a * f.mass[b];
            };
            match pairs.reach(cells, w) {
                None => cells.for_each_neighbour(f.pos, &f.pos[w], s2, mirror, visit),
                Some(r) => {
                    let _ = cells.visit_span(f.pos, &f.pos[w], r.span, r.s2, mirror, visit);
                }
            }
            let r = f.pos[w] - centre;
            (fw, r.x * fw.y - r.y * fw.x)
        })
        .collect()
}

/// The body's force and moment: [`body_loads`] summed in particle order.
pub fn sum_loads(loads: &[(Vec2, f64)]) -> (Vec2, f64) {
    loads
        .iter()
        .fold((Vec2::zeros(), 0.0), |(s, m), (v, mz)| (s + v, m + mz))
}
