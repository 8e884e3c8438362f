//! Scaling benchmarks (issue 10): `cargo bench -p sph-core --bench scaling`.
//!
//! For the dam break (cases/dam_break.toml) and the wedge (cases/wedge.toml) at
//! particle counts from 1e4 to 4e6, criterion times, each on its own:
//!   - `search`: the neighbour search (cell binning and the reorder by cell);
//!   - `interactions`: the interaction passes of a step (walls, momentum, density);
//!   - `bare`: a gather over the same cells that only sums kernel values, the
//!     floor of any pass over neighbours;
//!   - `step`: a whole step (which advances the state).
//!
//! In `strong_scaling`, the whole step of a 2.3e5-particle dam break on
//! 1..N threads (N = the cores available). Throughput is in particles, so
//! criterion's elements/s is particle-steps per second.
//!
//! The states are taken after `WARMUP` steps, once the initial lattice has
//! started to move (on a perfect lattice the branch predictor learns the
//! neighbour pattern and the loops run 20 to 40 % faster than in a flow).
//! SPH_BENCH_MAX (particles, default 4.5e6) caps the sizes for a quicker run;
//! `sph bench` times the same pieces to a CSV, and scripts/bench.py charts it.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use sph_core::config::Case;
use sph_core::Simulation;

const WARMUP: usize = 20;

fn shipped(name: &str, dx: f64) -> Case {
    let path = format!("{}/../../cases/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("a shipped case");
    let mut case: Case = toml::from_str(&text).expect("the shipped case parses");
    case.resolution.dx = dx;
    case
}

fn max_particles() -> f64 {
    std::env::var("SPH_BENCH_MAX")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(4.5e6)
}

/// Scenes at about 1e4, 1e5, 1e6 and 4e6 particles: dam break (2 m^2 of water
/// in a 4 m x 3 m tank) and the wedge half-domain (0.36 m^2 of water).
fn scenes() -> Vec<(&'static str, f64, f64)> {
    let mut v = Vec::new();
    for n in [1e4, 1e5, 1e6, 4e6] {
        if n <= max_particles() {
            v.push(("dam_break", (2.0 / n).sqrt(), n));
            v.push(("wedge", (0.36 / n).sqrt(), n));
        }
    }
    v
}

fn warmed(case: &Case) -> Simulation {
    let mut sim = Simulation::new(case).expect("the shipped case builds");
    for _ in 0..WARMUP {
        sim.step().expect("a stable warm-up");
    }
    sim
}

fn pieces(c: &mut Criterion) {
    let mut g = c.benchmark_group("pieces");
    g.sample_size(10);
    for (name, dx, _) in scenes() {
        let mut sim = warmed(&shipped(name, dx));
        let n = sim.particles.len();
        g.throughput(Throughput::Elements(n as u64));
        let id = |piece: &str| BenchmarkId::new(format!("{name}/{piece}"), n);
        g.bench_function(id("search"), |b| b.iter(|| sim.bench_neighbour_search()));
        g.bench_function(id("interactions"), |b| b.iter(|| sim.bench_interactions()));
        let mut sums = Vec::new();
        g.bench_function(id("bare"), |b| b.iter(|| sim.bare_kernel_sum(&mut sums)));
        g.bench_function(id("step"), |b| b.iter(|| sim.step().unwrap()));
    }
    g.finish();
}

fn strong_scaling(c: &mut Criterion) {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut g = c.benchmark_group("strong_scaling");
    g.sample_size(10);
    let case = shipped("dam_break", 0.003);
    for threads in 1..=cores {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut sim = pool.install(|| warmed(&case));
        g.throughput(Throughput::Elements(sim.particles.len() as u64));
        g.bench_with_input(
            BenchmarkId::new("dam_break_step", threads),
            &threads,
            |b, _| b.iter(|| pool.install(|| sim.step().unwrap())),
        );
    }
    g.finish();
}

criterion_group!(benches, pieces, strong_scaling);
criterion_main!(benches);
