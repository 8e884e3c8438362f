//! Running a case end to end: the step loop, the output schedule and the files
//! of an output folder (results.h5, results.xdmf, summary.json).

use crate::case::resolved_toml;
use crate::checkpoint::{self, Checkpoint, Schedule};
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
    /// Continue the run in `out` from its checkpoint.
    pub resume: bool,
    /// Write a checkpoint every this many steps (and on interruption).
    pub checkpoint_steps: Option<u64>,
    /// Write a checkpoint every this many seconds of wall time.
    pub checkpoint_seconds: Option<f64>,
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
    pub frames: usize,
    pub wall_seconds: f64,
    pub particle_steps_per_second: f64,
    pub threads: usize,
    pub version: String,
    /// Warnings about the case (see `Case::warnings`).
    pub warnings: Vec<String>,
    /// The step of the checkpoint this run continued from (`--resume`).
    pub resumed_from_step: Option<u64>,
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
    check_memory(case, available_memory())?;
    if !opts.resume {
        check_disk(case, &opts.out, free_disk(&opts.out))?;
    }
    prepare_output(opts)?;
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

/// The text outputs a checkpoint records the size of (truncated back on resume).
const TEXT_OUTPUTS: [&str; 4] = ["body.csv", "cp.csv", "probes.csv", "gauges.csv"];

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
    let resumed = if opts.resume {
        let ck = checkpoint::read(&opts.out, &TEXT_OUTPUTS).map_err(RunError::Resume)?;
        if ck.case != toml_text {
            return Err(RunError::Resume(format!(
                "the case (with its --set overrides) differs from the one the run in {} was started with",
                opts.out.display()
            )));
        }
        sim.restore(ck.state.clone())
            .map_err(|m| RunError::Resume(format!("{}: {m}", opts.out.display())))?;
        Some(ck)
    } else {
        None
    };
    let mut w = match &resumed {
        Some(ck) => H5Writer::reopen(
            &h5_path,
            ck.schedule.frame_times.len(),
            ck.schedule.n_series,
        ),
        None => H5Writer::create(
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
        ),
    }
    .map_err(|e| werr(&h5_path, e))?;
    let sizes = resumed.as_ref().map(|ck| ck.schedule.files.clone());
    let mut body_out = match &sim.body {
        Some(b) => Some(
            BodyOutput::create(
                &opts.out,
                &w,
                case,
                b,
                resumed
                    .as_ref()
                    .map(|ck| (ck.schedule.body_rows, sizes.as_deref().unwrap_or(&[]))),
            )
            .map_err(|e| werr(&opts.out, e))?,
        ),
        None => None,
    };
    let mut points = PointProbes::create(&opts.out, &case.output.probes, sizes.as_deref())
        .map_err(|e| werr(&opts.out, e))?;
    let mut index: Vec<XdmfFrame> = resumed.as_ref().map_or(Vec::new(), |ck| {
        ck.schedule
            .frame_times
            .iter()
            .enumerate()
            .map(|(k, &time)| XdmfFrame {
                time,
                group: H5Writer::frame_name(k),
                n,
            })
            .collect()
    });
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

    let end = case.end_time();
    let interval = case.frame_interval();
    let every = case.series_every() as u64;
    let probe_interval = case.probe_interval();
    let (mut rows, mut next_frame, mut next_probe, wall_before) = match &resumed {
        Some(ck) => {
            let s = &ck.schedule;
            std::fs::write(&xdmf_path, xdmf::render("results.h5", &index))
                .map_err(|e| werr(&xdmf_path, e))?;
            (
                s.pending.clone(),
                s.next_frame,
                s.next_probe,
                s.wall_seconds,
            )
        }
        None => {
            let rows = vec![row(&sim)];
            if let Some(p) = &mut points {
                p.sample(&sim).map_err(|e| werr(&opts.out, e))?;
            }
            write_frame(&sim, &mut w, &mut index)?;
            if let Some(b) = &mut body_out {
                b.series(&sim).map_err(|e| werr(&opts.out, e))?;
                b.frame(&sim).map_err(|e| werr(&opts.out, e))?;
            }
            (rows, 1usize, 1usize, 0.0)
        }
    };
    let first_step = sim.step;
    // The state at the last series row: written as a final frame if the run
    // goes unstable, so the folder ends on the last good state.
    let mut last_good = sim.state();
    let loop_start = Instant::now();
    let mut last_checkpoint = (sim.step, Instant::now());
    // Flush every output and record where each stands, with the solver state.
    let take_checkpoint = |sim: &Simulation,
                           w: &H5Writer,
                           body_out: &mut Option<BodyOutput>,
                           points: &mut Option<PointProbes>,
                           rows: &[SeriesRow],
                           index: &[XdmfFrame],
                           next: (usize, usize)|
     -> Result<(), RunError> {
        w.flush().map_err(|e| werr(&h5_path, e))?;
        if let Some(b) = body_out.as_mut() {
            b.flush().map_err(|e| werr(&opts.out, e))?;
        }
        if let Some(p) = points.as_mut() {
            p.flush().map_err(|e| werr(&opts.out, e))?;
        }
        let mut files = Vec::new();
        for name in TEXT_OUTPUTS {
            if let Ok(m) = std::fs::metadata(opts.out.join(name)) {
                files.push((name.to_string(), m.len()));
            }
        }
        let ck = Checkpoint {
            case: toml_text.clone(),
            state: sim.state(),
            schedule: Schedule {
                next_frame: next.0,
                next_probe: next.1,
                pending: rows.to_vec(),
                frame_times: index.iter().map(|f| f.time).collect(),
                n_series: w.n_series(),
                body_rows: body_out.as_ref().map_or(0, |b| b.h5.rows()),
                files,
                wall_seconds: wall_before + started.elapsed().as_secs_f64(),
            },
        };
        checkpoint::write(&opts.out, &ck).map_err(|e| werr(&opts.out.join(checkpoint::FILE), e))
    };
    let (mut status, mut message) = ("completed", String::new());
    let mut warnings = case.warnings();
    let mut clump_warned = false;
    // Stop when within a relative 1e-9 of the end, so round-off does not add a step.
    while sim.time < end * (1.0 - 1e-12) {
        let t_frame = (next_frame as f64 * interval).min(end);
        let t_probe = (next_probe as f64 * probe_interval).min(end);
        // Land exactly on output times.
        let t_next = if body_out.is_some() {
            t_frame.min(t_probe)
        } else {
            t_frame
        };
        if sim.time + sim.dt > t_next {
            sim.dt = t_next - sim.time;
        }
        if let Err(e) = sim.step() {
            status = "unstable";
            message = format!(
                "{e}; the last frame is the last good state (step {}, t = {:.6e} s)",
                last_good.step, last_good.time
            );
            let written = index.last().map_or(f64::MIN, |f| f.time);
            if last_good.time > written {
                sim.restore(last_good).expect("a state of this run");
                write_frame(&sim, &mut w, &mut index)?;
            }
            w.mark_last_good().map_err(|e| werr(&h5_path, e))?;
            break;
        }
        let at_frame = sim.time >= t_frame * (1.0 - 1e-12);
        if sim.step % every == 0 || at_frame {
            sim.save_state_into(&mut last_good);
            rows.push(row(&sim));
            if let Some(b) = &mut body_out {
                b.series(&sim).map_err(|e| werr(&opts.out, e))?;
            }
            if let Some(p) = &mut points {
                p.sample(&sim).map_err(|e| werr(&opts.out, e))?;
            }
        }
        if sim.time >= t_probe * (1.0 - 1e-12) {
            if let Some(b) = &mut body_out {
                b.frame(&sim).map_err(|e| werr(&opts.out, e))?;
            }
            next_probe += 1;
        }
        if at_frame {
            w.append_series(&rows).map_err(|e| werr(&h5_path, e))?;
            rows.clear();
            write_frame(&sim, &mut w, &mut index)?;
            next_frame += 1;
            if !clump_warned {
                if let Some(msg) = clumping(&sim) {
                    monitor.warning(&msg);
                    warnings.push(msg);
                    clump_warned = true;
                }
            }
        }

        let elapsed = loop_start.elapsed().as_secs_f64();
        monitor.progress(&Progress {
            step: sim.step,
            time: sim.time,
            end,
            dt: sim.dt,
            particles: n,
            elapsed,
            rate: (sim.step - first_step) as f64 * n as f64 / elapsed.max(1e-9),
        });
        let stop = monitor.stop_requested();
        let due = opts
            .checkpoint_steps
            .is_some_and(|k| sim.step - last_checkpoint.0 >= k)
            || opts
                .checkpoint_seconds
                .is_some_and(|s| last_checkpoint.1.elapsed().as_secs_f64() >= s);
        let done = sim.time >= end * (1.0 - 1e-12);
        if stop || (due && !done) {
            take_checkpoint(
                &sim,
                &w,
                &mut body_out,
                &mut points,
                &rows,
                &index,
                (next_frame, next_probe),
            )?;
            last_checkpoint = (sim.step, Instant::now());
        }
        if stop {
            status = "interrupted";
            message = format!(
                "stopped on request at step {} (t = {:.6} s); continue with --resume",
                sim.step, sim.time
            );
            break;
        }
    }
    w.append_series(&rows).map_err(|e| werr(&h5_path, e))?;
    w.flush().map_err(|e| werr(&h5_path, e))?;
    drop(body_out);
    if let Some(p) = &mut points {
        p.flush().map_err(|e| werr(&opts.out, e))?;
    }
    if status == "completed" {
        // A finished run needs no checkpoint.
        let _ = std::fs::remove_file(opts.out.join(checkpoint::FILE));
    }
    let loop_secs = loop_start.elapsed().as_secs_f64();
    let summary = Summary {
        status: status.to_string(),
        message,
        steps: sim.step,
        time: sim.time,
        particles: n,
        fluid_particles: sim.particles.count(Kind::Fluid),
        wall_particles: sim.particles.count(Kind::Wall),
        body_particles: sim.particles.count(Kind::Body),
        air_particles: sim.particles.count(Kind::Air),
        frames: w.n_frames,
        wall_seconds: wall_before + started.elapsed().as_secs_f64(),
        particle_steps_per_second: (sim.step - first_step) as f64 * n as f64 / loop_secs.max(1e-9),
        threads,
        version: VERSION.to_string(),
        warnings,
        resumed_from_step: resumed.map(|ck| ck.state.step),
    };
    let sj = opts.out.join("summary.json");
    std::fs::write(
        &sj,
        serde_json::to_string_pretty(&summary).expect("serialisable"),
    )
    .map_err(|e| werr(&sj, e))?;
    Ok(summary)
}

/// The body's outputs: DIR/body.csv (every series row), the /body group and, for
/// a constant-speed entry, DIR/cp.csv (every frame).
struct BodyOutput {
    h5: crate::h5::BodyWriter,
    csv: std::io::BufWriter<std::fs::File>,
    cp: Option<(std::io::BufWriter<std::fs::File>, CpScale)>,
    /// gauges.csv (`body.gauges`): t, then the pressure (Pa) at each gauge.
    gauges: Option<std::io::BufWriter<std::fs::File>>,
}

/// What turns a probe pressure into the similarity coordinates of wedge.md.
struct CpScale {
    /// Undisturbed free surface (m).
    y_free: f64,
    speed: f64,
    /// Time of first contact of the keel (s).
    t_contact: f64,
    rho0: f64,
}

/// A text output: created with its header line, or (resuming) the existing
/// file cut back to the size the checkpoint recorded, to be appended to.
fn text_output(
    dir: &Path,
    name: &str,
    header: &str,
    resume: Option<&[(String, u64)]>,
) -> std::io::Result<std::io::BufWriter<std::fs::File>> {
    use std::io::{Seek, Write};
    let path = dir.join(name);
    match resume {
        Some(sizes) => {
            let size = sizes.iter().find(|(n, _)| n == name).map(|(_, s)| *s);
            let Some(size) = size else {
                return Err(std::io::Error::other(format!(
                    "the checkpoint does not record {name}"
                )));
            };
            let mut f = std::fs::OpenOptions::new().write(true).open(&path)?;
            f.set_len(size)?;
            f.seek(std::io::SeekFrom::End(0))?;
            Ok(std::io::BufWriter::new(f))
        }
        None => {
            let mut f = std::io::BufWriter::new(std::fs::File::create(&path)?);
            writeln!(f, "{header}")?;
            Ok(f)
        }
    }
}

impl BodyOutput {
    /// `resume`: the /body rows and the text-file sizes of a checkpoint.
    fn create(
        dir: &Path,
        w: &H5Writer,
        case: &Case,
        b: &sph_core::body::RigidBody,
        resume: Option<(usize, &[(String, u64)])>,
    ) -> Result<Self, String> {
        let h5 = match resume {
            Some((rows, _)) => crate::h5::BodyWriter::reopen(w, rows),
            None => crate::h5::BodyWriter::create(w, &b.probes),
        }
        .map_err(|e| e.to_string())?;
        let sizes = resume.map(|r| r.1);
        let gauges = if b.gauges.is_empty() {
            None
        } else {
            let names: Vec<String> = (0..b.gauges.len()).map(|i| format!("g{i}")).collect();
            Some(
                text_output(dir, "gauges.csv", &format!("t,{}", names.join(",")), sizes)
                    .map_err(|e| format!("gauges.csv: {e}"))?,
            )
        };
        let csv = text_output(
            dir,
            "body.csv",
            "t,x,y,vx,vy,fx,fy,fx_probe,fy_probe,theta,omega,moment",
            sizes,
        )
        .map_err(|e| format!("body.csv: {e}"))?;
        let cp = if b.config.motion == sph_core::config::MotionKind::Constant {
            let f = text_output(dir, "cp.csv", "t,z_over_vt,cp", sizes)
                .map_err(|e| format!("cp.csv: {e}"))?;
            let y_free = case.water_top();
            Some((
                f,
                CpScale {
                    y_free,
                    speed: b.config.speed,
                    t_contact: (b.keel0.y - y_free) / b.config.speed,
                    rho0: case.fluid.rho0,
                },
            ))
        } else {
            None
        };
        Ok(BodyOutput {
            h5,
            csv,
            cp,
            gauges,
        })
    }

    fn flush(&mut self) -> std::io::Result<()> {
        use std::io::Write;
        if let Some((f, _)) = &mut self.cp {
            f.flush()?;
        }
        if let Some(f) = &mut self.gauges {
            f.flush()?;
        }
        self.csv.flush()
    }

    fn series(&mut self, sim: &Simulation) -> std::io::Result<()> {
        use std::io::Write;
        let b = sim.body.as_ref().expect("body output without body");
        let fp = sim.probe_force(&sim.probe_samples());
        if let Some(g) = &mut self.gauges {
            let vals: Vec<String> = sim
                .gauge_samples()
                .iter()
                .map(|s| format!("{:.9e}", s.pressure))
                .collect();
            writeln!(g, "{:.9e},{}", sim.time, vals.join(","))?;
        }
        let v = b.kin.vel;
        let f = sim.body_force;
        writeln!(
            self.csv,
            "{:.9e},{:.9e},{:.9e},{:.12e},{:.12e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e}",
            sim.time,
            b.keel.x,
            b.keel.y,
            v.x,
            v.y,
            f.x,
            f.y,
            fp.x,
            fp.y,
            b.theta,
            b.kin.omega,
            sim.body_moment
        )
    }

    fn frame(&mut self, sim: &Simulation) -> Result<(), String> {
        use std::io::Write;
        let b = sim.body.as_ref().expect("body output without body");
        let samples = sim.probe_samples();
        self.h5
            .append(sim.time, b.keel, sim.body_force, &samples)
            .map_err(|e| e.to_string())?;
        if let Some((f, sc)) = &mut self.cp {
            let surface_y: Vec<f64> = b.probes.iter().map(|p| p.surface.y).collect();
            let face: Vec<u32> = b.probes.iter().map(|p| p.face as u32).collect();
            let pressure: Vec<f64> = samples.iter().map(|s| s.pressure).collect();
            let valid: Vec<bool> = samples.iter().map(|s| s.valid).collect();
            let rows = sph_core::postprocess::cp_rows(
                sim.time,
                b.keel.y,
                &surface_y,
                &face,
                &pressure,
                &valid,
                sc.y_free,
                sc.speed,
                sc.t_contact,
                sc.rho0,
            );
            for r in rows {
                writeln!(f, "{:.9e},{:.6e},{:.6e}", r[0], r[1], r[2]).map_err(|e| e.to_string())?;
            }
            f.flush().map_err(|e| e.to_string())?;
        }
        self.csv.flush().map_err(|e| e.to_string())
    }
}

/// DIR/probes.csv: the pressure at fixed points (`output.probes`), one row per
/// series row: t, p0, p1, ... (Pa; 0 where the kernel support holds too little
/// fluid, see `sph_core::probes`).
struct PointProbes {
    points: Vec<sph_core::Vec2>,
    csv: std::io::BufWriter<std::fs::File>,
}

impl PointProbes {
    fn create(
        dir: &Path,
        points: &[[f64; 2]],
        resume: Option<&[(String, u64)]>,
    ) -> std::io::Result<Option<Self>> {
        if points.is_empty() {
            return Ok(None);
        }
        let names: Vec<String> = (0..points.len()).map(|i| format!("p{i}")).collect();
        let csv = text_output(dir, "probes.csv", &format!("t,{}", names.join(",")), resume)?;
        Ok(Some(PointProbes {
            points: points
                .iter()
                .map(|p| sph_core::Vec2::new(p[0], p[1]))
                .collect(),
            csv,
        }))
    }

    fn sample(&mut self, sim: &Simulation) -> std::io::Result<()> {
        use std::io::Write;
        let s = sph_core::probes::sample_pressure(sim, &self.points);
        let vals: Vec<String> = s.iter().map(|x| format!("{:.9e}", x.pressure)).collect();
        writeln!(self.csv, "{:.9e},{}", sim.time, vals.join(","))
    }

    fn flush(&mut self) -> std::io::Result<()> {
        use std::io::Write;
        self.csv.flush()
    }
}

/// At each frame: a warning once more than 1 % of the fluid has a neighbour
/// closer than half a spacing (particles clumping under negative pressure).
fn clumping(sim: &Simulation) -> Option<String> {
    let fluid = sim.particles.count(Kind::Fluid) + sim.particles.count(Kind::Air);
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
