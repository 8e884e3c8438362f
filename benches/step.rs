//! Scaling benchmark of a whole solver step (cargo bench -p sph-core --bench step):
//! the dam break at several particle counts, on 1..N threads. Criterion reports
//! the time per step; divide by the particle count for the cost per particle-step.
//! A first piece of issue 10 (speed); the bare kernel-sum sweep and the larger
//! scenes are still to come.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use sph_core::config::Case;
use sph_core::Simulation;

fn dam_break(dx: f64) -> Case {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../cases/dam_break.toml"
    ))
    .expect("cases/dam_break.toml");
    let mut case: Case = toml::from_str(&text).expect("the shipped case parses");
    case.resolution.dx = dx;
    case
}

fn step(c: &mut Criterion) {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut g = c.benchmark_group("dam_break_step");
    g.sample_size(10);
    for dx in [0.04, 0.02, 0.01] {
        let case = dam_break(dx);
        for threads in 1..=cores {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut sim = pool.install(|| Simulation::new(&case).unwrap());
            let n = sim.particles.len();
            g.throughput(Throughput::Elements(n as u64));
            g.bench_with_input(
                BenchmarkId::new(format!("{n}_particles"), threads),
                &threads,
                |b, _| b.iter(|| pool.install(|| sim.step().unwrap())),
            );
        }
    }
    g.finish();
}

criterion_group!(benches, step);
criterion_main!(benches);
