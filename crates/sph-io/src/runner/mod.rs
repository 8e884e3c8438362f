//! Running a case end to end: the step loop, the output schedule and the files
//! of an output folder (results.h5, results.xdmf, summary.json).

use crate::case::resolved_toml;
use crate::checkpoint::{self, Checkpoint, Schedule};
use crate::h5::SeriesRow;
use serde::Serialize;
use sph_core::{Case, Kind, Simulation};
use std::path::{Path, PathBuf};
use std::time::Instant;

mod outputs;
use outputs::{Outputs, Readings, TEXT_OUTPUTS};

pub const VERSION: &str = env!("CARGO_PKG_VERSION");
/// The git commit the solver was built from ("unknown" outside a checkout).
pub const COMMIT: &str = env!("SPH_COMMIT");
/// What `sph --version` prints: the version and the commit.
pub const LONG_VERSION: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (commit ",
    env!("SPH_COMMIT"),
    ")"
);

#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    pub out: PathBuf,
    /// Worker threads; default all cores (RAYON_NUM_THREADS is honoured too).
    pub threads: Option<usize>,
    /// Replace an existing run in `out`.
    pub overwrite: bool,
    /// Continue the run in `out` from its checkpoint.
    pub resume: bool,
    /// Write a checkpoint every this many steps (and on interruption).
    pub checkpoint_steps: Option<u64>,
    /// Write a checkpoint every this many seconds of wall time.
    pub checkpoint_seconds: Option<f64>,
    /// The ranks of a run split between processes (MPI) or threads: each
    /// rank calls [`run_case`] with its own handle; rank 0 writes the folder.
    pub ranks: Option<Ranks>,
}

/// A rank's handle on a split run's message passing (`sph_core::domain`).
#[derive(Clone)]
pub struct Ranks(pub std::sync::Arc<dyn sph_core::domain::Comm>);

impl std::fmt::Debug for Ranks {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "rank {} of {}", self.0.rank(), self.0.size())
    }
}

impl Ranks {
    /// Every rank's result of the same step as one: this rank's error, or
    /// the first other rank's (so that no rank waits on one that stopped).
    fn agree(&self, r: Result<(), RunError>) -> Result<(), RunError> {
        let msg = r.as_ref().err().map_or(String::new(), |e| e.to_string());
        let got = self.0.exchange(vec![msg.into_bytes(); self.0.size()]);
        r?;
        match got.iter().position(|m| !m.is_empty()) {
            None => Ok(()),
            Some(q) => Err(RunError::Rank(q, String::from_utf8_lossy(&got[q]).into())),
        }
    }

    /// [`Ranks::agree`], and whether any rank says yes, for each flag.
    fn agree_flags<const N: usize>(
        &self,
        r: Result<(), RunError>,
        flags: [bool; N],
    ) -> Result<[bool; N], RunError> {
        let mut bytes: Vec<u8> = flags.iter().map(|&f| f as u8).collect();
        bytes.extend(
            r.as_ref()
                .err()
                .map_or(String::new(), |e| e.to_string())
                .into_bytes(),
        );
        let got = self.0.exchange(vec![bytes; self.0.size()]);
        r?;
        if let Some(q) = got.iter().position(|m| m.len() > N) {
            return Err(RunError::Rank(
                q,
                String::from_utf8_lossy(&got[q][N..]).into(),
            ));
        }
        Ok(std::array::from_fn(|k| got.iter().any(|m| m[k] == 1)))
    }

    fn root(&self) -> bool {
        self.0.rank() == 0
    }
}

/// Rank 0, or the one process: the one that writes the folder.
fn is_root(opts: &RunOptions) -> bool {
    opts.ranks.as_ref().is_none_or(Ranks::root)
}

/// Every rank's outcome of a step that may fail on one (rank 0's writing).
fn agree(opts: &RunOptions, r: Result<(), RunError>) -> Result<(), RunError> {
    match &opts.ranks {
        Some(k) => k.agree(r),
        None => r,
    }
}

/// [`agree`] on a step that gives a value.
fn agreed<T>(opts: &RunOptions, r: Result<T, RunError>) -> Result<T, RunError> {
    match r {
        Ok(v) => agree(opts, Ok(())).map(|_| v),
        Err(e) => agree(opts, Err(e)).map(|_| unreachable!("an error stays one")),
    }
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
    /// A warning raised during the run (also kept in summary.json).
    fn warning(&mut self, _message: &str) {}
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
    pub body_particles: usize,
    /// Air particles (two-phase runs; 0 otherwise).
    pub air_particles: usize,
    /// The particles of each resolution level, finest first (one entry in a
    /// uniform run).
    pub level_particles: Vec<usize>,
    /// Particles split and groups of four merged since the run (or its
    /// resume) began (`resolution.adapt`; zero otherwise).
    pub level_splits: usize,
    pub level_merges: usize,
    pub frames: usize,
    pub wall_seconds: f64,
    pub particle_steps_per_second: f64,
    pub threads: usize,
    pub version: String,
    /// The git commit of the build.
    pub commit: String,
    /// Warnings about the case (see `Case::warnings`).
    pub warnings: Vec<String>,
    /// The step of the checkpoint this run continued from (`--resume`).
    pub resumed_from_step: Option<u64>,
    /// The ranks the run was split between (1: one process).
    pub ranks: usize,
    /// Bytes the ranks sent each other per step (the halo, the migrating
    /// particles, the reductions; 0 in one process), all ranks together.
    pub exchanged_bytes_per_step: f64,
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
    #[error("--resume: {0}")]
    Resume(String),
    #[error("rank {0} stopped: {1}")]
    Rank(usize, String),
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
    if opts.resume {
        if opts.overwrite {
            return Err(oerr("--resume and --overwrite exclude each other".into()));
        }
        for f in ["results.h5", checkpoint::FILE] {
            if !out.join(f).is_file() {
                return Err(RunError::Resume(format!(
                    "{} has no {f} to continue from",
                    out.display()
                )));
            }
        }
        return Ok(());
    }
    if out.join("results.h5").exists() && !opts.overwrite {
        return Err(oerr(
            "already holds a run (results.h5); pass --overwrite to replace it".into(),
        ));
    }
    std::fs::create_dir_all(out).map_err(|e| oerr(format!("cannot create it: {e}")))?;
    // A fresh run must not leave an older run's checkpoint to be resumed.
    let _ = std::fs::remove_file(out.join(checkpoint::FILE));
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
    // Each rank checks its memory; rank 0 alone checks and prepares the
    // folder; every rank hears how it went.
    let memory = check_memory(case, available_memory());
    let folder = memory.and_then(|_| {
        if !is_root(opts) {
            Ok(())
        } else if opts.resume {
            prepare_output(opts)
        } else {
            check_disk(case, &opts.out, free_disk(&opts.out)).and_then(|_| prepare_output(opts))
        }
    });
    agree(opts, folder)?;
    pool.install(|| run_in_pool(case, opts, monitor, pool.current_num_threads()))
}

/// The memory this machine has available (bytes), from /proc/meminfo; None
/// where that cannot be read.
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Free space (bytes) on the disk that holds `dir`, or would hold it (its
/// nearest existing ancestor); None where that cannot be read.
pub fn free_disk(dir: &Path) -> Option<u64> {
    let existing = dir.ancestors().find(|d| d.exists())?;
    let st = nix::sys::statvfs::statvfs(existing).ok()?;
    Some(st.blocks_available() as u64 * st.fragment_size() as u64)
}

/// Bytes per particle and frame in results.h5 (position, velocity, density,
/// pressure, mass: f64; kind: u8; id: u32).
const FRAME_BYTES_PER_PARTICLE: f64 = 8.0 * 7.0 + 1.0 + 4.0;

/// Refuse to start a run whose frames would not fit on the disk, rather than
/// failing when it fills up.
pub fn check_disk(case: &Case, out: &Path, free: Option<u64>) -> Result<(), RunError> {
    let Some(free) = free else {
        return Ok(());
    };
    let frames = (case.end_time() / case.frame_interval()).ceil() + 1.0;
    let need = frames * case.estimated_particles() * FRAME_BYTES_PER_PARTICLE;
    if need > free as f64 {
        return Err(RunError::Output {
            path: out.display().to_string(),
            message: format!(
                "the run writes about {:.2} GB of frames ({frames} frames), and the disk has {:.2} GB free \
                 (raise output.frame_interval or free some space)",
                need / 1e9,
                free as f64 / 1e9
            ),
        });
    }
    Ok(())
}

/// Refuse to start a case whose solver state alone would not fit in the
/// available memory, rather than failing (or swapping) late.
pub fn check_memory(case: &Case, available: Option<u64>) -> Result<(), RunError> {
    let Some(avail) = available else {
        return Ok(());
    };
    let n = case.estimated_particles();
    let need = n * sph_core::scene::bytes_per_particle(case) as f64;
    if need > avail as f64 {
        return Err(RunError::Case(sph_core::CaseError::new(
            "resolution.dx",
            format!(
                "{} makes about {n:.2e} particles, which need about {:.1} GB; this machine has {:.1} GB available",
                case.resolution.dx,
                need / 1e9,
                avail as f64 / 1e9
            ),
        )));
    }
    Ok(())
}

/// What a run has decided about its outputs: the series rows not yet in
/// results.h5 and the next frame and probe times, by their ordinal.
struct Plan {
    rows: Vec<SeriesRow>,
    next_frame: usize,
    next_probe: usize,
}

/// One run in progress: the solver, its outputs and its clock.
struct Run<'a> {
    case: &'a Case,
    opts: &'a RunOptions,
    sim: Simulation,
    /// The files (rank 0 of a split run, or the one process).
    out: Option<Outputs>,
    /// The time of the last frame written.
    last_frame: f64,
    plan: Plan,
    /// The resolved case text (results.h5's "case", the checkpoint's key).
    toml_text: String,
    started: Instant,
    /// Wall seconds spent before a resume.
    wall_before: f64,
    /// The state at the last series row: written as a final frame if the run
    /// goes unstable, so the folder ends on the last good state.
    last_good: sph_core::State,
    warnings: Vec<String>,
    clump_warned: bool,
    /// Particle-steps taken by this process's loop (the count changes where
    /// particles change resolution level).
    particle_steps: f64,
}

/// How the step loop ended.
enum Ending {
    Completed,
    Unstable(String),
    Interrupted(String),
}

fn run_in_pool(
    case: &Case,
    opts: &RunOptions,
    monitor: &mut dyn Monitor,
    threads: usize,
) -> Result<Summary, RunError> {
    let mut run = Run::start(case, opts)?;
    let first_step = run.sim.step;
    let resumed_from_step = (opts.resume).then_some(first_step);
    let loop_start = Instant::now();
    let ending = run.step_loop(monitor, loop_start)?;
    let loop_secs = loop_start.elapsed().as_secs_f64();
    let particle_steps_per_second = run.particle_steps / loop_secs.max(1e-9);
    run.finish(
        ending,
        threads,
        particle_steps_per_second,
        resumed_from_step,
    )
}

impl<'a> Run<'a> {
    /// Build the solver and open the outputs: fresh (writing the first frame
    /// and rows) or, with --resume, from the folder's checkpoint.
    fn start(case: &'a Case, opts: &'a RunOptions) -> Result<Self, RunError> {
        let started = Instant::now();
        let mut sim = match &opts.ranks {
            Some(r) => Simulation::new_on(case, r.0.clone())?,
            None => Simulation::new(case)?,
        };
        let toml_text = resolved_toml(case);
        let resumed = if opts.resume {
            // Every rank reads the checkpoint (a shared folder) and says whether
            // it could, before the collective restore.
            let read = checkpoint::read(&opts.out, &TEXT_OUTPUTS)
                .map_err(RunError::Resume)
                .and_then(|ck| {
                    if ck.case == toml_text {
                        Ok(ck)
                    } else {
                        Err(RunError::Resume(format!(
                            "the case (with its --set overrides) differs from the one the run in {} was started with",
                            opts.out.display()
                        )))
                    }
                });
            let ck = agreed(opts, read)?;
            sim.restore(ck.state.clone())
                .map_err(|m| RunError::Resume(format!("{}: {m}", opts.out.display())))?;
            Some(ck)
        } else {
            None
        };
        let attributes = [
            ("program", "sph"),
            ("version", VERSION),
            ("commit", COMMIT),
            ("case", toml_text.as_str()),
        ];
        let opened = if is_root(opts) {
            Outputs::open(case, &sim, &opts.out, &attributes, resumed.as_ref()).and_then(|o| {
                if resumed.is_some() {
                    o.write_index()?;
                }
                Ok(Some(o))
            })
        } else {
            Ok(None)
        };
        let mut out = agreed(opts, opened)?;
        let (plan, wall_before, last_frame) = match &resumed {
            Some(ck) => {
                let s = &ck.schedule;
                let plan = Plan {
                    rows: s.pending.clone(),
                    next_frame: s.next_frame,
                    next_probe: s.next_probe,
                };
                let last = s.frame_times.last().copied().unwrap_or(f64::MIN);
                (plan, s.wall_seconds, last)
            }
            None => {
                let rows = vec![series_row(&sim)];
                let readings = Readings::take(case, &sim);
                let frame = sim.frame();
                let samples = sim.probe_samples();
                let wrote = match &mut out {
                    Some(o) => o
                        .series(&sim, &readings)
                        .and_then(|_| o.frame(&frame))
                        .and_then(|_| o.probes(&sim, &samples)),
                    None => Ok(()),
                };
                agree(opts, wrote)?;
                let plan = Plan {
                    rows,
                    next_frame: 1,
                    next_probe: 1,
                };
                (plan, 0.0, sim.time)
            }
        };
        let last_good = sim.state();
        Ok(Run {
            case,
            opts,
            sim,
            out,
            last_frame,
            plan,
            toml_text,
            started,
            wall_before,
            last_good,
            warnings: case.warnings(),
            clump_warned: false,
            particle_steps: 0.0,
        })
    }

    /// Step to the end time (or until the solver fails or a stop is asked
    /// for), writing the outputs as they fall due.
    fn step_loop(
        &mut self,
        monitor: &mut dyn Monitor,
        loop_start: Instant,
    ) -> Result<Ending, RunError> {
        let end = self.case.end_time();
        let mut n = self.particles();
        // Only level changes change the count (one process: no exchange).
        let changes = self.sim.params.levels.as_ref().is_some_and(|l| l.adapt);
        let mut last_checkpoint = (self.sim.step, Instant::now());
        // Stop when within a relative 1e-12 of the end, so round-off does not add a step.
        while self.sim.time < end * (1.0 - 1e-12) {
            if let Err(e) = self.step() {
                return self.unstable(e);
            }
            let wrote = self.after_step(monitor);
            if changes {
                n = self.particles();
            }
            self.particle_steps += n as f64;
            let sim = &self.sim;
            let elapsed = loop_start.elapsed().as_secs_f64();
            monitor.progress(&Progress {
                step: sim.step,
                time: sim.time,
                end,
                dt: sim.dt,
                particles: n,
                elapsed,
                rate: self.particle_steps / elapsed.max(1e-9),
            });
            let stop = monitor.stop_requested();
            let due = self
                .opts
                .checkpoint_steps
                .is_some_and(|k| sim.step - last_checkpoint.0 >= k)
                || self
                    .opts
                    .checkpoint_seconds
                    .is_some_and(|s| last_checkpoint.1.elapsed().as_secs_f64() >= s);
            // A split run stops, and checkpoints, when any rank asks; its
            // ranks learn of a failed write in the same exchange.
            let [stop, due] = match &self.opts.ranks {
                Some(r) => r.agree_flags(wrote, [stop, due])?,
                None => wrote.map(|_| [stop, due])?,
            };
            let done = sim.time >= end * (1.0 - 1e-12);
            if stop || (due && !done) {
                self.checkpoint()?;
                last_checkpoint = (self.sim.step, Instant::now());
            }
            if stop {
                return Ok(Ending::Interrupted(format!(
                    "stopped on request at step {} (t = {:.6} s); continue with --resume",
                    self.sim.step, self.sim.time
                )));
            }
        }
        Ok(Ending::Completed)
    }

    /// The times of the next frame and the next probe sample (at most the end).
    fn next_output_times(&self) -> (f64, f64) {
        let end = self.case.end_time();
        let t_frame = (self.plan.next_frame as f64 * self.case.frame_interval()).min(end);
        let t_probe = (self.plan.next_probe as f64 * self.case.probe_interval()).min(end);
        (t_frame, t_probe)
    }

    /// One solver step, shortened to land exactly on the next output time.
    fn step(&mut self) -> Result<(), sph_core::Instability> {
        let (t_frame, t_probe) = self.next_output_times();
        let t_next = if self.sim.body.is_some() {
            t_frame.min(t_probe)
        } else {
            t_frame
        };
        if self.sim.time + self.sim.dt > t_next {
            self.sim.dt = t_next - self.sim.time;
        }
        self.sim.step()
    }

    /// The outputs that fall due at the time just reached.
    fn after_step(&mut self, monitor: &mut dyn Monitor) -> Result<(), RunError> {
        let (t_frame, t_probe) = self.next_output_times();
        let sim = &self.sim;
        let at_frame = sim.time >= t_frame * (1.0 - 1e-12);
        let at_series = sim.step.is_multiple_of(self.case.series_every() as u64) || at_frame;
        let at_probe = sim.time >= t_probe * (1.0 - 1e-12);
        // Every read first (collective in a split run, so every rank makes
        // them all, in this order), then rank 0's writing.
        let readings = at_series.then(|| Readings::take(self.case, sim));
        let samples = at_probe.then(|| sim.probe_samples());
        let frame = at_frame.then(|| sim.frame());
        if at_series {
            sim.save_state_into(&mut self.last_good);
            self.plan.rows.push(series_row(sim));
        }
        if at_frame && !self.clump_warned {
            if let Some(msg) = clumping(sim) {
                monitor.warning(&msg);
                self.warnings.push(msg);
                self.clump_warned = true;
            }
        }
        if let Some(o) = &mut self.out {
            if let Some(r) = &readings {
                o.series(sim, r)?;
            }
            if let Some(s) = &samples {
                o.probes(sim, s)?;
            }
            if let Some(f) = &frame {
                o.append_series(&self.plan.rows)?;
                o.frame(f)?;
            }
        }
        if at_probe {
            self.plan.next_probe += 1;
        }
        if at_frame {
            self.plan.rows.clear();
            self.last_frame = sim.time;
            self.plan.next_frame += 1;
        }
        Ok(())
    }

    /// The solver failed: end the folder on the last good state.
    fn unstable(&mut self, e: sph_core::Instability) -> Result<Ending, RunError> {
        let message = format!(
            "{e}; the last frame is the last good state (step {}, t = {:.6e} s)",
            self.last_good.step, self.last_good.time
        );
        let frame = (self.last_good.time > self.last_frame).then(|| {
            let good = std::mem::replace(&mut self.last_good, self.sim.state());
            self.sim.restore(good).expect("a state of this run");
            self.sim.frame()
        });
        let wrote = match &mut self.out {
            Some(o) => frame
                .as_ref()
                .map_or(Ok(()), |f| o.frame(f))
                .and_then(|_| o.mark_last_good()),
            None => Ok(()),
        };
        agree(self.opts, wrote)?;
        Ok(Ending::Unstable(message))
    }

    /// Flush every output and record where each stands, with the solver state.
    /// In a split run, collective: the ranks' states are gathered to rank 0,
    /// which writes the one checkpoint (any number of ranks can resume it).
    fn checkpoint(&mut self) -> Result<(), RunError> {
        let state = self.sim.gathered_state();
        let written = match &mut self.out {
            Some(out) => out.flush().and_then(|_| {
                let ck = Checkpoint {
                    case: self.toml_text.clone(),
                    state,
                    schedule: Schedule {
                        next_frame: self.plan.next_frame,
                        next_probe: self.plan.next_probe,
                        pending: self.plan.rows.clone(),
                        frame_times: out.index.iter().map(|f| f.time).collect(),
                        n_series: out.h5.n_series(),
                        body_rows: out.body_rows(),
                        files: out.text_sizes(),
                        wall_seconds: self.wall_before + self.started.elapsed().as_secs_f64(),
                    },
                };
                let dir = &self.opts.out;
                checkpoint::write(dir, &ck).map_err(|e| werr(&dir.join(checkpoint::FILE), e))
            }),
            None => Ok(()),
        };
        agree(self.opts, written)
    }

    /// The run's particle count (all ranks').
    fn particles(&self) -> usize {
        self.sim.counts().iter().sum()
    }

    /// Write the last rows, close the files and write summary.json.
    fn finish(
        mut self,
        ending: Ending,
        threads: usize,
        particle_steps_per_second: f64,
        resumed_from_step: Option<u64>,
    ) -> Result<Summary, RunError> {
        let root = is_root(self.opts);
        let closed = match self.out.take() {
            Some(mut o) => o.append_series(&self.plan.rows).and_then(|_| o.close()),
            None => Ok(0),
        };
        let frames = match &self.opts.ranks {
            None => closed?,
            Some(r) => {
                let n = closed.as_ref().map_or(0, |n| *n);
                r.agree(closed.map(|_| ()))?;
                n
            }
        };
        let (status, message) = match ending {
            Ending::Completed => {
                // A finished run needs no checkpoint.
                if root {
                    let _ = std::fs::remove_file(self.opts.out.join(checkpoint::FILE));
                }
                ("completed", String::new())
            }
            Ending::Unstable(m) => ("unstable", m),
            Ending::Interrupted(m) => ("interrupted", m),
        };
        let sim = &self.sim;
        let counts = sim.counts();
        let (ranks, sent) = match (&self.opts.ranks, sim.domain()) {
            (Some(r), Some(d)) => {
                let all = d.sum_counts([d.bytes_sent() as usize])[0];
                let steps = sim.step - resumed_from_step.unwrap_or(0);
                (r.0.size(), all as f64 / steps.max(1) as f64)
            }
            _ => (1, 0.0),
        };
        let summary = Summary {
            status: status.to_string(),
            message,
            steps: sim.step,
            time: sim.time,
            particles: counts.iter().sum(),
            fluid_particles: counts[Kind::Fluid as usize],
            wall_particles: counts[Kind::Wall as usize],
            body_particles: counts[Kind::Body as usize],
            air_particles: counts[Kind::Air as usize],
            level_particles: sim.level_counts(),
            level_splits: sim.level_changes.splits,
            level_merges: sim.level_changes.merges,
            frames,
            wall_seconds: self.wall_before + self.started.elapsed().as_secs_f64(),
            particle_steps_per_second,
            threads,
            version: VERSION.to_string(),
            commit: COMMIT.to_string(),
            warnings: self.warnings,
            resumed_from_step,
            ranks,
            exchanged_bytes_per_step: sent,
        };
        if !root {
            return Ok(summary);
        }
        let sj = self.opts.out.join("summary.json");
        std::fs::write(
            &sj,
            serde_json::to_string_pretty(&summary).expect("serialisable"),
        )
        .map_err(|e| werr(&sj, e))?;
        Ok(summary)
    }
}

fn series_row(sim: &Simulation) -> SeriesRow {
    SeriesRow {
        time: sim.time,
        step: sim.step,
        dt: sim.dt,
        kinetic_energy: sim.kinetic_energy(),
        max_density_error: sim.max_density_error(),
    }
}

/// At each frame: a warning once more than 1 % of the fluid has a neighbour
/// closer than half a spacing (particles clumping under negative pressure).
fn clumping(sim: &Simulation) -> Option<String> {
    let counts = sim.counts();
    let fluid = counts[Kind::Fluid as usize] + counts[Kind::Air as usize];
    let (n, first) = sim.clumped(0.5 * sim.params.dx);
    (n as f64 > 0.01 * fluid as f64).then(|| {
        format!(
            "tensile instability: {n} of {fluid} fluid particles ({:.1} %) have a neighbour \
             closer than 0.5 dx at step {} (t = {:.6e} s), {} (value: distance / dx); \
             particles clump where the pressure is negative. The Wendland kernel \
             (physics.kernel, the default) resists it far better than the cubic spline",
            100.0 * n as f64 / fluid as f64,
            sim.step,
            sim.time,
            sph_core::diagnostics::describe(&first, n)
        )
    })
}
