//! Checkpoints: `DIR/checkpoint.h5` holds the solver state between two steps
//! (`sph_core::State`) and where the run's outputs stood, so that
//! `sph run --resume` continues bit for bit. It is written to a temporary file
//! and renamed over the old one, so a crash never leaves a half-written
//! checkpoint.
//!
//! ```text
//! /   attrs: case (resolved TOML), time, step, dt, limits [acoustic, force, viscous],
//!            body [keel x y, theta, centre x y, vel x y, omega, acc x y, alpha] (absent: none),
//!            body_load [fx, fy, mz], next_frame, next_probe, n_series, body_rows,
//!            wall_seconds, file sizes of the csv outputs (bytes_NAME)
//!     position velocity acceleration xsph (n, 2)  density mass drho pressure (n)
//!     velocity_mean (n, 2), only when a damping zone relaxes to the running mean
//!     kind (n, u8)  id (n, u32)     in the solver's cell order
//!     frame_times (frames)  pending (rows, 5) and pending_step (rows): series rows not yet in results.h5
//! ```

use crate::h5::SeriesRow;
use hdf5::types::VarLenUnicode;
use sph_core::body::Kinematics;
use sph_core::particles::{Kind, Particles};
use sph_core::timestep::StepLimits;
use sph_core::{State, Vec2};
use std::path::Path;

pub const FILE: &str = "checkpoint.h5";

/// Where the outputs stood when the checkpoint was taken.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Schedule {
    pub next_frame: usize,
    pub next_probe: usize,
    /// Series rows taken but not yet appended to results.h5.
    pub pending: Vec<SeriesRow>,
    /// Times of the frames in results.h5 (for the XDMF index).
    pub frame_times: Vec<f64>,
    /// Rows in /series and in /body.
    pub n_series: usize,
    pub body_rows: usize,
    /// Sizes of the text outputs (name, bytes).
    pub files: Vec<(String, u64)>,
    /// Wall time the run had taken (s).
    pub wall_seconds: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Checkpoint {
    pub case: String,
    pub state: State,
    pub schedule: Schedule,
}

fn e(err: hdf5::Error) -> String {
    err.to_string()
}

fn flat(v: &[Vec2]) -> ndarray::Array2<f64> {
    let d: Vec<f64> = v.iter().flat_map(|p| [p.x, p.y]).collect();
    ndarray::Array2::from_shape_vec((v.len(), 2), d).expect("n x 2")
}

fn unflat(a: ndarray::Array2<f64>) -> Vec<Vec2> {
    a.rows()
        .into_iter()
        .map(|r| Vec2::new(r[0], r[1]))
        .collect()
}

fn put_f64s(f: &hdf5::File, name: &str, v: &[f64]) -> hdf5::Result<()> {
    f.new_attr::<f64>().shape(v.len()).create(name)?.write(v)
}

fn get_f64s(f: &hdf5::File, name: &str) -> hdf5::Result<Vec<f64>> {
    f.attr(name)?.read_raw::<f64>()
}

/// Write atomically: DIR/checkpoint.h5.tmp, then rename to DIR/checkpoint.h5.
pub fn write(dir: &Path, c: &Checkpoint) -> Result<(), String> {
    let tmp = dir.join(format!("{FILE}.tmp"));
    write_file(&tmp, c).map_err(e)?;
    std::fs::rename(&tmp, dir.join(FILE)).map_err(|err| err.to_string())
}

fn write_file(path: &Path, c: &Checkpoint) -> hdf5::Result<()> {
    let f = hdf5::File::create(path)?;
    let s = &c.state;
    let p = &s.particles;
    let case: VarLenUnicode = c
        .case
        .parse()
        .map_err(|x| hdf5::Error::from(format!("{x}")))?;
    f.new_attr::<VarLenUnicode>()
        .create("case")?
        .write_scalar(&case)?;
    put_f64s(&f, "time", &[s.time])?;
    f.new_attr::<u64>().create("step")?.write_scalar(&s.step)?;
    put_f64s(&f, "dt", &[s.dt, s.dt_prev])?;
    let l = s.limits;
    put_f64s(&f, "limits", &[l.acoustic, l.force, l.viscous])?;
    if let Some((keel, theta, k)) = s.body {
        put_f64s(
            &f,
            "body",
            &[
                keel.x, keel.y, theta, k.centre.x, k.centre.y, k.vel.x, k.vel.y, k.omega, k.acc.x,
                k.acc.y, k.alpha,
            ],
        )?;
    }
    put_f64s(
        &f,
        "body_load",
        &[s.body_force.x, s.body_force.y, s.body_moment],
    )?;
    let sc = &c.schedule;
    for (name, v) in [
        ("next_frame", sc.next_frame),
        ("next_probe", sc.next_probe),
        ("n_series", sc.n_series),
        ("body_rows", sc.body_rows),
    ] {
        f.new_attr::<u64>()
            .create(name)?
            .write_scalar(&(v as u64))?;
    }
    put_f64s(&f, "wall_seconds", &[sc.wall_seconds])?;
    for (name, bytes) in &sc.files {
        f.new_attr::<u64>()
            .create(format!("bytes_{name}").as_str())?
            .write_scalar(bytes)?;
    }
    for (name, v) in [
        ("position", &p.pos),
        ("velocity", &p.vel),
        ("acceleration", &p.acc),
        ("xsph", &p.xsph),
    ] {
        f.new_dataset_builder().with_data(&flat(v)).create(name)?;
    }
    if !p.vmean.is_empty() {
        f.new_dataset_builder()
            .with_data(&flat(&p.vmean))
            .create("velocity_mean")?;
    }
    if !p.vel_prev.is_empty() {
        f.new_dataset_builder()
            .with_data(&flat(&p.vel_prev))
            .create("velocity_prev")?;
        f.new_dataset_builder()
            .with_data(p.rho_prev.as_slice())
            .create("density_prev")?;
    }
    if !p.acc_prev.is_empty() {
        f.new_dataset_builder()
            .with_data(&flat(&p.acc_prev))
            .create("acceleration_prev")?;
        f.new_dataset_builder()
            .with_data(p.drho_prev.as_slice())
            .create("drho_prev")?;
    }
    if !p.rho_atm.is_empty() {
        f.new_dataset_builder()
            .with_data(p.rho_atm.as_slice())
            .create("density_atmosphere")?;
    }
    if !p.level.is_empty() {
        f.new_dataset_builder()
            .with_data(p.level.as_slice())
            .create("level")?;
        f.new_dataset_builder()
            .with_data(p.hsml.as_slice())
            .create("smoothing_length")?;
    }
    for (name, v) in [
        ("density", &p.rho),
        ("mass", &p.mass),
        ("drho", &p.drho),
        ("pressure", &s.pressure),
    ] {
        f.new_dataset_builder()
            .with_data(v.as_slice())
            .create(name)?;
    }
    let kind: Vec<u8> = p.kind.iter().map(|k| *k as u8).collect();
    f.new_dataset_builder().with_data(&kind).create("kind")?;
    f.new_dataset_builder().with_data(&p.id).create("id")?;
    f.new_dataset_builder()
        .with_data(&sc.frame_times)
        .create("frame_times")?;
    let rows: Vec<f64> = sc
        .pending
        .iter()
        .flat_map(|r| {
            [
                r.time,
                r.step as f64,
                r.dt,
                r.kinetic_energy,
                r.max_density_error,
            ]
        })
        .collect();
    let rows = ndarray::Array2::from_shape_vec((sc.pending.len(), 5), rows).expect("m x 5");
    f.new_dataset_builder().with_data(&rows).create("pending")?;
    let steps: Vec<u64> = sc.pending.iter().map(|r| r.step).collect();
    f.new_dataset_builder()
        .with_data(&steps)
        .create("pending_step")?;
    f.flush()?;
    f.close()
}

/// Read DIR/checkpoint.h5; `files` names the text outputs whose sizes it holds.
pub fn read(dir: &Path, files: &[&str]) -> Result<Checkpoint, String> {
    let path = dir.join(FILE);
    if !path.exists() {
        return Err(format!(
            "{}: no checkpoint to resume from (the run completed, or never wrote one)",
            path.display()
        ));
    }
    read_file(&path, files)
        .map_err(|err| format!("{}: unreadable checkpoint: {err}", path.display()))
}

fn read_file(path: &Path, files: &[&str]) -> hdf5::Result<Checkpoint> {
    let f = hdf5::File::open(path)?;
    let case: VarLenUnicode = f.attr("case")?.read_scalar()?;
    let v2 =
        |name: &str| -> hdf5::Result<Vec<Vec2>> { Ok(unflat(f.dataset(name)?.read_2d::<f64>()?)) };
    let v1 = |name: &str| -> hdf5::Result<Vec<f64>> { f.dataset(name)?.read_raw::<f64>() };
    let kind = f
        .dataset("kind")?
        .read_raw::<u8>()?
        .into_iter()
        .map(|k| match k {
            0 => Ok(Kind::Fluid),
            1 => Ok(Kind::Wall),
            2 => Ok(Kind::Body),
            3 => Ok(Kind::Air),
            _ => Err(hdf5::Error::from(format!("particle kind {k}"))),
        })
        .collect::<hdf5::Result<Vec<Kind>>>()?;
    let members = f.member_names()?;
    // A scheme's or a model's own arrays, empty where the run has none.
    let has = |name: &str| members.iter().any(|m| m == name);
    let opt_v2 = |name: &str| if has(name) { v2(name) } else { Ok(Vec::new()) };
    let opt_v1 = |name: &str| if has(name) { v1(name) } else { Ok(Vec::new()) };
    let particles = Particles {
        pos: v2("position")?,
        vel: v2("velocity")?,
        rho: v1("density")?,
        mass: v1("mass")?,
        kind,
        id: f.dataset("id")?.read_raw::<u32>()?,
        acc: v2("acceleration")?,
        drho: v1("drho")?,
        xsph: v2("xsph")?,
        vmean: opt_v2("velocity_mean")?,
        vel_prev: opt_v2("velocity_prev")?,
        rho_prev: opt_v1("density_prev")?,
        acc_prev: opt_v2("acceleration_prev")?,
        drho_prev: opt_v1("drho_prev")?,
        rho_atm: opt_v1("density_atmosphere")?,
        level: if has("level") {
            f.dataset("level")?.read_raw::<u8>()?
        } else {
            Vec::new()
        },
        hsml: opt_v1("smoothing_length")?,
    };
    let lim = get_f64s(&f, "limits")?;
    let body = match f.attr("body") {
        Ok(a) => {
            let b = a.read_raw::<f64>()?;
            Some((
                Vec2::new(b[0], b[1]),
                b[2],
                Kinematics {
                    centre: Vec2::new(b[3], b[4]),
                    vel: Vec2::new(b[5], b[6]),
                    omega: b[7],
                    acc: Vec2::new(b[8], b[9]),
                    alpha: b[10],
                },
            ))
        }
        Err(_) => None,
    };
    let load = get_f64s(&f, "body_load")?;
    let dts = get_f64s(&f, "dt")?;
    let state = State {
        time: get_f64s(&f, "time")?[0],
        step: f.attr("step")?.read_scalar()?,
        dt: dts[0],
        dt_prev: dts.get(1).copied().unwrap_or(0.0),
        limits: StepLimits {
            acoustic: lim[0],
            force: lim[1],
            viscous: lim[2],
        },
        particles,
        pressure: v1("pressure")?,
        body,
        body_force: Vec2::new(load[0], load[1]),
        body_moment: load[2],
        share: None,
    };
    let u =
        |name: &str| -> hdf5::Result<usize> { Ok(f.attr(name)?.read_scalar::<u64>()? as usize) };
    let rows = f.dataset("pending")?.read_2d::<f64>()?;
    let steps = f.dataset("pending_step")?.read_raw::<u64>()?;
    let pending = rows
        .rows()
        .into_iter()
        .zip(steps)
        .map(|(r, step)| SeriesRow {
            time: r[0],
            step,
            dt: r[2],
            kinetic_energy: r[3],
            max_density_error: r[4],
        })
        .collect();
    let mut sizes = Vec::new();
    for name in files {
        if let Ok(a) = f.attr(format!("bytes_{name}").as_str()) {
            sizes.push((name.to_string(), a.read_scalar::<u64>()?));
        }
    }
    Ok(Checkpoint {
        case: case.as_str().to_string(),
        state,
        schedule: Schedule {
            next_frame: u("next_frame")?,
            next_probe: u("next_probe")?,
            pending,
            frame_times: v1("frame_times")?,
            n_series: u("n_series")?,
            body_rows: u("body_rows")?,
            files: sizes,
            wall_seconds: get_f64s(&f, "wall_seconds")?[0],
        },
    })
}
