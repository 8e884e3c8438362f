//! Running a case end to end: the step loop, the output schedule and the files
//! of an output folder (results.h5, results.xdmf, summary.json).

use crate::case::resolved_toml;
use crate::h5::{H5Writer, SeriesRow};
use crate::xdmf::{self, XdmfFrame};
use serde::Serialize;
use sph_core::{Case, Kind, Simulation};
use std::path::{Path, PathBuf};
use std::time::Instant;

pub const VERSION: &str = env!("CARGO_PKG_VERSION");

#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    pub out: PathBuf,
    /// Worker threads; default all cores (RAYON_NUM_THREADS is honoured too).
    pub threads: Option<usize>,
    /// Replace an existing run in `out`.
    pub overwrite: bool,
}

/// What a monitor sees after each step.
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    pub step: u64,
    pub time: f64,
    pub end: f64,
    pub dt: f64,
    pub particles: usize,
    pub elapsed: f64,
    /// Particle-steps per wall second so far.
    pub rate: f64,
}

/// Receives progress and may ask the run to stop (Ctrl-C, a Python interrupt).
pub trait Monitor: Send {
    fn progress(&mut self, p: &Progress);
    fn stop_requested(&mut self) -> bool {
        false
    }
}

/// A monitor that says nothing.
pub struct Quiet;
impl Monitor for Quiet {
    fn progress(&mut self, _: &Progress) {}
}

/// DIR/summary.json.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Summary {
    /// "completed", "unstable" or "interrupted".
    pub status: String,
    pub message: String,
    pub steps: u64,
    pub time: f64,
    pub particles: usize,
    pub fluid_particles: usize,
    pub wall_particles: usize,
    pub frames: usize,
    pub wall_seconds: f64,
    pub particle_steps_per_second: f64,
    pub threads: usize,
    pub version: String,
    /// Warnings about the case (see `Case::warnings`).
    pub warnings: Vec<String>,
}

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("{0}")]
    Case(#[from] sph_core::CaseError),
    #[error("output folder {path}: {message}")]
    Output { path: String, message: String },
    #[error("writing {path}: {message}")]
    Write { path: String, message: String },
    #[error("threads: {0}")]
    Threads(String),
}

fn werr(path: &Path, e: impl std::fmt::Display) -> RunError {
    RunError::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Check the output folder before anything is written: it must be creatable and
/// must not already hold a run (unless overwriting).
pub fn prepare_output(opts: &RunOptions) -> Result<(), RunError> {
    let out = &opts.out;
    let oerr = |m: String| RunError::Output {
        path: out.display().to_string(),
        message: m,
    };
    if out.exists() && !out.is_dir() {
        return Err(oerr("exists and is not a folder".into()));
    }
    if out.join("results.h5").exists() && !opts.overwrite {
        return Err(oerr(
            "already holds a run (results.h5); pass --overwrite to replace it".into(),
        ));
    }
    std::fs::create_dir_all(out).map_err(|e| oerr(format!("cannot create it: {e}")))?;
    let probe = out.join(".write-test");
    std::fs::write(&probe, b"").map_err(|e| oerr(format!("is not writable: {e}")))?;
    let _ = std::fs::remove_file(probe);
    Ok(())
}

/// Run a validated case, writing into `opts.out`.
pub fn run_case(
    case: &Case,
    opts: &RunOptions,
    monitor: &mut dyn Monitor,
) -> Result<Summary, RunError> {
    case.validate()?;
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = opts.threads {
        if n == 0 {
            return Err(RunError::Threads("must be at least 1".into()));
        }
        builder = builder.num_threads(n);
    }
    let pool = builder
        .build()
        .map_err(|e| RunError::Threads(e.to_string()))?;
    prepare_output(opts)?;
    pool.install(|| run_in_pool(case, opts, monitor, pool.current_num_threads()))
}

fn run_in_pool(
    case: &Case,
    opts: &RunOptions,
    monitor: &mut dyn Monitor,
    threads: usize,
) -> Result<Summary, RunError> {
    let started = Instant::now();
    let mut sim = Simulation::new(case)?;
    let n = sim.particles.len();
    let h5_path = opts.out.join("results.h5");
    let xdmf_path = opts.out.join("results.xdmf");
    let toml_text = resolved_toml(case);
    let mut w = H5Writer::create(
        &h5_path,
        &[
            ("program", "sph"),
            ("version", VERSION),
            ("case", &toml_text),
        ],
        &[
            ("dx", sim.params.dx),
            ("h", sim.params.h),
            ("c0", sim.params.eos.c0),
            ("rho0", sim.params.eos.rho0),
        ],
    )
    .map_err(|e| werr(&h5_path, e))?;
    let mut index: Vec<XdmfFrame> = Vec::new();
    let write_frame =
        |sim: &Simulation, w: &mut H5Writer, index: &mut Vec<XdmfFrame>| -> Result<(), RunError> {
            let f = sim.frame();
            w.write_frame(&f).map_err(|e| werr(&h5_path, e))?;
            index.push(XdmfFrame {
                time: f.time,
                group: H5Writer::frame_name(index.len()),
                n: f.pos.len(),
            });
            std::fs::write(&xdmf_path, xdmf::render("results.h5", index))
                .map_err(|e| werr(&xdmf_path, e))
        };
    let row = |sim: &Simulation| SeriesRow {
        time: sim.time,
        step: sim.step,
        dt: sim.dt,
        kinetic_energy: sim.kinetic_energy(),
        max_density_error: sim.max_density_error(),
    };

    let end = case.time.end;
    let interval = case.frame_interval();
    let every = case.series_every() as u64;
    let mut rows = vec![row(&sim)];
    write_frame(&sim, &mut w, &mut index)?;
    let mut next_frame = 1usize;
    let loop_start = Instant::now();
    let (mut status, mut message) = ("completed", String::new());
    // Stop when within a relative 1e-9 of the end, so round-off does not add a step.
    while sim.time < end * (1.0 - 1e-12) {
        let t_frame = (next_frame as f64 * interval).min(end);
        // Land exactly on output times.
        if sim.time + sim.dt > t_frame {
            sim.dt = t_frame - sim.time;
        }
        if let Err(e) = sim.step() {
            status = "unstable";
            message = e.to_string();
            break;
        }
        if sim.step % every == 0 {
            rows.push(row(&sim));
        }
        if sim.time >= t_frame * (1.0 - 1e-12) {
            w.append_series(&rows).map_err(|e| werr(&h5_path, e))?;
            rows.clear();
            write_frame(&sim, &mut w, &mut index)?;
            next_frame += 1;
        }
        let elapsed = loop_start.elapsed().as_secs_f64();
        monitor.progress(&Progress {
            step: sim.step,
            time: sim.time,
            end,
            dt: sim.dt,
            particles: n,
            elapsed,
            rate: sim.step as f64 * n as f64 / elapsed.max(1e-9),
        });
        if monitor.stop_requested() {
            status = "interrupted";
            message = format!(
                "stopped on request at step {} (t = {:.6} s)",
                sim.step, sim.time
            );
            break;
        }
    }
    w.append_series(&rows).map_err(|e| werr(&h5_path, e))?;
    w.flush().map_err(|e| werr(&h5_path, e))?;
    let loop_secs = loop_start.elapsed().as_secs_f64();
    let summary = Summary {
        status: status.to_string(),
        message,
        steps: sim.step,
        time: sim.time,
        particles: n,
        fluid_particles: sim.particles.count(Kind::Fluid),
        wall_particles: sim.particles.count(Kind::Wall),
        frames: w.n_frames,
        wall_seconds: started.elapsed().as_secs_f64(),
        particle_steps_per_second: sim.step as f64 * n as f64 / loop_secs.max(1e-9),
        threads,
        version: VERSION.to_string(),
        warnings: case.warnings(),
    };
    let sj = opts.out.join("summary.json");
    std::fs::write(
        &sj,
        serde_json::to_string_pretty(&summary).expect("serialisable"),
    )
    .map_err(|e| werr(&sj, e))?;
    Ok(summary)
}
