//! `sph bench`: time a case's step and its pieces over particle counts and
//! thread counts, and write one CSV row per (resolution, threads).
//!
//! Each round times the whole step (which advances the state), then each piece
//! on its own at the state the step left: the neighbour search (cell binning
//! and the reorder), the cell binning alone (once the step's one serial
//! phase), the interaction passes, and the bare kernel sum (the floor of any
//! pass over neighbours), as a gather and over the default pair loop's half
//! stencil, each pair of a block once (the floor of its passes). Medians over
//! the rounds are reported, and the step's ratios to the bare sums as the
//! medians of the rounds' ratios, since the machines are shared. Memory:
//! the solver's heap bytes per particle, and the process's resident memory
//! now and at its peak (the peak includes the scene build's transients, and
//! every earlier point of the same run).

use anyhow::{bail, Context, Result};
use sph_core::{Kind, Simulation};
use std::io::Write;
use std::path::Path;
use std::time::Instant;

pub struct BenchOptions<'a> {
    pub case: &'a Path,
    pub set: &'a [String],
    pub dx: &'a [f64],
    pub threads: &'a [usize],
    pub steps: usize,
    pub warmup: usize,
    pub out: &'a Path,
}

pub const HEADER: &str = "case,dx,particles,fluid,threads,steps,step_ns,search_ns,cell_build_ns,\
interactions_ns,bare_ns,step_over_bare,cell_build_fraction,particle_steps_per_s,per_core,\
heap_bytes_per_particle,rss_mib,peak_rss_mib,build_s,bare_half_ns,step_over_bare_half";

/// The median of `v` (which it sorts).
fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// A memory figure of this process from /proc/self/status (Linux), in MiB:
/// "VmHWM" the peak resident memory so far, "VmRSS" the current one.
pub fn status_mib(key: &str) -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with(key))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

pub fn run(o: &BenchOptions) -> Result<()> {
    if o.steps == 0 {
        bail!("--steps: must be at least 1");
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads: Vec<usize> = if o.threads.is_empty() {
        (1..=cores).collect()
    } else {
        o.threads.to_vec()
    };
    if let Some(t) = threads.iter().find(|&&t| t == 0) {
        bail!("--threads: must be at least 1, got {t}");
    }
    let base = sph_io::load_case(o.case, o.set)?;
    let dxs: Vec<f64> = if o.dx.is_empty() {
        vec![base.resolution.dx]
    } else {
        o.dx.to_vec()
    };
    if let Some(dx) = dxs.iter().find(|d| !(d.is_finite() && **d > 0.0)) {
        bail!("--dx: must be positive, got {dx}");
    }
    if let Some(dir) = o.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let mut csv =
        std::fs::File::create(o.out).with_context(|| format!("writing {}", o.out.display()))?;
    writeln!(csv, "{HEADER}")?;
    eprintln!(
        "{:>10} {:>7} {:>10} {:>10} {:>10} {:>10} {:>10} {:>8} {:>12} {:>8}",
        "particles",
        "threads",
        "step ns",
        "search ns",
        "inter. ns",
        "bare ns",
        "step/bare",
        "binning",
        "p-steps/s",
        "B/part."
    );
    for &dx in &dxs {
        let mut case = base.clone();
        case.resolution.dx = dx;
        for &t in &threads {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build()?;
            let row = pool.install(|| measure(&case, dx, t, o))?;
            writeln!(csv, "{row}")?;
            csv.flush()?;
        }
    }
    eprintln!("-> {}", o.out.display());
    Ok(())
}

fn measure(case: &sph_core::Case, dx: f64, threads: usize, o: &BenchOptions) -> Result<String> {
    let t0 = Instant::now();
    let mut sim = Simulation::new(case)?;
    let build_s = t0.elapsed().as_secs_f64();
    let n = sim.particles.len();
    let fluid = sim.particles.count(Kind::Fluid) + sim.particles.count(Kind::Air);
    for _ in 0..o.warmup {
        sim.step()?;
    }
    // Each round times one step (which advances the state), then each piece
    // once at the state it left (they do not advance it): a shared machine's
    // drifts then fall on all alike, and the ratios are taken round by round.
    let mut t: Vec<Vec<f64>> = (0..6).map(|_| Vec::with_capacity(o.steps)).collect();
    let mut sums = Vec::new();
    let timed = |f: &mut dyn FnMut()| {
        let t0 = Instant::now();
        f();
        t0.elapsed().as_secs_f64()
    };
    for _ in 0..o.steps {
        let t0 = Instant::now();
        sim.step()?;
        t[0].push(t0.elapsed().as_secs_f64());
        t[1].push(timed(&mut || sim.bench_neighbour_search()));
        t[2].push(timed(&mut || sim.bench_cell_build()));
        t[3].push(timed(&mut || sim.bench_interactions()));
        t[4].push(timed(&mut || sim.bare_kernel_sum(&mut sums)));
        t[5].push(timed(&mut || sim.bare_half_kernel_sum(&mut sums)));
    }
    let ratio = |k: usize| {
        let mut r: Vec<f64> = t[0].iter().zip(&t[k]).map(|(s, p)| s / p).collect();
        median(&mut r)
    };
    let (over_bare, over_half) = (ratio(4), ratio(5));
    let [step, search, cell_build, inter, bare, bare_half] =
        std::array::from_fn(|k| median(&mut t[k]));
    let ns = |s: f64| s * 1e9 / n as f64;
    let rate = n as f64 / step;
    let heap = sim.heap_bytes() as f64 / n as f64;
    let binning = cell_build / step;
    let peak = status_mib("VmHWM:").unwrap_or(f64::NAN);
    let rss = status_mib("VmRSS:").unwrap_or(f64::NAN);
    eprintln!(
        "{:>10} {:>7} {:>10.1} {:>10.1} {:>10.1} {:>10.1} {:>10.2} {:>8.3} {:>12.3e} {:>8.0}",
        n,
        threads,
        ns(step),
        ns(search),
        ns(inter),
        ns(bare),
        over_bare,
        binning,
        rate,
        heap
    );
    Ok(format!(
        "{},{dx},{n},{fluid},{threads},{},{:.2},{:.2},{:.2},{:.2},{:.2},{:.3},{:.4},{:.4e},{:.4e},{:.1},{:.1},{:.1},{:.2},{:.2},{:.3}",
        case.scene.name,
        o.steps,
        ns(step),
        ns(search),
        ns(cell_build),
        ns(inter),
        ns(bare),
        over_bare,
        binning,
        rate,
        rate / threads as f64,
        heap,
        rss,
        peak,
        build_s,
        ns(bare_half),
        over_half
    ))
}
