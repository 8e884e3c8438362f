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
