//! Post-processing of wedge-entry results in similarity coordinates, shared by
//! the tests, the CLI and the Python module.

/// One bin of a Cp profile: centre of the z/(V t) bin, mean, standard deviation,
/// and the number of samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfileBin {
    pub z: f64,
    pub mean: f64,
    pub std: f64,
    pub n: usize,
}

/// Average Cp samples (t, z/(V t), Cp) with t in [t0, t1] into bins of width
/// `w` over [z0, z1). Empty bins are left out.
pub fn cp_profile(
    rows: &[[f64; 3]],
    t0: f64,
    t1: f64,
    z0: f64,
    z1: f64,
    w: f64,
) -> Vec<ProfileBin> {
    let nb = ((z1 - z0) / w).round() as usize;
    let mut acc = vec![(0.0, 0.0, 0usize); nb];
    for r in rows {
        if r[0] < t0 || r[0] > t1 || r[1] < z0 || r[1] >= z1 {
            continue;
        }
        let b = (((r[1] - z0) / w) as usize).min(nb - 1);
        acc[b].0 += r[2];
        acc[b].1 += r[2] * r[2];
        acc[b].2 += 1;
    }
    acc.iter()
        .enumerate()
        .filter(|(_, a)| a.2 > 0)
        .map(|(i, &(s, s2, n))| {
            let mean = s / n as f64;
            ProfileBin {
                z: z0 + (i as f64 + 0.5) * w,
                mean,
                std: (s2 / n as f64 - mean * mean).max(0.0).sqrt(),
                n,
            }
        })
        .collect()
}

/// The bin with the largest mean.
pub fn peak(profile: &[ProfileBin]) -> Option<ProfileBin> {
    profile.iter().copied().fold(None, |best, b| match best {
        Some(p) if p.mean >= b.mean => Some(p),
        _ => Some(b),
    })
}

/// Least-squares slope k of f = k t through the origin, over samples with t in
/// [t0, t1], and the coefficient of determination of that fit.
pub fn slope_through_origin(t: &[f64], f: &[f64], t0: f64, t1: f64) -> (f64, f64) {
    let pts: Vec<(f64, f64)> = t
        .iter()
        .zip(f)
        .filter(|(&ti, _)| ti >= t0 && ti <= t1)
        .map(|(&a, &b)| (a, b))
        .collect();
    let k =
        pts.iter().map(|(a, b)| a * b).sum::<f64>() / pts.iter().map(|(a, _)| a * a).sum::<f64>();
    let mean = pts.iter().map(|p| p.1).sum::<f64>() / pts.len() as f64;
    let ss_res: f64 = pts.iter().map(|(a, b)| (b - k * a).powi(2)).sum();
    let ss_tot: f64 = pts.iter().map(|(_, b)| (b - mean).powi(2)).sum();
    (k, 1.0 - ss_res / ss_tot)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_bins_and_peak() {
        let rows: Vec<[f64; 3]> = (0..100)
            .map(|i| {
                let z = -1.0 + i as f64 * 0.015;
                [1.0, z, 5.0 - (z - 0.2).powi(2)]
            })
            .collect();
        let p = cp_profile(&rows, 0.5, 2.0, -1.0, 0.5, 0.1);
        assert_eq!(p.len(), 15);
        let pk = peak(&p).unwrap();
        assert!(
            (pk.z - 0.15).abs() < 1e-9 || (pk.z - 0.25).abs() < 1e-9,
            "{pk:?}"
        );
        let (k, r2) = slope_through_origin(&[1.0, 2.0, 3.0], &[2.0, 4.0, 6.0], 0.0, 5.0);
        assert!((k - 2.0).abs() < 1e-12 && (r2 - 1.0).abs() < 1e-12);
    }
}

use crate::cells::CellList;
use crate::kernel::Kernel;
use crate::particles::Vec2;
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;

/// How [`interpolate`] reconstructs a field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interp {
    /// Zeroth order: sum f_j W V_j / sum W V_j.
    Shepard,
    /// First order (moving least squares with the kernel as weight): exact for
    /// linear fields wherever the neighbours span the plane; falls back to
    /// Shepard where they do not.
    Linear,
}

/// Kernel interpolation of a particle field at points. Returns, per point, the
/// value and the kernel-support filling sum W V_j (1 inside the fluid; a point
/// with none, or outside the particles' grid, gets value NaN and filling 0).
pub fn interpolate(
    kernel: &Kernel,
    pos: &[Vec2],
    vol: &[f64],
    values: &[f64],
    points: &[Vec2],
    method: Interp,
) -> Vec<(f64, f64)> {
    let mut cells = CellList::default();
    let mut order = Vec::new();
    cells.build(pos, kernel.support(), &mut order);
    let sorted: Vec<Vec2> = order.iter().map(|&o| pos[o as usize]).collect();
    let s2 = kernel.support().powi(2);
    points
        .par_iter()
        .map(|x| {
            if !cells.contains(x) {
                return (f64::NAN, 0.0);
            }
            let (mut num, mut den) = (0.0, 0.0);
            let mut a = Matrix3::<f64>::zeros();
            let mut b = Vector3::<f64>::zeros();
            cells.for_each_neighbour(&sorted, x, s2, None, |j, r, r2, _| {
                let o = order[j] as usize;
                let wv = kernel.w(r2.sqrt()) * vol[o];
                num += values[o] * wv;
                den += wv;
                if method == Interp::Linear {
                    // Basis [1, x_j - x, y_j - y]; r = x - x_j.
                    let p = Vector3::new(1.0, -r.x, -r.y);
                    a += p * p.transpose() * wv;
                    b += p * (values[o] * wv);
                }
            });
            if den <= 0.0 {
                return (f64::NAN, 0.0);
            }
            let shepard = num / den;
            let value = match method {
                Interp::Shepard => shepard,
                Interp::Linear => {
                    // A well-conditioned system needs neighbours around the point.
                    let scale = a[(0, 0)] * a[(0, 0)] * kernel.h.powi(4);
                    if a.determinant().abs() > 1e-6 * scale {
                        a.lu().solve(&b).map_or(shepard, |c| c[0])
                    } else {
                        shepard
                    }
                }
            };
            (value, den)
        })
        .collect()
}

/// Free-surface particles by the divergence of position (Lee et al. 2008;
/// Marrone et al. 2010): div r = - sum_j V_j r_ij . grad_i W_ij is 2 inside a
/// 2D fluid and drops near a free surface; a particle with div r below
/// `threshold` (1.5 is usual) is on the surface.
pub fn free_surface(kernel: &Kernel, pos: &[Vec2], vol: &[f64], threshold: f64) -> Vec<bool> {
    let mut cells = CellList::default();
    let mut order = Vec::new();
    cells.build(pos, kernel.support(), &mut order);
    let sorted: Vec<Vec2> = order.iter().map(|&o| pos[o as usize]).collect();
    let s2 = kernel.support().powi(2);
    let mut out = vec![false; pos.len()];
    let flags: Vec<(usize, bool)> = (0..sorted.len())
        .into_par_iter()
        .map(|i| {
            let mut div = 0.0;
            cells.for_each_neighbour(&sorted, &sorted[i], s2, None, |j, r, r2, _| {
                if j != i {
                    div -= vol[order[j] as usize] * kernel.f(r2.sqrt()) * r.norm_squared();
                }
            });
            (order[i] as usize, div < threshold)
        })
        .collect();
    for (k, f) in flags {
        out[k] = f;
    }
    out
}

/// Cp samples (t, z/(V t), Cp) of one probe sample of a constant-speed wedge
/// entry: the valid probes on the inclined faces (faces 0 and 1), with z the
/// surface point's height above the undisturbed free surface `y_free`, t the
/// time since first contact `t_contact`, and Cp = p / (rho0 V^2 / 2). The same
/// rows as DIR/cp.csv.
#[allow(clippy::too_many_arguments)]
pub fn cp_rows(
    time: f64,
    keel_y: f64,
    surface_y: &[f64],
    face: &[u32],
    pressure: &[f64],
    valid: &[bool],
    y_free: f64,
    speed: f64,
    t_contact: f64,
    rho0: f64,
) -> Vec<[f64; 3]> {
    let t = time - t_contact;
    if t <= 0.0 {
        return Vec::new();
    }
    let q = 0.5 * rho0 * speed * speed;
    (0..surface_y.len())
        .filter(|&k| face[k] < 2 && valid[k])
        .map(|k| {
            [
                time,
                (keel_y + surface_y[k] - y_free) / (speed * t),
                pressure[k] / q,
            ]
        })
        .collect()
}

/// The force of the probe pressures on a body, F = - sum_k p_k n_k ds_k (N/m);
/// invalid (dry) samples count as zero.
pub fn probe_force(normals: &[Vec2], ds: &[f64], pressure: &[f64], valid: &[bool]) -> Vec2 {
    (0..normals.len())
        .filter(|&k| valid[k])
        .fold(Vec2::zeros(), |f, k| f - normals[k] * (pressure[k] * ds[k]))
}

#[cfg(test)]
mod interp_tests {
    use super::*;
    use crate::kernel::KernelKind;

    #[test]
    fn linear_interpolation_is_exact_for_a_linear_field() {
        let dx = 0.1;
        let k = Kernel::new(KernelKind::Wendland, 1.3 * dx);
        let pos: Vec<Vec2> = (0..20)
            .flat_map(|i| {
                (0..20).map(move |j| Vec2::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx))
            })
            .collect();
        let f = |p: &Vec2| 3.0 + 2.0 * p.x - 5.0 * p.y;
        let vals: Vec<f64> = pos.iter().map(f).collect();
        let vol = vec![dx * dx; pos.len()];
        let pts = [
            Vec2::new(0.73, 1.11),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.512, 0.9),
        ];
        for (x, (v, s)) in pts
            .iter()
            .zip(interpolate(&k, &pos, &vol, &vals, &pts, Interp::Linear))
        {
            assert!((v - f(x)).abs() < 1e-9, "{v} vs {}", f(x));
            assert!((s - 1.0).abs() < 0.05);
        }
        // A lattice interior is a fluid bulk; its edge a free surface.
        let fs = free_surface(&k, &pos, &vol, 1.5);
        let inner = pos
            .iter()
            .zip(&fs)
            .filter(|(p, _)| p.x > 0.5 && p.x < 1.5 && p.y > 0.5 && p.y < 1.5);
        assert!(inner.clone().all(|(_, f)| !f));
        let edge = pos.iter().zip(&fs).filter(|(p, _)| p.x < 0.1);
        assert!(edge.clone().all(|(_, f)| *f));
    }
}

/// The air cavity above a body that has gone under, on a symmetry plane (or
/// the body's centre line) at `x0`, from one frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Cavity {
    /// Whether water has closed over the cavity: on the plane, the lowest water
    /// above the body's lid is more than 2 dx above the lid and below the
    /// undisturbed surface.
    pub sealed: bool,
    /// Height of that water (m): the closure point once sealed.
    pub closure_y: f64,
    /// Mean pressure of the air in the cavity (Pa; NaN without air there).
    pub air_pressure: f64,
    /// Air particles in the cavity.
    pub air_particles: usize,
    /// Mean pressure of the water lining the cavity: the water's surface
    /// particles in the cavity region (Pa; NaN without any).
    pub lining_pressure: f64,
}

/// Find the cavity over a body whose lid is at `lid_y` and whose half-breadth
/// is `half_width`, between the plane x0 and x0 + half_width (the modelled
/// half); `water_top` is the undisturbed surface. The cavity region is
/// x in [x0, x0 + half_width], y in (lid_y, closure_y) (up to `water_top` while
/// open). Kinds as in frames: 0 water, 3 air; `surface` flags the water's
/// surface particles ([`water_surface`]).
#[allow(clippy::too_many_arguments)]
pub fn cavity(
    pos: &[Vec2],
    kind: &[u8],
    p: &[f64],
    surface: &[bool],
    x0: f64,
    lid_y: f64,
    half_width: f64,
    water_top: f64,
    dx: f64,
) -> Cavity {
    let on_plane = |x: &Vec2| x.x >= x0 - 0.5 * dx && x.x < x0 + 1.5 * dx;
    let lowest = (0..pos.len())
        .filter(|&i| kind[i] == 0 && on_plane(&pos[i]) && pos[i].y > lid_y)
        .map(|i| pos[i].y)
        .fold(f64::INFINITY, f64::min);
    let sealed = lowest > lid_y + 2.0 * dx && lowest < water_top;
    let top = if sealed { lowest } else { water_top };
    let inside =
        |x: &Vec2| x.x >= x0 - 0.5 * dx && x.x <= x0 + half_width && x.y > lid_y && x.y < top;
    let mean = |k: u8| {
        let (n, s) = (0..pos.len())
            .filter(|&i| kind[i] == k && inside(&pos[i]) && (k != 0 || surface[i]))
            .fold((0usize, 0.0), |(n, s), i| (n + 1, s + p[i]));
        (n, if n > 0 { s / n as f64 } else { f64::NAN })
    };
    let (na, pa) = mean(3);
    let (_, pw) = mean(0);
    Cavity {
        sealed,
        closure_y: if sealed { lowest } else { f64::NAN },
        air_pressure: pa,
        air_particles: na,
        lining_pressure: pw,
    }
}

/// The water's surface particles (free surface or interface with air), by
/// [`free_surface`] over the water alone; a flag per particle (false for
/// others). `vol` is each particle's volume m / rho.
pub fn water_surface(kernel: &Kernel, pos: &[Vec2], kind: &[u8], vol: &[f64]) -> Vec<bool> {
    let idx: Vec<usize> = (0..pos.len()).filter(|&i| kind[i] == 0).collect();
    let wp: Vec<Vec2> = idx.iter().map(|&i| pos[i]).collect();
    let wv: Vec<f64> = idx.iter().map(|&i| vol[i]).collect();
    let flags = free_surface(kernel, &wp, &wv, 1.5);
    let mut out = vec![false; pos.len()];
    for (k, &i) in idx.iter().enumerate() {
        out[i] = flags[k];
    }
    out
}
