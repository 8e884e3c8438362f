//! Wall boundary models.
//!
//! Adami, Hu & Adams (2012), "A generalized wall boundary condition for
//! smoothed particle hydrodynamics", JCP 231:7057, eq. 27-28 and 22-23:
//!     p_w = [ sum_f p_f W_wf + (g - a_w) . sum_f rho_f r_wf W_wf ] / sum_f W_wf
//!     rho_w = EOS^-1(p_w),     v_ghost = 2 v_w - sum_f v_f W_wf / sum_f W_wf
//! The wall pressure carries the hydrostatic gradient (and, for a moving wall, its
//! acceleration) across the wall, so a still column neither leaks nor leaves a gap.
//! In a two-phase run the wall shows each phase the pressure extrapolated from
//! that phase alone (Adami et al. 2012, sec. 2.4 for multi-phase flow): where
//! the interface meets a wall, a pressure averaged over water and air neighbours
//! would push the air with the water's hydrostatic pressure, a thousand times
//! its own inertia.
//!
//! Dynamic boundary particles (Crespo et al. 2007): wall particles obey the
//! continuity equation and the EOS like fluid but do not move. Their density is
//! floored at rho0 here so that a wall never attracts fluid (as PySPH's
//! Tait-with-hydrostatic-correction does).

use crate::body::Kinematics;
use crate::cells::{CellList, Mirror, Visit};
use crate::interaction::LevelFields;
use crate::kernel::Kernel;
use crate::params::Params;
use crate::particles::{Kind, Vec2};
use rayon::prelude::*;

/// Extrapolated wall state: pressure, density, ghost velocity.
#[derive(Debug, Clone, Copy, Default)]
pub struct WallState {
    pub p: f64,
    pub rho: f64,
    pub ghost: Vec2,
    /// The pressure the wall shows the air (two-phase runs; else `p`).
    pub p_air: f64,
}

/// The kernel-weighted sums of one wall particle over its fluid neighbours
/// (the water's, and the air's apart), as a neighbour visitor that the loop
/// inlines (`cells::Visit`): as a closure it was called per neighbour, and
/// inlined, the dam break's step takes 1 % fewer instructions.
/// With VARRES (resolution levels) each pair takes its own kernel; compiled
/// apart so that a uniform run's loop carries no test of it.
struct Sums<'a, const VARRES: bool> {
    c: Start<'a>,
    sw: f64,
    spw: f64,
    srw: Vec2,
    svw: Vec2,
    sw_a: f64,
    spw_a: f64,
    srw_a: Vec2,
}

/// What a wall particle's sums read: the wall particle, the fluid's
/// fields, and with variable resolution the smoothing lengths.
#[derive(Clone, Copy)]
struct Start<'a> {
    kernel: Kernel,
    levels: Option<LevelFields<'a>>,
    w: usize,
    mirror: Option<&'a Mirror>,
    vel: &'a [Vec2],
    kind: &'a [Kind],
    p: &'a [f64],
    rho: &'a [f64],
}

impl<'a, const VARRES: bool> Sums<'a, VARRES> {
    fn new(c: Start<'a>) -> Self {
        Sums {
            c,
            sw: 0.0,
            spw: 0.0,
            srw: Vec2::zeros(),
            svw: Vec2::zeros(),
            // The air's sums, kept apart (two-phase runs).
            sw_a: 0.0,
            spw_a: 0.0,
            srw_a: Vec2::zeros(),
        }
    }

    /// The water's sums (W, p W, rho r W), v W, and the air's three.
    #[allow(clippy::type_complexity)]
    fn totals(self) -> (f64, f64, Vec2, Vec2, f64, f64, Vec2) {
        (
            self.sw, self.spw, self.srw, self.svw, self.sw_a, self.spw_a, self.srw_a,
        )
    }
}

impl<const VARRES: bool> Visit for Sums<'_, VARRES> {
    #[inline(always)]
    fn visit(&mut self, f: usize, r_wf: Vec2, r2: f64, m: bool) {
        let c = &self.c;
        let kf = c.kind[f];
        if !kf.is_fluid() {
            return;
        }
        let wk = match c.levels {
            Some(l) if VARRES => {
                let (hw, hf) = (l.h[c.w], l.h[f]);
                if r2 >= (hw + hf) * (hw + hf) {
                    return;
                }
                l.levels.kernel(hw, hf).w(r2.sqrt())
            }
            _ => c.kernel.w(r2.sqrt()),
        };
        let v = match (m, c.mirror) {
            (true, Some(mi)) => mi.image_vel(&c.vel[f]),
            _ => c.vel[f],
        };
        let (p, rho) = (c.p[f], c.rho[f]);
        self.svw += v * wk;
        if kf == Kind::Air {
            self.sw_a += wk;
            self.spw_a += p * wk;
            self.srw_a += r_wf * (rho * wk);
        } else {
            self.sw += wk;
            self.spw += p * wk;
            self.srw += r_wf * (rho * wk);
        }
    }
}

/// Wall pressure, density and ghost velocity by Adami extrapolation, written to
/// `out` (one entry per particle, only walls filled; reused between steps).
/// Tank walls are fixed; body particles carry the acceleration of their point
/// of the rigid body, which enters the wall pressure as (g - a_w).
pub fn adami_extrapolate(
    prm: &Params,
    cells: &CellList,
    pos: &[Vec2],
    vel: &[Vec2],
    kind: &[Kind],
    p: &[f64],
    rho: &[f64],
    body: &Kinematics,
    levels: Option<LevelFields>,
    out: &mut [WallState],
) {
    let s2 = prm.kernel.support().powi(2);
    let g = prm.gravity;
    out.par_iter_mut().enumerate().for_each(|(w, o)| {
        let acc_wall = match kind[w] {
            Kind::Fluid | Kind::Air => return,
            Kind::Wall => Vec2::zeros(),
            Kind::Body => body.acceleration_at(&pos[w]),
        };
        let mirror = prm.mirror.as_ref();
        let start = Start {
            kernel: prm.kernel,
            levels,
            w,
            mirror,
            vel,
            kind,
            p,
            rho,
        };
        let (mut sw, mut spw, mut srw, svw, sw_a, spw_a, srw_a) = match levels {
            None => cells
                .visit_neighbours(pos, &pos[w], s2, mirror, Sums::<false>::new(start))
                .totals(),
            Some(l) => {
                let r = l.reach(cells, w, &pos[w], mirror);
                cells
                    .visit_span(pos, &pos[w], r.span, r.s2, mirror, Sums::<true>::new(start))
                    .totals()
            }
        };
        let gw = g - acc_wall;
        // With no water near, the wall shows the air's pressure to both (and the
        // other way round), so a wall is never at zero pressure beside fluid.
        let p_air = (sw_a > 0.0).then(|| (spw_a + gw.dot(&srw_a)) / sw_a);
        let sv = sw + sw_a;
        if sw == 0.0 {
            (sw, spw, srw) = (sw_a, spw_a, srw_a);
        }

        *o = if sw > 0.0 {
            let pw = (spw + gw.dot(&srw)) / sw;
            WallState {
                p: pw,
                // The water's law even for air neighbours: m_w / rho_w stays the
                // wall particle's volume dx^2.
                rho: prm.eos.density(pw - prm.background()),
                ghost: vel[w] * 2.0 - svw / sv,
                p_air: p_air.unwrap_or(pw),
            }
        } else {
            WallState {
                p: prm.background(),
                rho: prm.eos.rho0,
                ghost: vel[w],
                p_air: prm.background(),
            }
        };
    });
}

/// The outward normal of the tank wall a wall particle belongs to, from its
/// position (the tank's inner corner is the origin): +y under the bottom, -x
/// past the right wall, and so on; in a corner the two added and normalised.
pub fn tank_normal(x: &Vec2, (width, height): (f64, f64)) -> Vec2 {
    let mut n = Vec2::zeros();
    if x.y < 0.0 {
        n.y += 1.0;
    }
    if x.y > height {
        n.y -= 1.0;
    }
    if x.x < 0.0 {
        n.x += 1.0;
    }
    if x.x > width {
        n.x -= 1.0;
    }
    n.try_normalize(0.0).unwrap_or_else(Vec2::zeros)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tank_normals_point_into_the_tank() {
        let t = (2.0, 1.0);
        assert_eq!(tank_normal(&Vec2::new(1.0, -0.01), t), Vec2::new(0.0, 1.0));
        assert_eq!(tank_normal(&Vec2::new(2.01, 0.5), t), Vec2::new(-1.0, 0.0));
        assert_eq!(tank_normal(&Vec2::new(1.0, 1.01), t), Vec2::new(0.0, -1.0));
        let c = tank_normal(&Vec2::new(-0.01, -0.01), t);
        assert!((c - Vec2::new(1.0, 1.0) / 2f64.sqrt()).norm() < 1e-15);
        assert_eq!(tank_normal(&Vec2::new(1.0, 0.5), t), Vec2::zeros());
    }
}
