//! The interaction passes: gather loops over each particle's neighbours. The
//! momentum pass sums pressure, viscosity and XSPH; the density pass sums
//! continuity and density diffusion (it runs after the velocity update, see
//! `solver`).
//!
//! Each particle only reads its neighbours and writes its own derivatives, so
//! the loop is parallel without atomics and its result does not depend on the
//! number of threads. With a symmetry plane, the neighbours include the mirror
//! images of the particles near it (`CellList::for_each_neighbour`).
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

use crate::cells::{CellList, Mirror, Visit};
use crate::config::{DensityDiffusion, WallModel};
use crate::eos::Tait;
use crate::params::Params;
use crate::particles::{Kind, Vec2};
use crate::terms::{continuity, diffusion, pressure, surface_tension, viscosity, xsph};
use rayon::prelude::*;

/// Read-only particle fields of the pass (sorted by cell).
pub struct Fields<'a> {
    pub pos: &'a [Vec2],
    pub vel: &'a [Vec2],
    pub rho: &'a [f64],
    /// The density that density diffusion acts on: rho, or in the Verlet scheme
    /// rho^{n-1}, since a leapfrog grows any diffusion it centres (Euler over
    /// the leapfrog's span from the older chain is stable).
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
) -> Vec2 {
    let mut acc = Vec2::zeros();
    let eta2 = prm.eta2;
    // One division serves both terms (their denominators are the same).
    let inv_den = || 1.0 / ((rho_a + rho_b) * (r_ab.norm_squared() + eta2));
    if !TWO_PHASE {
        let inv_den = inv_den();
        if prm.nu > 0.0 {
            acc += viscosity::laminar(m_b, prm.nu, r_ab, vv, grad, inv_den);
        }
        if prm.alpha > 0.0 {
            acc +=
                viscosity::artificial(m_b, prm.alpha, prm.eos.c0, prm.h, r_ab, vv, grad, inv_den);
        }
    } else {
        let mu = viscosity::harmonic(prm.mu(ka), prm.mu(kb));
        if mu > 0.0 {
            acc += viscosity::laminar_mu(m_b, mu, rho_a, rho_b, r_ab, vv, grad, eta2);
        }
        if prm.alpha > 0.0 {
            let c = 0.5 * (prm.c0_of(ka) + prm.c0_of(kb));
            acc += viscosity::artificial(m_b, prm.alpha, c, prm.h, r_ab, vv, grad, inv_den());
        }
    }
    acc
}

/// Constants of the pair terms, shared by the passes.
struct Pairs<'a> {
    prm: &'a Params,
    f: &'a Fields<'a>,
    mirror: Option<&'a Mirror>,
    /// Two-phase with the acoustic Riemann interface terms.
    riemann: bool,
    use_xsph: bool,
    dbc: bool,
    water: Diffusivity,
    air: Option<Diffusivity>,
    /// Renormalised density gradients (Antuono diffusion only).
    grad_rho: &'a [Vec2],
    /// The kernel support squared: a neighbour is closer than this.
    s2: f64,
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
            use_xsph: prm.xsph_eps > 0.0,
            dbc: prm.wall_model == WallModel::Dbc,
            water: Diffusivity::of(prm, &prm.eos),
            air: prm.air.map(|a| Diffusivity::of(prm, &a.eos)),
            grad_rho,
            s2: prm.kernel.support().powi(2),
        }
    }

    /// Momentum (pressure and viscosity) and XSPH terms of fluid particle a
    /// from one neighbour b at distance r (W is evaluated only for XSPH), with
    /// grad W of the pair. Returned, not added into references: the sums then
    /// stay in registers.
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
    ) -> (Vec2, Vec2) {
        let (prm, f, mirror) = (self.prm, self.f, self.mirror);
        let (ka, va, rho_a, p_a) = (f.kind[a], f.vel[a], f.rho[a], f.p[a]);
        let (m_b, rho_b, kb) = (f.mass[b], f.rho[b], f.kind[b]);
        let fluid_b = kb.is_fluid();

        let p_b = if TWO_PHASE && ka == Kind::Air && !fluid_b {
            f.p_air[b]
        } else {
            f.p[b]
        };
        let mut acc = if self.riemann && fluid_b && kb != ka {
            let (z_a, z_b) = (rho_a * prm.c0_of(ka), rho_b * prm.c0_of(kb));
            pressure::interface(m_b, p_a, p_b, rho_a, rho_b, z_a, z_b, grad)
        } else {
            pressure::pressure(m_b, p_a, p_b, f.inv_rho[a] * f.inv_rho[b], grad)
        };
        let mut xs = Vec2::zeros();

        // Viscosity: fluid pairs, and walls only when no-slip (ghost velocity).
        if fluid_b {
            let vv = va - seen(&f.vel[b], m, mirror);
            acc += viscous::<TWO_PHASE>(prm, ka, kb, m_b, rho_a, rho_b, r_ab, &vv, grad);
            if self.use_xsph && kb == ka {
                xs = -xsph::xsph(m_b, rho_a, rho_b, &vv, prm.kernel.w(r));
            }
        } else if !prm.slips(kb, &f.pos[b]) {
            let vv = va - seen(&f.ghost[b], m, mirror);
            acc += viscous::<TWO_PHASE>(prm, ka, ka, m_b, rho_a, rho_b, r_ab, &vv, grad);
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
        grad: &Vec2,
    ) -> f64 {
        let (prm, f, mirror) = (self.prm, self.f, self.mirror);
        let (ka, kb) = (f.kind[a], f.kind[b]);
        let (fluid_a, fluid_b) = (ka.is_fluid(), kb.is_fluid());
        let (m_b, rho_a, rho_b) = (f.mass[b], f.rho[a], f.rho[b]);
        let v_ab = f.vel[a] - seen(&f.vel[b], m, mirror);
        let mut dr = if self.riemann && fluid_a && fluid_b && kb != ka {
            let (z_a, z_b) = (rho_a * prm.c0_of(ka), rho_b * prm.c0_of(kb));
            continuity::continuity_interface(rho_a, m_b, rho_b, z_a, z_b, &v_ab, grad)
        } else if TWO_PHASE {
            continuity::continuity_volume(rho_a, m_b, rho_b, &v_ab, grad)
        } else {
            continuity::continuity(m_b, &v_ab, grad)
        };
        if fluid_a && kb == ka {
            let (dhc, eta2) = (d.delta_h_c0, prm.eta2);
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
        cells
            .visit_neighbours(f.pos, &f.pos[a], self.s2, self.mirror, sums)
            .dr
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
        let s = cells.visit_neighbours(f.pos, &f.pos[a], self.s2, self.mirror, sums);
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
        let r = r2.sqrt();
        let fk = pairs.prm.kernel.f(r);
        let grad = r_ab * fk;
        let (da, dxs) = pairs.momentum::<TWO_PHASE>(a, b, &r_ab, m, r, &grad);
        self.acc += da;
        self.xs += dxs;
        if DENSITY {
            self.dr += pairs.density::<TWO_PHASE>(&self.d, a, b, &r_ab, m, &grad);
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
        let grad = r_ab * pairs.prm.kernel.f(r2.sqrt());
        self.dr += pairs.density::<TWO_PHASE>(&self.d, a, b, &r_ab, m, &grad);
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
    } else {
        forces_of::<false>(&Pairs::new::<false>(prm, f, &[]), cells, acc, xsph_out)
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
}

impl Diffusivity {
    fn of(prm: &Params, eos: &Tait) -> Self {
        Diffusivity {
            delta_h_c0: prm.delta * prm.h * eos.c0,
            hydrostatic: diffusion::Hydrostatic::new(eos.rho0, eos.gamma, eos.rho0 / eos.b),
        }
    }
}

/// The density pass: continuity and density diffusion, at (x^{n+1}, v^{n+1}).
/// DBC walls also evolve a density, from their fluid neighbours.
/// `grad_rho` holds the renormalised density gradients for the Antuono form
/// (see [`density_gradients`]); other forms ignore it.
pub fn density_rate(
    prm: &Params,
    cells: &CellList,
    f: &Fields,
    grad_rho: &[Vec2],
    drho: &mut [f64],
) {
    if prm.air.is_some() {
        let pairs = Pairs::new::<true>(prm, f, grad_rho);
        drho.par_iter_mut()
            .enumerate()
            .for_each(|(a, d)| *d = pairs.density_sum::<true>(cells, a));
    } else {
        let pairs = Pairs::new::<false>(prm, f, grad_rho);
        drho.par_iter_mut()
            .enumerate()
            .for_each(|(a, d)| *d = pairs.density_sum::<false>(cells, a));
    }
}

/// The one-pass form of both passes, for the Verlet scheme (`solver`): the
/// momentum, XSPH and density sums of each particle at one state, from one
/// loop over its neighbours (one kernel evaluation per pair instead of two).
pub fn forces_and_density(
    prm: &Params,
    cells: &CellList,
    f: &Fields,
    grad_rho: &[Vec2],
    acc: &mut [Vec2],
    xsph_out: &mut [Vec2],
    drho: &mut [f64],
) {
    if prm.air.is_some() {
        fused_of::<true>(
            &Pairs::new::<true>(prm, f, grad_rho),
            cells,
            acc,
            xsph_out,
            drho,
        )
    } else {
        fused_of::<false>(
            &Pairs::new::<false>(prm, f, grad_rho),
            cells,
            acc,
            xsph_out,
            drho,
        )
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
pub fn body_force(prm: &Params, cells: &CellList, f: &Fields, centre: Vec2) -> (Vec2, f64) {
    let s2 = prm.kernel.support().powi(2);
    let mirror = prm.mirror.as_ref();
    let per: Vec<(Vec2, f64)> = (0..f.pos.len())
        .into_par_iter()
        .filter(|&w| f.kind[w] == Kind::Body)
        .map(|w| {
            let mut fw = Vec2::zeros();
            // Pairs seen from the fluid side: r_fw = x_f - x_w. The body particle's
            // neighbours include images of fluid across the plane, which act on it too.
            cells.for_each_neighbour(f.pos, &f.pos[w], s2, mirror, |b, r_wf, r2, m| {
                let kf = f.kind[b];
                if !kf.is_fluid() {
                    return;
                }
                let r_fw = -r_wf;
                let grad = r_fw * prm.kernel.f(r2.sqrt());
                let (m_w, rho_w, rho_f) = (f.mass[w], f.rho[w], f.rho[b]);
                let p_w = if kf == Kind::Air { f.p_air[w] } else { f.p[w] };
                let mut a = pressure::pressure(m_w, f.p[b], p_w, 1.0 / (rho_f * rho_w), &grad);
                if !prm.slips(Kind::Body, &f.pos[w]) {
                    let vv = seen(&f.vel[b], m, mirror) - f.ghost[w];
                    a += if prm.air.is_some() {
                        viscous::<true>(prm, kf, kf, m_w, rho_f, rho_w, &r_fw, &vv, &grad)
                    } else {
                        viscous::<false>(prm, kf, kf, m_w, rho_f, rho_w, &r_fw, &vv, &grad)
                    };
                }
                fw -= a * f.mass[b];
            });
            let r = f.pos[w] - centre;
            (fw, r.x * fw.y - r.y * fw.x)
        })
        .collect();
    // Summed in particle order, so the total does not depend on the thread count.
    per.iter()
        .fold((Vec2::zeros(), 0.0), |(s, m), (v, mz)| (s + v, m + mz))
}
