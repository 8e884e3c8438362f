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
    pub body_particles: usize,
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
    let mut body_out = match &sim.body {
        Some(b) => {
            Some(BodyOutput::create(&opts.out, &w, case, b).map_err(|e| werr(&opts.out, e))?)
        }
        None => None,
    };
    let mut points =
        PointProbes::create(&opts.out, &case.output.probes).map_err(|e| werr(&opts.out, e))?;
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

    let end = case.end_time();
    let interval = case.frame_interval();
    let every = case.series_every() as u64;
    let mut rows = vec![row(&sim)];
    if let Some(p) = &mut points {
        p.sample(&sim).map_err(|e| werr(&opts.out, e))?;
    }
    write_frame(&sim, &mut w, &mut index)?;
    if let Some(b) = &mut body_out {
        b.series(&sim).map_err(|e| werr(&opts.out, e))?;
        b.frame(&sim).map_err(|e| werr(&opts.out, e))?;
    }
    let mut next_frame = 1usize;
    let probe_interval = case.probe_interval();
    let mut next_probe = 1usize;
    let loop_start = Instant::now();
    let (mut status, mut message) = ("completed", String::new());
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
            message = e.to_string();
            break;
        }
        let at_frame = sim.time >= t_frame * (1.0 - 1e-12);
        if sim.step % every == 0 || at_frame {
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
    drop(body_out);
    if let Some(p) = &mut points {
        p.flush().map_err(|e| werr(&opts.out, e))?;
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

/// The body's outputs: DIR/body.csv (every series row), the /body group and, for
/// a constant-speed entry, DIR/cp.csv (every frame).
struct BodyOutput {
    h5: crate::h5::BodyWriter,
    csv: std::io::BufWriter<std::fs::File>,
    cp: Option<(std::io::BufWriter<std::fs::File>, CpScale)>,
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

impl BodyOutput {
    fn create(
        dir: &Path,
        w: &H5Writer,
        case: &Case,
        b: &sph_core::body::RigidBody,
    ) -> Result<Self, String> {
        use std::io::Write;
        let h5 = crate::h5::BodyWriter::create(w, &b.probes).map_err(|e| e.to_string())?;
        let mut csv = std::io::BufWriter::new(
            std::fs::File::create(dir.join("body.csv")).map_err(|e| e.to_string())?,
        );
        writeln!(
            csv,
            "t,x,y,vx,vy,fx,fy,fx_probe,fy_probe,theta,omega,moment"
        )
        .map_err(|e| e.to_string())?;
        let cp = if b.config.motion == sph_core::config::MotionKind::Constant {
            let mut f = std::io::BufWriter::new(
                std::fs::File::create(dir.join("cp.csv")).map_err(|e| e.to_string())?,
            );
            writeln!(f, "t,z_over_vt,cp").map_err(|e| e.to_string())?;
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
        Ok(BodyOutput { h5, csv, cp })
    }

    fn series(&mut self, sim: &Simulation) -> std::io::Result<()> {
        use std::io::Write;
        let b = sim.body.as_ref().expect("body output without body");
        let fp = sim.probe_force(&sim.probe_samples());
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
    fn create(dir: &Path, points: &[[f64; 2]]) -> std::io::Result<Option<Self>> {
        use std::io::Write;
        if points.is_empty() {
            return Ok(None);
        }
        let mut csv = std::io::BufWriter::new(std::fs::File::create(dir.join("probes.csv"))?);
        let names: Vec<String> = (0..points.len()).map(|i| format!("p{i}")).collect();
        writeln!(csv, "t,{}", names.join(","))?;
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
