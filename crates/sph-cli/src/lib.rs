//! `sph`: run, check or benchmark a case file. The command's whole logic is
//! here, as a library, so that the Python module's `sph` entry point (the
//! console script `pip install ./crates/sph-py` installs) runs the same code
//! as `cargo run -p sph-cli`: one build serves both.

mod bench;

use anyhow::Result;
use clap::{Parser, Subcommand};
use sph_core::{scene, Kind, Simulation};
use sph_io::{load_case, Monitor, Progress, RunOptions};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Parser)]
#[command(
    name = "sph",
    version = sph_io::runner::LONG_VERSION,
    about = "2D weakly-compressible SPH for violent free-surface flow"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run a case, writing results.h5, results.xdmf and summary.json into --out.
    Run {
        case: PathBuf,
        #[arg(long)]
        out: PathBuf,
        /// Override a case key by its dotted path, e.g. --set resolution.dx=0.01 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Replace a run already in --out.
        #[arg(long)]
        overwrite: bool,
        /// Continue the interrupted run in --out from its checkpoint (same case
        /// and --set overrides); the result is bit-identical to an uninterrupted run.
        #[arg(long)]
        resume: bool,
        /// Write a checkpoint every N steps (besides the wall-clock ones).
        #[arg(long, value_name = "N")]
        checkpoint_every: Option<u64>,
        /// Write a checkpoint every S seconds of wall time; 0 turns them off.
        #[arg(long, value_name = "S", default_value_t = 300.0)]
        checkpoint_seconds: f64,
    },
    /// Time the step and its pieces (neighbour search, interaction passes, the
    /// bare kernel sum) over resolutions and thread counts, to a CSV.
    Bench {
        case: PathBuf,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Particle spacings to run, comma-separated (default: the case's).
        #[arg(long, value_delimiter = ',')]
        dx: Vec<f64>,
        /// Thread counts, comma-separated (default: 1 to all cores).
        #[arg(long, value_delimiter = ',')]
        threads: Vec<usize>,
        /// Timed rounds per point, each a step and each piece once (medians are reported).
        #[arg(long, default_value_t = 20)]
        steps: usize,
        /// Untimed steps first.
        #[arg(long, default_value_t = 3)]
        warmup: usize,
        /// The CSV to write.
        #[arg(long, default_value = "bench.csv")]
        out: PathBuf,
    },
    /// Validate a case and print the resolved scene, without running it.
    Check {
        case: PathBuf,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
}

/// Progress on a terminal as a bar; otherwise a plain line every few seconds.
/// SIGINT or SIGTERM asks the run to stop at the next step boundary (with a
/// checkpoint); a second one ends the program at once.
struct Reporter {
    bar: Option<indicatif::ProgressBar>,
    last: Instant,
    every: f64,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    /// A rank other than 0 of a split run: it reports nothing (rank 0 does).
    silent: bool,
}

impl Reporter {
    fn new(end: f64, silent: bool) -> Self {
        let bar = (!silent && std::io::stderr().is_terminal()).then(|| {
            let b = indicatif::ProgressBar::new(1000);
            b.set_style(
                indicatif::ProgressStyle::with_template("{bar:30} {percent:>3}% {msg} ETA {eta}")
                    .expect("valid template"),
            );
            b
        });
        let _ = end;
        let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let flag = stop.clone();
        let handler = ctrlc::set_handler(move || {
            use std::sync::atomic::Ordering;
            if flag.swap(true, Ordering::SeqCst) {
                eprintln!("\nsecond interrupt: exiting without a final checkpoint");
                std::process::exit(130);
            }
            eprintln!("\ninterrupt: stopping at the end of this step (checkpoint follows)");
        });
        if let Err(e) = handler {
            eprintln!("warning: cannot catch interrupts ({e}); Ctrl-C will end the run abruptly");
        }
        Reporter {
            bar,
            last: Instant::now(),
            every: 5.0,
            stop,
            silent,
        }
    }
}

fn eta(p: &Progress) -> f64 {
    if p.time > 0.0 {
        p.elapsed * (p.end - p.time) / p.time
    } else {
        f64::INFINITY
    }
}

impl Monitor for Reporter {
    fn progress(&mut self, p: &Progress) {
        let msg = format!(
            "step {} t = {:.4} / {:.4} s dt = {:.2e} s {:.2e} particle-steps/s",
            p.step, p.time, p.end, p.dt, p.rate
        );
        if self.silent {
        } else if let Some(b) = &self.bar {
            b.set_position((1000.0 * p.time / p.end) as u64);
            b.set_message(msg);
        } else if self.last.elapsed().as_secs_f64() >= self.every || p.time >= p.end {
            self.last = Instant::now();
            eprintln!("{msg}, ETA {:.0} s", eta(p));
        }
    }

    fn stop_requested(&mut self) -> bool {
        self.stop.load(std::sync::atomic::Ordering::SeqCst)
    }

    fn warning(&mut self, message: &str) {
        match &self.bar {
            _ if self.silent => {}
            Some(b) => b.println(format!("warning: {message}")),
            None => eprintln!("warning: {message}"),
        }
    }
}

/// `sph check`'s table of resolution levels: each level's spacing and
/// smoothing length, where it is, and its particles.
fn print_levels(
    case: &sph_core::Case,
    l: &sph_core::levels::Levels,
    parts: &sph_core::particles::Particles,
) {
    let r = &case.resolution;
    for lv in 0..l.n {
        let n = parts.level.iter().filter(|&&x| x as usize == lv).count();
        let zones: Vec<String> = r
            .zone
            .iter()
            .filter(|z| z.level as usize == lv)
            .map(|z| match (z.bounds, z.band) {
                (Some(b), _) => format!(
                    "x {} to {}, y {} to {}{}",
                    sig(b[0]),
                    sig(b[1]),
                    sig(b[2]),
                    sig(b[3]),
                    if z.follow_body {
                        " (moving with the body)"
                    } else {
                        ""
                    }
                ),
                (None, Some(d)) => format!("within {} m of the body (moving with it)", sig(d)),
                (None, None) => unreachable!("a validated zone has a box or a band"),
            })
            .collect();
        let place = if lv + 1 == l.n {
            "elsewhere".to_string()
        } else if zones.is_empty() {
            "no zone".to_string()
        } else {
            zones.join("; ")
        };
        println!(
            "level {lv}     dx {} m, h {} m, {n} particles: {place}",
            sig(r.dx * f64::from(1u32 << lv)),
            sig(l.h[lv]),
        );
    }
}

fn check(case_path: &std::path::Path, set: &[String]) -> Result<()> {
    let case = load_case(case_path, set)?;
    for w in case.warnings() {
        eprintln!("warning: {w}");
    }
    let parts = scene::build_particles(&case);
    let mut sim = Simulation::new(&case)?;
    let imbalance = sim.interface_imbalance();
    let prm = &sim.params;
    let (nf, nw) = (parts.count(Kind::Fluid), parts.count(Kind::Wall));
    let steps = case.end_time() / sim.dt;
    println!("case        {} ({})", case_path.display(), case.scene.name);
    if !case.scene.description.is_empty() {
        println!("            {}", case.scene.description);
    }
    let (nb, na) = (parts.count(Kind::Body), parts.count(Kind::Air));
    if na > 0 {
        println!(
            "particles   {nf} water, {na} air, {nw} wall, {nb} body, {} in all",
            nf + na + nw + nb
        );
    } else {
        println!(
            "particles   {nf} fluid, {nw} wall, {nb} body, {} in all",
            nf + nw + nb
        );
    }

    println!(
        "dx, h       {} m, {} m (h/dx = {}), kernel {:?}",
        sig(prm.dx),
        sig(prm.h),
        case.resolution.h_over_dx,
        prm.kernel.kind
    );
    if let Some(l) = &prm.levels {
        print_levels(&case, l, &parts);
        println!(
            "interfaces  largest h |grad C| in their bands {:.2e} (0 on a uniform lattice), \
             after {} relaxation passes (resolution.relax_steps)",
            imbalance.unwrap_or(0.0),
            l.relax_steps,
        );
        println!(
            "changes     {} (resolution.adapt)",
            if l.adapt {
                "split entering a finer zone, merged four to one leaving it"
            } else {
                "none: each particle keeps its level"
            }
        );
    }
    println!(
        "c0          {:.3} m/s (max speed {:.3} m/s x {}{})",
        prm.eos.c0,
        prm.max_speed,
        case.fluid.c0_factor,
        if case.fluid.c0.is_some() {
            ", given"
        } else {
            ""
        }
    );
    println!("physics     alpha {}, nu {}, xsph eps {}, density diffusion {:?} (delta {}), walls {:?} {:?}",
        prm.alpha, prm.nu, prm.xsph_eps, prm.diffusion, prm.delta, prm.wall_model, prm.wall_slip);
    println!(
        "pressure    Riemann pair terms {}, particle shifting {:?}{}",
        if prm.riemann {
            "on (limiter eta 3)"
        } else {
            "off"
        },
        prm.shifting,
        if prm.shifting == sph_core::config::Shifting::None {
            String::new()
        } else {
            format!(
                " (A = {}, density correction {:?})",
                prm.shifting_coef, prm.shifting_correction
            )
        }
    );
    match prm.scheme {
        sph_core::config::Scheme::Symplectic => {
            println!("time        symplectic scheme (two neighbour passes per step)")
        }
        sph_core::config::Scheme::SymplecticFused => {
            println!("time        symplectic scheme in one fused pass per step")
        }
        sph_core::config::Scheme::Verlet => println!(
            "time        Verlet scheme (one fused pass per step), an Euler step every {}",
            prm.verlet_euler_every
        ),
    }
    if let (Some(a), Some(c)) = (&prm.air, &case.air) {
        println!(
            "air         rho0 {} kg/m^3, gamma {}, c0 {:.3} m/s{}, nu {} m^2/s, layer {} m{}, {} region(s); \
             time step from c = {:.3} m/s",
            a.eos.rho0,
            a.eos.gamma,
            a.eos.c0,
            if c.c0.is_some() { " (given)" } else { " (the water's)" },
            a.nu,
            c.layer,
            c.width.map_or(String::new(), |w| format!(" x {w} m")),
            c.region.len(),
            prm.c_max()
        );
    }
    for z in &prm.damping {
        let towards = match z.mean_time {
            Some(tau) => format!("the running mean over {tau:.4e} s"),
            None => "rest".to_string(),
        };
        println!(
            "damping     {:?}: width {:.4} m, sigma_max {:.4e} 1/s, profile (d/L)^{}, relaxes to {towards}",
            z.side, z.width, z.sigma_max, z.profile
        );
    }
    if let Some(b) = &sim.body {
        let c = &b.config;
        let shape = match c.shape {
            sph_core::config::Shape::Wedge => format!(
                "wedge {} deg, half-breadth {} m",
                c.deadrise(),
                c.half_breadth()
            ),
            sph_core::config::Shape::Circle => format!("circle, radius {} m", c.half_breadth()),
            sph_core::config::Shape::Outline => format!(
                "outline of {} points, {:.4} m wide",
                c.points.len(),
                2.0 * c.half_breadth()
            ),
        };
        println!(
            "body        {shape}, keel at ({:.4}, {:.4}), {} probes",
            b.keel.x,
            b.keel.y,
            b.probes.len()
        );
        let c = &b.config;
        if !c.gauges.is_empty() {
            let at: Vec<String> = c.gauges.iter().map(|s| format!("{s}")).collect();
            println!(
                "gauges      {} on the surface at [{}] m from the keel, to gauges.csv",
                at.len(),
                at.join(", ")
            );
        }
        if let (sph_core::config::MotionKind::Free, Some(m)) = (c.motion, c.mass) {
            let free: Vec<&str> = c.free.iter().map(|d| d.name()).collect();
            let cm = c.centre_of_mass();
            println!(
                "free body   mass {m} kg/m, free [{}], centre of mass ({:.4}, {:.4}) from the keel, \
                 initial speed {} m/s down, released at {} s",
                free.join(", "),
                cm[0],
                cm[1],
                c.speed,
                c.release_time
            );
        }
    }
    println!(
        "first dt    {:.3e} s (acoustic {:.3e}, force {:.3e}, viscous {:.3e})",
        sim.dt, sim.limits.acoustic, sim.limits.force, sim.limits.viscous
    );
    println!(
        "end time    {} s, about {:.0} steps, {} frames",
        sig(case.end_time()),
        steps,
        (case.end_time() / case.frame_interval()).round() as usize + 1
    );
    let bytes = parts.len() * scene::bytes_per_particle(&case);
    println!(
        "memory      about {:.1} MB in the solver",
        bytes as f64 / 1e6
    );
    Ok(())
}

/// The command line `args` (the program's name first), run: the exit status.
/// Bad arguments, --help and --version print and exit as clap does.
pub fn main_with_args<I: IntoIterator<Item = String>>(args: I) -> i32 {
    let cli = Cli::parse_from(args);
    let result = match cli.cmd {
        Cmd::Check { case, set } => check(&case, &set),
        Cmd::Bench {
            case,
            set,
            dx,
            threads,
            steps,
            warmup,
            out,
        } => bench::run(&bench::BenchOptions {
            case: &case,
            set: &set,
            dx: &dx,
            threads: &threads,
            steps,
            warmup,
            out: &out,
        }),
        Cmd::Run {
            case,
            out,
            set,
            threads,
            overwrite,
            resume,
            checkpoint_every,
            checkpoint_seconds,
        } => (|| -> Result<()> {
            // Under `mpirun -np N` (built with the `mpi` feature) every rank
            // runs this, and the run is split between them; rank 0 reports.
            #[cfg(feature = "mpi")]
            let (_mpi, ranks) = sph_io::mpi::start().map_err(|e| anyhow::anyhow!("MPI: {e}"))?;
            #[cfg(feature = "mpi")]
            if ranks.is_some() {
                sph_io::mpi::abort_on_panic();
            }
            #[cfg(not(feature = "mpi"))]
            let ranks: Option<sph_io::Ranks> = None;
            let root = ranks.as_ref().is_none_or(|r| r.0.rank() == 0);
            let loaded = load_case(&case, &set);
            // The ranks agree on the case: all refusing it (a bad key), rank 0
            // says why; some only (a node without the file) stop the job.
            #[cfg(feature = "mpi")]
            if let Some(r) = &ranks {
                let got = r.0.exchange(vec![vec![loaded.is_ok() as u8]; r.0.size()]);
                let fine = got.iter().filter(|m| m[0] == 1).count();
                if fine > 0 && fine < got.len() {
                    if let Err(e) = &loaded {
                        eprintln!("error: rank {}: {e}", r.0.rank());
                        sph_io::mpi::abort(1);
                    }
                }
                if let (Err(e), false) = (&loaded, root) {
                    return Err(Silent(e.to_string()).into());
                }
            }
            let c = loaded?;
            if root {
                for w in c.warnings() {
                    eprintln!("warning: {w}");
                }
            }
            if !(checkpoint_seconds.is_finite() && checkpoint_seconds >= 0.0) {
                anyhow::bail!(
                    "--checkpoint-seconds: must be zero or positive, got {checkpoint_seconds}"
                );
            }
            if checkpoint_every == Some(0) {
                anyhow::bail!("--checkpoint-every: must be at least 1");
            }
            // Ranks on one node share its cores unless --threads says.
            let threads = threads.or_else(|| ranks.as_ref().and_then(|_| threads_per_rank()));
            let opts = RunOptions {
                out: out.clone(),
                threads,
                overwrite,
                resume,
                checkpoint_steps: checkpoint_every,
                checkpoint_seconds: (checkpoint_seconds > 0.0).then_some(checkpoint_seconds),
                ranks,
            };
            let mut rep = Reporter::new(c.end_time(), !root);
            let s = match sph_io::run_case(&c, &opts, &mut rep) {
                Ok(s) => s,
                // Every rank has the error; rank 0 says it.
                Err(e) if !root => return Err(Silent(e.to_string()).into()),
                Err(e) => return Err(e.into()),
            };
            if let Some(b) = &rep.bar {
                b.finish_and_clear();
            }
            if !root {
                return match s.status.as_str() {
                    "completed" => Ok(()),
                    _ => Err(Silent(s.message).into()),
                };
            }
            eprintln!(
                "{}: {} steps, t = {:.4} s, {} particles, {:.1} s wall, {:.3e} particle-steps/s -> {}",
                s.status, s.steps, s.time, s.particles, s.wall_seconds, s.particle_steps_per_second, out.display()
            );
            if s.status != "completed" {
                anyhow::bail!("{}", s.message);
            }
            eprintln!("{}", outputs_line(&out, &c));
            Ok(())
        })(),
    };
    match result {
        Ok(()) => 0,
        Err(e) if e.is::<Silent>() => 1,
        Err(e) => {
            eprintln!("error: {e}");
            1
        }
    }
}

/// The cores of this node over the ranks MPI started on it (Open MPI's
/// OMPI_COMM_WORLD_LOCAL_SIZE, MPICH's MPI_LOCALNRANKS); None where neither
/// says.
fn threads_per_rank() -> Option<usize> {
    let local: usize = ["OMPI_COMM_WORLD_LOCAL_SIZE", "MPI_LOCALNRANKS"]
        .iter()
        .find_map(|k| std::env::var(k).ok()?.parse().ok())?;
    let cores = std::thread::available_parallelism().ok()?.get();
    Some((cores / local.max(1)).max(1))
}

/// An error that rank 0 of a split run reports, the other ranks not.
#[derive(Debug)]
struct Silent(String);

impl std::fmt::Display for Silent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Silent {}

/// x rounded to 9 significant digits, so that it prints as a person wrote it
/// (h = 1.3 x 0.0025 m is 0.0032500000000000003 in full).
fn sig(x: f64) -> f64 {
    format!("{x:.8e}").parse().unwrap_or(x)
}

/// What a finished run wrote, and how to look at it.
fn outputs_line(out: &std::path::Path, case: &sph_core::Case) -> String {
    let d = out.display();
    let mut files = vec!["results.h5", "results.xdmf (ParaView)", "summary.json"];
    let text = ["body.csv", "cp.csv", "cs.csv", "gauges.csv", "probes.csv"];
    files.extend(text.into_iter().filter(|f| out.join(f).is_file()));
    let mut line = format!(
        "outputs in {d}: {}
plot: python -c \"import sph.plot; sph.plot.pressure_field('{d}', '{d}/pressure.png')\"",
        files.join(", ")
    );
    // The body's own figure: Cp on a wedge, Cs on a circle.
    let body = match case.body.as_ref().map(|b| b.shape) {
        _ if out.join("cp.csv").is_file() => Some(("cp_profile", "cp.png")),
        Some(sph_core::config::Shape::Circle) if out.join("cs.csv").is_file() => {
            Some(("slamming_coefficient", "cs.png"))
        }
        Some(_) => Some(("body_outline", "outline.png")),
        None => None,
    };
    if let Some((f, png)) = body {
        line += &format!("\n      python -c \"import sph.plot; sph.plot.{f}('{d}', '{d}/{png}')\"");
    }
    line
}
