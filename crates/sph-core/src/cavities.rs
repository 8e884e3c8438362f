//! Sealed air under the adiabatic gas law (`air.cavities = "adiabatic"`).
//!
//! The air's own Tait law takes the water's sound speed by default, so that
//! the time step stays the water's, and is then some 70 times softer than
//! air at atmospheric pressure: a sealed cavity is squeezed to about half
//! its volume before it balances. Real air (c = 343 m/s) costs c/c_water
//! times the steps. But a cavity much smaller than the air's acoustic
//! wavelength (343 m/s over the cavity's own period: metres, against
//! centimetres of cavity) has one pressure throughout, set by its volume,
//! the homogeneous air pocket of wave-impact models (Bagnold 1939, J. Inst.
//! Civ. Eng. 12:202; Topliss, Cooker & Peregrine 1992, ICCE 23):
//!     (p_c + p_atm) V^gamma = (p_atm) V_atm^gamma,
//! with V the cavity's volume and V_atm the volume its air takes at the
//! atmosphere's pressure. So each step:
//! - the air is cut into cavities: air particles closer than 1.5 times
//!   their spacing sqrt(m / rho) are of one cavity (a lattice's nearest and
//!   diagonal neighbours, but not two particles either side of one of water);
//! - a cavity is open when it holds air of the atmosphere: the air
//!   particles on a free surface at the start (their kernel filling by
//!   every particle, sum_b V_b W_ab, below 0.9, away from walls and bodies;
//!   1 inside, about 0.8 in the row under a flat surface), which stay on
//!   the air's free edge. (Tested step by step, the
//!   filling flags voids in a ringing cavity, 0.68 to 0.75, and misses the
//!   surface of expanded air, whose particles' volumes m / rho have grown.)
//!   Open air keeps the soft law, and each particle
//!   records the density it would have at the atmosphere's pressure,
//!   rho_atm = rho (p_atm / (p_atm + p))^(1/gamma); so does a pocket of
//!   fewer particles than a kernel support holds, pi (2h / dx)^2 (21 at
//!   h = 1.3 dx): not resolved, such as an air particle mixed into the water;
//! - a sealed cavity keeps its particles' rho_atm (its air's mass and its
//!   state at sealing), so V_atm = sum m / rho_atm, V = sum m / rho, and
//!   p_c = p_atm [(V_atm / V)^gamma - 1];
//!   each of its particles takes p_c plus the soft law of its density about
//!   the cavity's mean, rho_0 rho / rho_mean, which keeps the air's
//!   particles in order at the soft law's (affordable) stiffness; and the
//!   uniform p_c is taken out of its own air's acceleration
//!   ([`Cavities::remove_uniform_push`]).
//!
//! At sealing p_c is the cavity's mean soft pressure, so nothing jumps; air
//! that opens again takes the soft law again. The cavity's volume follows
//! the continuity equation, so the water's motion sets it; its uniform
//! pressure pushes on the water only at the interface, so the time step
//! stays the soft air's.
//!
//! Deterministic for any thread count: the cut is a serial union-find in
//! the sorted order (each cavity's root its lowest index) and the sums run
//! in that order; a split run gathers every rank's air to every rank for
//! the cut, so it finds the cavities one process finds.

use crate::cells::CellList;
use crate::params::Params;
use crate::particles::{Kind, Particles};
use rayon::prelude::*;
use std::ops::Range;

/// The filling below which an air particle of the scene as built is on a
/// free surface: on its lattice the row under a flat surface fills 0.79 to
/// 0.84 at h = 1.3 dx, the next 1.006 (the air tank); a corner less. Air
/// within the support of a wall or body particle is not counted: a body's
/// layers need not fill the support (the wedge's hollow inside leaves the
/// air on its face at 0.76 to 0.91).
const SURFACE_FILLING: f64 = 0.9;
/// Air particles closer than this many spacings sqrt(m / rho) are of one cavity.
const LINK: f64 = 1.5;

/// The cavities of the last step: each air particle's sealed-cavity
/// pressure and mean density (0: open air, which keeps the soft law).
#[derive(Debug, Default, Clone)]
pub struct Cavities {
    /// Gauge pressure p_c of the particle's sealed cavity (Pa); 0 when open.
    pub p: Vec<f64>,
    /// Mean density M / V of the particle's sealed cavity; 0 when open.
    pub rho_mean: Vec<f64>,
    /// The sealed cavities of the last step, largest first.
    pub sealed: Vec<Cavity>,
    parent: Vec<u32>,
    comp: Vec<u32>,
    /// Whether the atmosphere's particles have been marked (the first call).
    anchored: bool,
}

/// One sealed cavity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cavity {
    /// Its air particles.
    pub particles: usize,
    /// Volume (m^2 per unit depth; half of it in a symmetric scene's half).
    pub volume: f64,
    /// The volume its air takes at the atmosphere's pressure.
    pub volume_atm: f64,
    /// Gauge pressure (Pa).
    pub pressure: f64,
    /// Volume-weighted centre of its air (m).
    pub centre: crate::particles::Vec2,
}

/// rho_atm of a particle of open air with soft gauge pressure `p`.
#[inline]
pub fn rho_at_atmosphere(rho: f64, p: f64, p_atm: f64, gamma: f64) -> f64 {
    rho * (p_atm / (p_atm + p).max(1e-6 * p_atm)).powf(1.0 / gamma)
}

/// Each air particle's rho_atm at the start of a run: rho0, the scene
/// having made its air by the adiabatic law (`AirPhase::initial_density`).
pub fn initial_rho_atm(prm: &Params, pt: &Particles) -> Vec<f64> {
    match prm.air.as_ref() {
        Some(a) if a.adiabatic.is_some() => pt
            .kind
            .iter()
            .map(|k| if *k == Kind::Air { a.eos.rho0 } else { 0.0 })
            .collect(),
        _ => Vec::new(),
    }
}

fn find(parent: &mut [u32], mut i: u32) -> u32 {
    while parent[i as usize] != i {
        let up = parent[parent[i as usize] as usize];
        parent[i as usize] = up;
        i = up;
    }
    i
}

/// One air particle of the cut, gathered from its rank.
struct AirParticle {
    id: u32,
    x: crate::particles::Vec2,
    m: f64,
    rho: f64,
    /// rho_atm, negative for the atmosphere's air.
    atm: f64,
}

/// Mark the atmosphere's air, once, on the scene as built: the particles on
/// a free surface, by a negative rho_atm (carried by the sort and the
/// checkpoint with it).
fn mark_atmosphere(prm: &Params, cells: &CellList, pt: &mut Particles, own: Range<usize>) {
    let kernel = prm.kernel;
    let s2 = kernel.support().powi(2);
    let mirror = prm.mirror.as_ref();
    let (pos, kind, mass, rho) = (&pt.pos, &pt.kind, &pt.mass, &pt.rho);
    let dx2 = prm.dx * prm.dx;
    let surface: Vec<bool> = own
        .clone()
        .into_par_iter()
        .map(|a| {
            if kind[a] != Kind::Air {
                return false;
            }
            let (mut s, mut solid) = (0.0, false);
            cells.for_each_neighbour(pos, &pos[a], s2, mirror, |b, _, r2, _| {
                let v = if kind[b].is_fluid() {
                    mass[b] / rho[b]
                } else {
                    solid = true;
                    dx2
                };
                s += v * kernel.w(r2.sqrt());
            });
            s < SURFACE_FILLING && !solid
        })
        .collect();
    for (k, low) in surface.iter().enumerate() {
        if *low {
            let r = &mut pt.rho_atm[own.start + k];
            *r = -r.abs();
        }
    }
}

/// Every rank's own air, in the sorted order (one process: its own).
fn gather_air(
    pt: &Particles,
    own: Range<usize>,
    domain: Option<&crate::domain::Domain>,
) -> Vec<AirParticle> {
    const REC: usize = 4 + 5 * 8;
    let mut mine = Vec::new();
    for a in own.filter(|&a| pt.kind[a] == Kind::Air) {
        mine.extend_from_slice(&pt.id[a].to_le_bytes());
        for x in [
            pt.pos[a].x,
            pt.pos[a].y,
            pt.mass[a],
            pt.rho[a],
            pt.rho_atm[a],
        ] {
            mine.extend_from_slice(&x.to_le_bytes());
        }
    }
    let all = match domain {
        Some(d) => d.all_gather(mine).concat(),
        None => mine,
    };
    all.chunks_exact(REC)
        .map(|b| {
            let f = |j: usize| {
                f64::from_le_bytes(b[4 + 8 * j..12 + 8 * j].try_into().expect("8 bytes"))
            };
            AirParticle {
                id: u32::from_le_bytes(b[..4].try_into().expect("4 bytes")),
                x: crate::particles::Vec2::new(f(0), f(1)),
                m: f(2),
                rho: f(3),
                atm: f(4),
            }
        })
        .collect()
}

/// The cut: a union-find over the air in the sorted order, roots the lowest
/// index, on a grid of the kernel's support (with the mirror images of a
/// symmetric scene): the partition and its numbering do not depend on the
/// search's order, nor on the thread or rank count. Air particles closer
/// than 1.5 times their spacing sqrt(m / rho), and within the kernel's
/// support, are of one cavity.
fn link(prm: &Params, air: &[AirParticle], parent: &mut Vec<u32>) {
    let g = air.len();
    let support = prm.kernel.support();
    let s2 = support * support;
    let mirror = prm.mirror.as_ref();
    let cell = |x: &crate::particles::Vec2| {
        (
            (x.x / support).floor() as i64,
            (x.y / support).floor() as i64,
        )
    };
    let mut order: Vec<(i64, i64, u32)> = (0..g)
        .map(|k| {
            let c = cell(&air[k].x);
            (c.0, c.1, k as u32)
        })
        .collect();
    order.sort_unstable();
    let run = |c: (i64, i64)| {
        let lo = order.partition_point(|e| (e.0, e.1) < c);
        let hi = order.partition_point(|e| (e.0, e.1) <= c);
        &order[lo..hi]
    };
    parent.clear();
    parent.extend(0..g as u32);
    let spacing2 = |k: usize| air[k].m / air[k].rho;
    let images: &[bool] = if mirror.is_some() {
        &[false, true]
    } else {
        &[false]
    };
    for k in 0..g {
        let x = air[k].x;
        for &img in images {
            let xs = match (img, mirror) {
                (true, Some(m)) => crate::particles::Vec2::new(2.0 * m.x0 - x.x, x.y),
                _ => x,
            };
            let c = cell(&xs);
            for dy in -1..=1 {
                for dx in -1..=1 {
                    for e in run((c.0 + dx, c.1 + dy)) {
                        let j = e.2 as usize;
                        if j == k && !img {
                            continue;
                        }
                        let r2 = (air[j].x - xs).norm_squared();
                        if r2 >= s2 || r2 >= LINK * LINK * spacing2(k).max(spacing2(j)) {
                            continue;
                        }
                        let (ra, rb) = (find(parent, k as u32), find(parent, j as u32));
                        if ra != rb {
                            let (lo, hi) = (ra.min(rb), ra.max(rb));
                            parent[hi as usize] = lo;
                        }
                    }
                }
            }
        }
    }
}

/// Pressure of particle `i` of kind `k` at density `rho`: a sealed
/// cavity's p_c and the soft law about its mean, else the phase's law
/// (`cavities` None: no adiabatic law in the run).
#[inline]
pub fn pressure(cavities: Option<&Cavities>, prm: &Params, i: usize, k: Kind, rho: f64) -> f64 {
    match (cavities, k, prm.air.as_ref()) {
        (Some(c), Kind::Air, Some(a)) if c.rho_mean.get(i).is_some_and(|&r| r > 0.0) => {
            a.eos.pressure(rho * a.eos.rho0 / c.rho_mean[i]) + c.p[i] + a.background
        }
        _ => prm.pressure(k, rho),
    }
}

impl Cavities {
    /// Cut the air into cavities, update open air's rho_atm in `pt` and
    /// each sealed cavity's pressure. The cut is made on every rank's own
    /// air together (`domain`: each rank gathers all of it, in the sorted
    /// order), so a split run finds what one process finds, bit for bit.
    pub fn update(
        &mut self,
        prm: &Params,
        cells: &CellList,
        pt: &mut Particles,
        domain: Option<&crate::domain::Domain>,
    ) {
        let Some(air) = prm.air.as_ref() else { return };
        let Some(p_atm) = air.adiabatic else { return };
        let eos = air.eos;
        let n = pt.len();
        let own = domain.map_or(0..n, |d| d.own.clone());
        let kernel = prm.kernel;
        if !self.anchored {
            self.anchored = true;
            mark_atmosphere(prm, cells, pt, own.clone());
        }
        let all = gather_air(pt, own, domain);
        let g = all.len();
        link(prm, &all, &mut self.parent);
        let support = kernel.support();
        let kind = &pt.kind;
        let rho = &pt.rho;
        // Each cavity's sums, in the sorted order.
        struct Sum {
            open: bool,
            v: f64,
            v_atm: f64,
            m: f64,
            count: usize,
            xv: crate::particles::Vec2,
        }
        self.comp.clear();
        self.comp.resize(g, u32::MAX);
        let mut sums: Vec<Sum> = Vec::new();
        for (k, q) in all.iter().enumerate() {
            let r = find(&mut self.parent, k as u32) as usize;
            if self.comp[r] == u32::MAX {
                self.comp[r] = sums.len() as u32;
                sums.push(Sum {
                    open: false,
                    v: 0.0,
                    v_atm: 0.0,
                    m: 0.0,
                    count: 0,
                    xv: crate::particles::Vec2::zeros(),
                });
            }
            let c = self.comp[r];
            self.comp[k] = c;
            let s = &mut sums[c as usize];
            let v = q.m / q.rho;
            s.open |= q.atm < 0.0;
            s.v += v;
            s.xv += q.x * v;
            s.v_atm += q.m / q.atm.abs();
            s.m += q.m;
            s.count += 1;
        }
        let gamma = eos.gamma;
        // A pocket of fewer particles than a kernel support holds is not
        // resolved (an air particle the water has mixed in, say): it keeps
        // the soft law, as the air of an unresolved bubble would.
        let resolved = (std::f64::consts::PI * (support / prm.dx).powi(2)).floor() as usize;
        for s in sums.iter_mut() {
            s.open |= s.count < resolved;
        }
        let law: Vec<(f64, f64)> = sums
            .iter()
            .map(|s| {
                if s.open {
                    (0.0, 0.0)
                } else {
                    (p_atm * ((s.v_atm / s.v).powf(gamma) - 1.0), s.m / s.v)
                }
            })
            .collect();
        self.sealed = sums
            .iter()
            .zip(&law)
            .filter(|(s, _)| !s.open)
            .map(|(s, l)| Cavity {
                particles: s.count,
                volume: s.v,
                volume_atm: s.v_atm,
                pressure: l.0,
                centre: s.xv / s.v,
            })
            .collect();
        self.sealed.sort_by(|x, y| {
            y.particles
                .cmp(&x.particles)
                .then(x.volume.total_cmp(&y.volume))
        });
        // Back to the local particles (own and halo) by id.
        let mut by_id: Vec<(u32, u32)> = (0..g).map(|k| (all[k].id, self.comp[k])).collect();
        by_id.sort_unstable();
        self.p.resize(n, 0.0);
        self.rho_mean.resize(n, 0.0);
        let id = &pt.id;
        self.p
            .par_iter_mut()
            .zip(self.rho_mean.par_iter_mut())
            .zip(pt.rho_atm.par_iter_mut())
            .enumerate()
            .for_each(|(a, ((p, rm), ra))| {
                (*p, *rm) = (0.0, 0.0);
                if kind[a] != Kind::Air {
                    return;
                }
                let Ok(k) = by_id.binary_search_by_key(&id[a], |e| e.0) else {
                    return;
                };
                (*p, *rm) = law[by_id[k].1 as usize];
                if *rm == 0.0 {
                    let r = rho_at_atmosphere(rho[a], eos.pressure(rho[a]), p_atm, gamma);
                    *ra = if *ra < 0.0 { -r } else { r };
                }
            });
    }

    /// Take the uniform part of each sealed cavity's pressure out of its own
    /// air's acceleration. The pressure term is
    ///     dv_a/dt = -(1 / rho_a) sum_b V_b (p_a + p_b) grad_a W_ab,
    /// and p -> p - p_c changes it by (2 p_c / rho_a) sum_b V_b grad_a W_ab,
    /// the kernel's zeroth-order error, which vanishes for a full, ordered
    /// support and is otherwise a push of p_c / rho_a per unit of disorder:
    /// with the air's density a thousandth of the water's, kilopascals of
    /// cavity pressure drive the air against the walls. So the air moves
    /// with its pressure's differences only, as it would in a compact
    /// cavity; the water beside it still feels the whole pressure (the
    /// pairs' reaction is not changed, so momentum is conserved to that
    /// zeroth-order error).
    pub fn remove_uniform_push(&self, prm: &Params, cells: &CellList, pt: &mut Particles) {
        if self.sealed.is_empty() {
            return;
        }
        let kernel = prm.kernel;
        let s2 = kernel.support().powi(2);
        let mirror = prm.mirror.as_ref();
        let (pos, mass, rho, kind) = (&pt.pos, &pt.mass, &pt.rho, &pt.kind);
        pt.acc.par_iter_mut().enumerate().for_each(|(a, acc)| {
            if kind[a] != Kind::Air || self.rho_mean[a] == 0.0 {
                return;
            }
            let mut s = crate::particles::Vec2::zeros();
            cells.for_each_neighbour(pos, &pos[a], s2, mirror, |b, r_ab, r2, _| {
                s += r_ab * (kernel.f(r2.sqrt()) * mass[b] / rho[b]);
            });
            *acc += s * (2.0 * self.p[a] / rho[a]);
        });
    }

    /// Heap bytes held.
    pub fn heap_bytes(&self) -> usize {
        use crate::particles::vec_bytes;
        vec_bytes(&self.p)
            + vec_bytes(&self.rho_mean)
            + vec_bytes(&self.parent)
            + vec_bytes(&self.comp)
    }
}
