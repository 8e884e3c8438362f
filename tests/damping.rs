//! Absorbing boundaries: the pulse test of cases/pulse.toml (sph-methods.md E.6).
//!
//! A plane Gaussian pulse (1 kPa, w = 8 cm = 8 dx, c0 = 50 m/s) travels along a
//! 3 m channel; a probe at x = 1.5 m sees it pass (t < 0.03 s) and, from
//! t = 0.045 s on, anything reflected by the right-hand boundary. A reference run
//! in a 6 m channel gives the signal without reflection in that window. Then
//!     R_p = max |p - p_ref| over the reflected window / max |p_ref| incident,
//! the issue's definition, and R_p corrected for the pulse's own numerical
//! attenuation over the longer path: the same difference over the peak the
//! reference sees after the same 3.5 m (its probe at x = 4.5 m).

mod common;

use std::path::Path;

/// The numeric rows of a CSV output (header skipped).
fn csv_rows(path: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect()
}

fn probes(out: &Path) -> Vec<[f64; 3]> {
    csv_rows(&out.join("probes.csv"))
        .iter()
        .map(|v| [v[0], v[1], v[2]])
        .collect()
}

fn run(name: &str, set: &[&str]) -> Vec<[f64; 3]> {
    probes(&common::run_into(name, &common::load("pulse.toml", set)))
}

/// Linear interpolation of column `k` of a probe series at time t.
fn at(series: &[[f64; 3]], k: usize, t: f64) -> f64 {
    let i = series
        .partition_point(|r| r[0] < t)
        .clamp(1, series.len() - 1);
    let (a, b) = (series[i - 1], series[i]);
    a[k] + (b[k] - a[k]) * (t - a[0]) / (b[0] - a[0])
}

#[test]
fn damping_zone_absorbs_a_plane_pulse_that_a_wall_reflects() {
    let reference = run("pulse_ref", &["tank.width=6", "water.0.x=[0,6]"]);
    let wall = run("pulse_wall", &[]);
    let zone = run("pulse_zone", &[r#"damping=[{side="left"},{side="right"}]"#]);
    let incident = reference
        .iter()
        .filter(|r| r[0] < 0.03)
        .map(|r| r[1].abs())
        .fold(0.0, f64::max);
    let travelled = reference.iter().map(|r| r[2].abs()).fold(0.0, f64::max);
    println!("incident peak at the probe {incident:.1} Pa; after 3.5 m {travelled:.1} Pa (source 1000 Pa)");
    let reflected = |s: &[[f64; 3]]| {
        s.iter()
            .filter(|r| r[0] > 0.045 && r[0] <= 0.1)
            .map(|r| (r[1] - at(&reference, 1, r[0])).abs())
            .fold(0.0, f64::max)
    };
    let (rw, rz) = (reflected(&wall), reflected(&zone));
    println!(
        "R_p: wall {:.4} ({:.4} corrected for attenuation), damping zone {:.4} ({:.4})",
        rw / incident,
        rw / travelled,
        rz / incident,
        rz / travelled
    );
    // Theory: a rigid wall reflects the whole pulse (R = 1).
    assert!(
        (rw / travelled - 1.0).abs() < 0.1,
        "wall R_p {}",
        rw / travelled
    );
    assert!(rz / incident < 0.05, "damping zone R_p {}", rz / incident);
}

/// Columns t and fy of a run's body.csv.
fn force_history(out: &Path) -> (Vec<f64>, Vec<f64>) {
    csv_rows(&out.join("body.csv"))
        .iter()
        .map(|v| (v[0], v[6]))
        .unzip()
}

/// Domain size on the wedge (cases/wedge.toml at dx = 5 mm, half domain, every
/// step in body.csv). The reference sea is 2.2 m x 1.1 m: sound from the first
/// contact needs 14.3 ms to reach its bottom zone and come back, about the
/// run's 14.7 ms. A sea half as wide and half as deep (1.2 m x 0.6 m, a
/// quarter of the particles) is compared with it. The force is averaged over
/// 16 blocks of 5 % of the run over t in [0.2 T, T] (the instantaneous force
/// carries particle-scale acoustic noise of about 20 %); the deviation is the
/// largest block difference over the reference's mean force in that window.
/// With zones relaxing to the running mean (the case's): within 3 % (measured
/// 1.1 %); without zones the reflected impact sound shows (above 10 %;
/// measured 33.5 %). `python scripts/wedge_domain.py` adds zones relaxing to
/// rest (6.5 %).
#[test]
#[ignore = "long validation: bash scripts/validate.sh"]
fn a_small_sea_with_damping_zones_gives_the_large_seas_force() {
    let run = |name: &str, set: &[&str]| {
        let mut all = vec!["resolution.dx=0.005", "output.series_every=1"];
        all.extend_from_slice(set);
        let case = common::load("wedge.toml", &all);
        let t0 = std::time::Instant::now();
        let out = common::run_into(name, &case);
        let (t, f) = force_history(&out);
        (t, f, t0.elapsed().as_secs_f64())
    };
    let small = ["sea.width=1.2", "sea.depth=0.6"];
    let (tl, fl, wl) = run("domain_large", &["sea.width=2.2", "sea.depth=1.1"]);
    let end = *tl.last().unwrap();
    let edges: Vec<f64> = (0..=16).map(|i| end * (0.2 + 0.05 * i as f64)).collect();
    let blocks = |t: &[f64], f: &[f64]| -> Vec<f64> {
        edges
            .windows(2)
            .map(|e| {
                let v: Vec<f64> = t
                    .iter()
                    .zip(f)
                    .filter(|(t, _)| **t >= e[0] && **t < e[1])
                    .map(|(_, f)| *f)
                    .collect();
                v.iter().sum::<f64>() / v.len() as f64
            })
            .collect()
    };
    let reference = blocks(&tl, &fl);
    let scale = reference.iter().sum::<f64>() / reference.len() as f64;
    let deviation = |name: &str, set: &[&str]| {
        let (t, f, w) = run(name, set);
        let dev = blocks(&t, &f)
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            / scale;
        println!(
            "{name}: force deviation {:.1} % at {:.2} of the large sea's wall time",
            100.0 * dev,
            w / wl
        );
        dev
    };
    let mean = deviation("domain_small_mean", &small);
    let none = deviation("domain_small_none", &[small[0], small[1], "damping=[]"]);
    assert!(
        mean < 0.03,
        "zones relaxing to the mean: {:.1} %",
        100.0 * mean
    );
    assert!(none > 0.10, "no zones: only {:.1} %", 100.0 * none);
}

/// Long runs: the floating wedge of cases/wedge_float.toml (dx = 1 cm, c0 =
/// 28 m/s, 0.4 m of water in a closed tank 1.6 m long, half domain) for 1 s,
/// about 70 acoustic crossings of the water's depth. Its start-up radiates
/// sound; a closed tank keeps it, and the body's force rings at the tank's
/// quarter-wave depth mode, c0 / (4 H) = 17.5 Hz. The ringing amplitude is the
/// standard deviation over t in [0.5 s, 1 s] of the pair force band-passed
/// between 5 ms and 100 ms running averages (the heave is slower, the
/// particle-scale noise faster), over the body's weight. Without zones: above
/// 2 % (measured 5.3 %), with its spectral peak within 3 Hz of 17.5 Hz. With
/// default zones on the right and the bottom: a tenth of that at most
/// (measured 0.3 %).
#[test]
fn long_runs_are_free_of_the_ringing_of_a_closed_tank() {
    let run = |name: &str, zones: &str| {
        let case = common::load(
            "wedge_float.toml",
            &["time.end=1.0", "output.series_every=1", zones],
        );
        force_history(&common::run_into(name, &case))
    };
    let weight = 11.085 * 9.81;
    let dt = 1e-4;
    let grid: Vec<f64> = (0..=10_000).map(|i| i as f64 * dt).collect();
    let on_grid = |t: &[f64], f: &[f64]| -> Vec<f64> {
        grid.iter()
            .map(|&x| {
                let i = t.partition_point(|&s| s < x).clamp(1, t.len() - 1);
                f[i - 1] + (f[i] - f[i - 1]) * (x - t[i - 1]) / (t[i] - t[i - 1])
            })
            .collect()
    };
    let running = |v: &[f64], w: f64| -> Vec<f64> {
        let k = (w / dt / 2.0).round() as usize;
        (0..v.len())
            .map(|i| {
                let (a, b) = (i.saturating_sub(k), (i + k).min(v.len() - 1));
                v[a..=b].iter().sum::<f64>() / (b - a + 1) as f64
            })
            .collect()
    };
    let ringing = |name: &str, zones: &str| {
        let (t, f) = run(name, zones);
        let g = on_grid(&t, &f);
        let band: Vec<f64> = running(&g, 0.005)
            .iter()
            .zip(running(&g, 0.1))
            .map(|(a, b)| a - b)
            .collect();
        let late: Vec<f64> = grid
            .iter()
            .zip(&band)
            .filter(|(t, _)| **t >= 0.5 && **t <= 0.95)
            .map(|(_, b)| *b)
            .collect();
        let mean = late.iter().sum::<f64>() / late.len() as f64;
        let rms = (late.iter().map(|b| (b - mean).powi(2)).sum::<f64>() / late.len() as f64).sqrt();
        // The strongest frequency between 5 and 50 Hz (a direct Fourier sum).
        let peak = (10..=100)
            .map(|k| k as f64 * 0.5)
            .map(|hz| {
                let w = 2.0 * std::f64::consts::PI * hz;
                let (c, s) = late.iter().enumerate().fold((0.0, 0.0), |(c, s), (i, b)| {
                    let x = w * i as f64 * dt;
                    (c + (b - mean) * x.cos(), s + (b - mean) * x.sin())
                });
                (hz, c * c + s * s)
            })
            .fold((0.0, 0.0), |m, p| if p.1 > m.1 { p } else { m })
            .0;
        println!(
            "{name}: ringing {:.2} % of the weight, strongest at {peak} Hz",
            100.0 * rms / weight
        );
        (rms / weight, peak)
    };
    let (closed, hz) = ringing("float_no_zones", "damping=[]");
    let (zoned, _) = ringing("float_zones", r#"damping=[{side="right"},{side="bottom"}]"#);
    assert!(
        closed > 0.02,
        "the closed tank rings at only {:.2} %",
        100.0 * closed
    );
    assert!((hz - 17.5).abs() <= 3.0, "the closed tank rings at {hz} Hz");
    assert!(zoned < 0.1 * closed, "with zones: {:.2} %", 100.0 * zoned);
}
