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

fn probes(out: &Path) -> Vec<[f64; 3]> {
    std::fs::read_to_string(out.join("probes.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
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
