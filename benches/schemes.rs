//! Variants of the step head to head (issue 10): `cargo bench -p sph-core --bench schemes`.
//!
//! The dam break (cases/dam_break.toml) at dx = SPH_SCHEMES_DX (default 0.01 m,
//! 23,018 particles) and h/dx = SPH_SCHEMES_H (default the case's 1.3), on 1 and
//! on all threads, in the variants of SPH_SCHEMES_COMPARE:
//!   - `schemes` (the default): the default symplectic scheme (two neighbour
//!     passes per step) against `time.scheme = "verlet"` (one fused pass);
//!   - `pairs`: `resolution.pair_loop = "gather"` against the default "half"
//!     (each pair of a block once), with each scheme.
//!
//! The simulations are stepped in alternating chunks, so that the drifts of a
//! shared machine fall on all alike, and the figures are medians over the
//! chunks, with the ratios to the first variant taken chunk by chunk:
//!   - ns per particle-step of a whole step, and the step over the bare kernel
//!     sum (`Simulation::bare_kernel_sum`) timed beside it on the same state;
//!   - the wall time of a whole run to t = SPH_SCHEMES_END (default 0.3 s;
//!     0 skips the runs, whose columns then read 0 and NaN), without output,
//!     and its particle-steps per second
//!     per core.

use rayon::ThreadPoolBuilder;
use sph_core::config::{Case, PairLoop, Scheme};
use sph_core::Simulation;
use std::time::Instant;

fn env_f64(name: &str, default: f64) -> f64 {
    std::env::var(name)
        .ok()
        .map(|s| {
            s.parse()
                .unwrap_or_else(|_| panic!("{name} must be a number"))
        })
        .unwrap_or(default)
}

/// A variant: its name, scheme and pair loop.
type Variant = (&'static str, Scheme, PairLoop);

fn dam_break(dx: f64, h_over_dx: Option<f64>, v: &Variant) -> Simulation {
    let path = format!("{}/../../cases/dam_break.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("the shipped case");
    let mut case: Case = toml::from_str(&text).expect("the shipped case parses");
    case.resolution.dx = dx;
    if let Some(h) = h_over_dx {
        case.resolution.h_over_dx = h;
    }
    case.time.scheme = v.1;
    case.resolution.pair_loop = v.2;
    Simulation::new(&case).expect("the shipped case builds")
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Seconds taken by `f`.
fn timed(f: impl FnOnce()) -> f64 {
    let t = Instant::now();
    f();
    t.elapsed().as_secs_f64()
}

fn main() {
    let dx = env_f64("SPH_SCHEMES_DX", 0.01);
    let end = env_f64("SPH_SCHEMES_END", 0.3);
    let h = std::env::var("SPH_SCHEMES_H")
        .ok()
        .map(|_| env_f64("SPH_SCHEMES_H", 1.3));
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    use {PairLoop::*, Scheme::*};
    let variants: Vec<Variant> = match std::env::var("SPH_SCHEMES_COMPARE").as_deref() {
        Ok("pairs") => vec![
            ("gather", Symplectic, Gather),
            ("half", Symplectic, Half),
            ("gather verlet", Verlet, Gather),
            ("half verlet", Verlet, Half),
        ],
        Ok("schemes") | Err(_) => vec![("symplectic", Symplectic, Half), ("verlet", Verlet, Half)],
        Ok(other) => panic!("SPH_SCHEMES_COMPARE must be schemes or pairs, got {other}"),
    };
    let nv = variants.len();
    println!(
        "dam break, dx = {dx} m, h/dx = {}, whole runs to t = {end} s; medians over alternating chunks",
        h.map_or("the case's".to_string(), |h| h.to_string())
    );
    println!(
        "{:>14} {:>7} {:>9} {:>11} {:>9} {:>9} {:>8} {:>10} {:>13}",
        "variant",
        "threads",
        "particles",
        "ns/p-step",
        "bare ns",
        "step/bare",
        "steps",
        "run s",
        "p-steps/s/core"
    );
    let mut threads = vec![1];
    if cores > 1 {
        threads.push(cores);
    }
    for t in threads {
        let pool = ThreadPoolBuilder::new().num_threads(t).build().unwrap();
        pool.install(|| {
            // Per-step cost, 20 steps from the lattice on, chunks of 5 steps.
            let mut sims: Vec<_> = variants.iter().map(|v| dam_break(dx, h, v)).collect();
            let n = sims[0].particles.len() as f64;
            for s in sims.iter_mut() {
                for _ in 0..20 {
                    s.step().unwrap();
                }
            }
            let (mut step, mut over) = (vec![vec![]; nv], vec![vec![]; nv]);
            let mut bare = vec![vec![]; nv];
            let mut ratio = vec![vec![]; nv];
            let mut sums = Vec::new();
            for _ in 0..30 {
                let mut per = vec![0.0; nv];
                for (k, s) in sims.iter_mut().enumerate() {
                    let b = timed(|| s.bare_kernel_sum(&mut sums)) / n * 1e9;
                    let st = timed(|| {
                        for _ in 0..5 {
                            s.step().unwrap();
                        }
                    }) / (5.0 * n)
                        * 1e9;
                    per[k] = st;
                    step[k].push(st);
                    bare[k].push(b);
                    over[k].push(st / b);
                }
                for k in 0..nv {
                    ratio[k].push(per[k] / per[0]);
                }
            }
            // Whole runs, alternating chunks of 100 steps.
            let mut sims: Vec<_> = variants.iter().map(|v| dam_break(dx, h, v)).collect();
            let (mut wall, mut steps) = (vec![0.0; nv], vec![0u64; nv]);
            while sims.iter().any(|s| s.time < end) {
                for (k, s) in sims.iter_mut().enumerate() {
                    wall[k] += timed(|| {
                        for _ in 0..100 {
                            if s.time >= end {
                                break;
                            }
                            s.step().unwrap();
                            steps[k] += 1;
                        }
                    });
                }
            }
            for k in 0..nv {
                println!(
                    "{:>14} {:>7} {:>9} {:>11.1} {:>9.1} {:>9.2} {:>8} {:>10.1} {:>13.3e}",
                    variants[k].0,
                    t,
                    n,
                    median(&mut step[k]),
                    median(&mut bare[k]),
                    median(&mut over[k]),
                    steps[k],
                    wall[k],
                    steps[k] as f64 * n / wall[k] / t as f64
                );
            }
            for k in 1..nv {
                println!(
                    "{t} thread(s): {} / {} per step {:.3} (median of chunk ratios), whole run {:.3}",
                    variants[k].0,
                    variants[0].0,
                    median(&mut ratio[k]),
                    wall[k] / wall[0]
                );
            }
        });
    }
}
