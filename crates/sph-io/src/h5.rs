//! HDF5 output, `results.h5`:
//!
//! ```text
//! /                     attrs: program, version, case (resolved TOML), dx, h, c0
//! /frames/NNNNNN        attrs: time, step
//!     position (n, 2)  velocity (n, 2)  density (n)  pressure (n)  kind (n, u8)  mass (n)  id (n, u32)
//! /series               time, step, dt, kinetic_energy, max_density_error (one row each)
//! ```
//! Particle arrays are ordered by id. The file is flushed after every frame so that
//! a run that is killed leaves every completed frame readable; `reopen` continues
//! an interrupted run from its checkpoint.

use hdf5::types::VarLenUnicode;
use sph_core::Frame;
use std::path::Path;

pub use hdf5::Error as H5Error;

/// One row of the global time series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeriesRow {
    pub time: f64,
    pub step: u64,
    pub dt: f64,
    pub kinetic_energy: f64,
    pub max_density_error: f64,
}

pub struct H5Writer {
    pub(crate) file: hdf5::File,
    frames: hdf5::Group,
    series: hdf5::Group,
    n_series: usize,
    pub n_frames: usize,
}

fn str_attr(loc: &hdf5::Location, name: &str, value: &str) -> hdf5::Result<()> {
    let v: VarLenUnicode = value
        .parse()
        .map_err(|e| hdf5::Error::from(format!("{e}")))?;
    loc.new_attr::<VarLenUnicode>()
        .create(name)?
        .write_scalar(&v)
}

const SERIES: [&str; 5] = ["time", "step", "dt", "kinetic_energy", "max_density_error"];

impl H5Writer {
    pub fn create(
        path: &Path,
        attrs: &[(&str, &str)],
        scalars: &[(&str, f64)],
    ) -> hdf5::Result<Self> {
        let file = hdf5::File::create(path)?;
        for (k, v) in attrs {
            str_attr(&file, k, v)?;
        }
        for (k, v) in scalars {
            file.new_attr::<f64>().create(*k)?.write_scalar(v)?;
        }
        let frames = file.create_group("frames")?;
        let series = file.create_group("series")?;
        for name in SERIES {
            if name == "step" {
                series
                    .new_dataset::<u64>()
                    .chunk(1024)
                    .shape(0..)
                    .create(name)?;
            } else {
                series
                    .new_dataset::<f64>()
                    .chunk(1024)
                    .shape(0..)
                    .create(name)?;
            }
        }
        file.flush()?;
        Ok(H5Writer {
            file,
            frames,
            series,
            n_series: 0,
            n_frames: 0,
        })
    }

    /// Open the results.h5 of an interrupted run to continue it: frames from
    /// `n_frames` on and series rows from `n_series` on (written after the
    /// checkpoint) are dropped.
    pub fn reopen(path: &Path, n_frames: usize, n_series: usize) -> hdf5::Result<Self> {
        let file = hdf5::File::open_rw(path)?;
        let frames = file.group("frames")?;
        for name in frames.member_names()? {
            let k: usize = name
                .parse()
                .map_err(|_| hdf5::Error::from(format!("frames/{name}: not a frame")))?;
            if k >= n_frames {
                frames.unlink(&name)?;
            }
        }
        if frames.len() as usize != n_frames {
            return Err(hdf5::Error::from(format!(
                "holds {} frames, the checkpoint expects {n_frames}",
                frames.len()
            )));
        }
        let series = file.group("series")?;
        for name in SERIES {
            series.dataset(name)?.resize(n_series)?;
        }
        file.flush()?;
        Ok(H5Writer {
            file,
            frames,
            series,
            n_series,
            n_frames,
        })
    }

    pub fn n_series(&self) -> usize {
        self.n_series
    }

    /// The particles of frame k (their number changes where they change
    /// resolution level, `resolution.adapt`).
    pub fn frame_len(&self, k: usize) -> hdf5::Result<usize> {
        Ok(self
            .frames
            .group(&Self::frame_name(k))?
            .dataset("id")?
            .size())
    }

    /// Append rows to the time series.
    pub fn append_series(&mut self, rows: &[SeriesRow]) -> hdf5::Result<()> {
        if rows.is_empty() {
            return Ok(());
        }
        let (a, b) = (self.n_series, self.n_series + rows.len());
        let put = |name: &str, vals: Vec<f64>| -> hdf5::Result<()> {
            let ds = self.series.dataset(name)?;
            ds.resize(b)?;
            ds.write_slice(&vals, a..b)
        };
        put("time", rows.iter().map(|r| r.time).collect())?;
        put("dt", rows.iter().map(|r| r.dt).collect())?;
        put(
            "kinetic_energy",
            rows.iter().map(|r| r.kinetic_energy).collect(),
        )?;
        put(
            "max_density_error",
            rows.iter().map(|r| r.max_density_error).collect(),
        )?;
        let ds = self.series.dataset("step")?;
        ds.resize(b)?;
        ds.write_slice(&rows.iter().map(|r| r.step).collect::<Vec<u64>>(), a..b)?;
        self.n_series = b;
        Ok(())
    }

    /// Name of frame k inside /frames.
    pub fn frame_name(k: usize) -> String {
        format!("{k:06}")
    }

    /// Mark the last frame as the last good state of a run that went unstable.
    pub fn mark_last_good(&mut self) -> hdf5::Result<()> {
        let g = self
            .frames
            .group(&Self::frame_name(self.n_frames.saturating_sub(1)))?;
        g.new_attr::<u8>()
            .create("last_good_state")?
            .write_scalar(&1u8)?;
        self.file.flush()
    }

    /// The dataset of a frame's point connectivity 0..n (the XDMF topology's
    /// data item), one per particle count.
    pub fn polyvertex_name(n: usize) -> String {
        format!("polyvertex_{n}")
    }

    pub fn write_frame(&mut self, f: &Frame) -> hdf5::Result<()> {
        let name = Self::polyvertex_name(f.pos.len());
        if !self.file.link_exists(&name) {
            let ids: Vec<u32> = (0..f.pos.len() as u32).collect();
            self.file
                .new_dataset_builder()
                .with_data(&ids)
                .create(name.as_str())?;
        }
        let g = self.frames.create_group(&Self::frame_name(self.n_frames))?;
        g.new_attr::<f64>().create("time")?.write_scalar(&f.time)?;
        g.new_attr::<u64>().create("step")?.write_scalar(&f.step)?;
        let n = f.pos.len();
        let flat =
            |v: &[sph_core::Vec2]| -> Vec<f64> { v.iter().flat_map(|p| [p.x, p.y]).collect() };
        let write2 = |name: &str, data: Vec<f64>| -> hdf5::Result<()> {
            let arr = ndarray::Array2::from_shape_vec((n, 2), data).expect("n x 2");
            g.new_dataset_builder().with_data(&arr).create(name)?;
            Ok(())
        };
        write2("position", flat(&f.pos))?;
        write2("velocity", flat(&f.vel))?;
        g.new_dataset_builder()
            .with_data(&f.rho)
            .create("density")?;
        g.new_dataset_builder().with_data(&f.p).create("pressure")?;
        g.new_dataset_builder().with_data(&f.kind).create("kind")?;
        g.new_dataset_builder().with_data(&f.mass).create("mass")?;
        g.new_dataset_builder().with_data(&f.id).create("id")?;
        if !f.h.is_empty() {
            g.new_dataset_builder()
                .with_data(&f.h)
                .create("smoothing_length")?;
        }
        self.n_frames += 1;
        self.file.flush()
    }

    pub fn flush(&self) -> hdf5::Result<()> {
        self.file.flush()
    }
}

/// The /body group: probe geometry (relative to the keel) once, then one row per
/// probe sample (every `output.probe_interval`) of time, keel position, force
/// and probe pressures.
///
/// ```text
/// /body        attrs: n_probes
///     probe_surface (np, 2)  probe_at (np, 2)  probe_normal (np, 2)  probe_ds (np)  probe_face (np)
///     probe_s (np: distance along the surface from the keel, m)
///     time (nf)  keel (nf, 2)  force (nf, 2)  probe_pressure (nf, np)  probe_valid (nf, np, u8)
/// ```
pub struct BodyWriter {
    group: hdf5::Group,
    n_probes: usize,
    rows: usize,
}

impl BodyWriter {
    pub fn create(w: &H5Writer, probes: &[sph_core::body::Probe]) -> hdf5::Result<Self> {
        let g = w.file.create_group("body")?;
        let np = probes.len();
        g.new_attr::<u64>()
            .create("n_probes")?
            .write_scalar(&(np as u64))?;
        let arr2 = |f: &dyn Fn(&sph_core::body::Probe) -> sph_core::Vec2| {
            let v: Vec<f64> = probes
                .iter()
                .flat_map(|p| {
                    let q = f(p);
                    [q.x, q.y]
                })
                .collect();
            ndarray::Array2::from_shape_vec((np, 2), v).expect("np x 2")
        };
        g.new_dataset_builder()
            .with_data(&arr2(&|p| p.surface))
            .create("probe_surface")?;
        g.new_dataset_builder()
            .with_data(&arr2(&|p| p.at))
            .create("probe_at")?;
        g.new_dataset_builder()
            .with_data(&arr2(&|p| p.normal))
            .create("probe_normal")?;
        let ds: Vec<f64> = probes.iter().map(|p| p.ds).collect();
        g.new_dataset_builder().with_data(&ds).create("probe_ds")?;
        let arc: Vec<f64> = probes.iter().map(|p| p.s).collect();
        g.new_dataset_builder().with_data(&arc).create("probe_s")?;
        let face: Vec<u32> = probes.iter().map(|p| p.face as u32).collect();
        g.new_dataset_builder()
            .with_data(&face)
            .create("probe_face")?;
        g.new_dataset::<f64>().chunk(64).shape(0..).create("time")?;
        g.new_dataset::<f64>()
            .chunk((64, 2))
            .shape((0.., 2))
            .create("keel")?;
        g.new_dataset::<f64>()
            .chunk((64, 2))
            .shape((0.., 2))
            .create("force")?;
        let c = np.max(1);
        g.new_dataset::<f64>()
            .chunk((1, c))
            .shape((0.., np))
            .create("probe_pressure")?;
        g.new_dataset::<u8>()
            .chunk((1, c))
            .shape((0.., np))
            .create("probe_valid")?;
        Ok(BodyWriter {
            group: g,
            n_probes: np,
            rows: 0,
        })
    }

    /// The /body group of a run being continued, cut back to `rows` samples.
    pub fn reopen(w: &H5Writer, rows: usize) -> hdf5::Result<Self> {
        let g = w.file.group("body")?;
        let np = g.attr("n_probes")?.read_scalar::<u64>()? as usize;
        g.dataset("time")?.resize(rows)?;
        for name in ["keel", "force"] {
            g.dataset(name)?.resize((rows, 2))?;
        }
        for name in ["probe_pressure", "probe_valid"] {
            g.dataset(name)?.resize((rows, np))?;
        }
        Ok(BodyWriter {
            group: g,
            n_probes: np,
            rows,
        })
    }

    pub fn rows(&self) -> usize {
        self.rows
    }

    pub fn append(
        &mut self,
        time: f64,
        keel: sph_core::Vec2,
        force: sph_core::Vec2,
        samples: &[sph_core::probes::Sample],
    ) -> hdf5::Result<()> {
        let r = self.rows;
        let np = self.n_probes;
        let t = self.group.dataset("time")?;
        t.resize(r + 1)?;
        t.write_slice(&[time], r..r + 1)?;
        for (name, v) in [("keel", keel), ("force", force)] {
            let d = self.group.dataset(name)?;
            d.resize((r + 1, 2))?;
            d.write_slice(&ndarray::arr2(&[[v.x, v.y]]), (r..r + 1, ..))?;
        }
        let p: Vec<f64> = samples.iter().map(|s| s.pressure).collect();
        let ok: Vec<u8> = samples.iter().map(|s| s.valid as u8).collect();
        let d = self.group.dataset("probe_pressure")?;
        d.resize((r + 1, np))?;
        d.write_slice(
            &ndarray::Array2::from_shape_vec((1, np), p).expect("1 x np"),
            (r..r + 1, ..),
        )?;
        let d = self.group.dataset("probe_valid")?;
        d.resize((r + 1, np))?;
        d.write_slice(
            &ndarray::Array2::from_shape_vec((1, np), ok).expect("1 x np"),
            (r..r + 1, ..),
        )?;
        self.rows += 1;
        Ok(())
    }
}
