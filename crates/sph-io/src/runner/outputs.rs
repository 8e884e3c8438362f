//! The files of an output folder that grow during a run: results.h5 and its
//! XDMF index, body.csv, cp.csv, gauges.csv, probes.csv and cavities.csv. `Outputs` opens
//! them (fresh, or cut back to a checkpoint) and says where they stand.

use super::{werr, RunError};
use crate::checkpoint::Checkpoint;
use crate::h5::{H5Writer, SeriesRow};
use crate::xdmf::{self, XdmfFrame};
use sph_core::probes::Sample;
use sph_core::{Case, Frame, Simulation};
use std::path::{Path, PathBuf};

/// The text outputs a checkpoint records the size of (truncated back on resume).
pub(super) const TEXT_OUTPUTS: [&str; 6] = [
    "body.csv",
    "cp.csv",
    "cs.csv",
    "probes.csv",
    "gauges.csv",
    "cavities.csv",
];

/// What the outputs read off the solver at a series row: the body's probes
/// (for their force), its gauges and the points of `output.probes`. Taken on
/// every rank of a split run (each read is collective there), written by
/// rank 0.
pub(super) struct Readings {
    probes: Vec<Sample>,
    gauges: Vec<Sample>,
    points: Vec<Sample>,
}

impl Readings {
    pub fn take(case: &Case, sim: &Simulation) -> Self {
        let body = sim.body.as_ref();
        let points: Vec<sph_core::Vec2> = case
            .output
            .probes
            .iter()
            .map(|p| sph_core::Vec2::new(p[0], p[1]))
            .collect();
        Readings {
            probes: body.map_or(Vec::new(), |_| sim.probe_samples()),
            gauges: match body {
                Some(b) if !b.gauges.is_empty() => sim.gauge_samples(),
                _ => Vec::new(),
            },
            points: if points.is_empty() {
                Vec::new()
            } else {
                sim.point_samples(&points)
            },
        }
    }
}

/// Every growing output of one run.
pub(super) struct Outputs {
    dir: PathBuf,
    h5_path: PathBuf,
    xdmf_path: PathBuf,
    pub h5: H5Writer,
    body: Option<BodyOutput>,
    points: Option<PointProbes>,
    /// cavities.csv (`air.cavities = "adiabatic"`).
    cavities: Option<std::io::BufWriter<std::fs::File>>,
    /// The frames written so far, as results.xdmf lists them.
    pub index: Vec<XdmfFrame>,
}

impl Outputs {
    /// Create the outputs of a fresh run (`resumed` None) or reopen those of
    /// the run a checkpoint stands in, cut back to where it was taken.
    pub fn open(
        case: &Case,
        sim: &Simulation,
        dir: &Path,
        attributes: &[(&str, &str)],
        resumed: Option<&Checkpoint>,
    ) -> Result<Self, RunError> {
        let h5_path = dir.join("results.h5");
        let xdmf_path = dir.join("results.xdmf");
        let h5 = match resumed {
            Some(ck) => H5Writer::reopen(
                &h5_path,
                ck.schedule.frame_times.len(),
                ck.schedule.n_series,
            ),
            None => H5Writer::create(
                &h5_path,
                attributes,
                &[
                    ("dx", sim.params.dx),
                    ("h", sim.params.h),
                    ("c0", sim.params.eos.c0),
                    ("rho0", sim.params.eos.rho0),
                ],
            ),
        }
        .map_err(|e| werr(&h5_path, e))?;
        let sizes = resumed.map(|ck| ck.schedule.files.as_slice());
        let body = match &sim.body {
            Some(b) => Some(
                BodyOutput::create(
                    dir,
                    &h5,
                    case,
                    b,
                    resumed.map(|ck| (ck.schedule.body_rows, sizes.unwrap_or(&[]))),
                )
                .map_err(|e| werr(dir, e))?,
            ),
            None => None,
        };
        let points =
            PointProbes::create(dir, &case.output.probes, sizes).map_err(|e| werr(dir, e))?;
        let adiabatic = sim.params.air.is_some_and(|a| a.adiabatic.is_some());
        let cavities = if adiabatic {
            Some(
                text_output(dir, "cavities.csv", CAVITIES_HEADER, sizes)
                    .map_err(|e| werr(dir, e))?,
            )
        } else {
            None
        };
        let smoothing = sim.params.levels.is_some();
        let index = match resumed {
            None => Vec::new(),
            Some(ck) => ck
                .schedule
                .frame_times
                .iter()
                .enumerate()
                .map(|(k, &time)| {
                    Ok(XdmfFrame {
                        time,
                        group: H5Writer::frame_name(k),
                        n: h5.frame_len(k)?,
                        smoothing,
                    })
                })
                .collect::<hdf5::Result<Vec<_>>>()
                .map_err(|e| werr(&h5_path, e))?,
        };
        Ok(Outputs {
            dir: dir.to_path_buf(),
            h5_path,
            xdmf_path,
            h5,
            body,
            points,
            cavities,
            index,
        })
    }

    /// Rewrite results.xdmf to list the frames written so far.
    pub fn write_index(&self) -> Result<(), RunError> {
        std::fs::write(&self.xdmf_path, xdmf::render("results.h5", &self.index))
            .map_err(|e| werr(&self.xdmf_path, e))
    }

    /// A frame of every particle into results.h5, listed in results.xdmf.
    pub fn frame(&mut self, f: &Frame) -> Result<(), RunError> {
        self.h5.write_frame(f).map_err(|e| werr(&self.h5_path, e))?;
        self.index.push(XdmfFrame {
            time: f.time,
            group: H5Writer::frame_name(self.index.len()),
            n: f.pos.len(),
            smoothing: !f.h.is_empty(),
        });
        self.write_index()
    }

    /// The rows written at every series row: body.csv, gauges.csv, probes.csv.
    pub fn series(&mut self, sim: &Simulation, r: &Readings) -> Result<(), RunError> {
        if let Some(b) = &mut self.body {
            b.series(sim, r).map_err(|e| werr(&self.dir, e))?;
        }
        if let Some(p) = &mut self.points {
            p.sample(sim.time, &r.points)
                .map_err(|e| werr(&self.dir, e))?;
        }
        if let Some(f) = &mut self.cavities {
            cavity_row(f, sim).map_err(|e| werr(&self.dir, e))?;
        }
        Ok(())
    }

    /// The body's probes, at every probe interval: /body and cp.csv.
    pub fn probes(&mut self, sim: &Simulation, samples: &[Sample]) -> Result<(), RunError> {
        if let Some(b) = &mut self.body {
            b.frame(sim, samples).map_err(|e| werr(&self.dir, e))?;
        }
        Ok(())
    }

    /// Append the series rows gathered since the last call to results.h5.
    pub fn append_series(&mut self, rows: &[SeriesRow]) -> Result<(), RunError> {
        self.h5
            .append_series(rows)
            .map_err(|e| werr(&self.h5_path, e))
    }

    pub fn mark_last_good(&mut self) -> Result<(), RunError> {
        self.h5.mark_last_good().map_err(|e| werr(&self.h5_path, e))
    }

    /// Flush every file, so that what a checkpoint records is on disk.
    pub fn flush(&mut self) -> Result<(), RunError> {
        self.h5.flush().map_err(|e| werr(&self.h5_path, e))?;
        if let Some(b) = self.body.as_mut() {
            b.flush().map_err(|e| werr(&self.dir, e))?;
        }
        if let Some(p) = self.points.as_mut() {
            p.flush().map_err(|e| werr(&self.dir, e))?;
        }
        if let Some(f) = self.cavities.as_mut() {
            use std::io::Write;
            f.flush().map_err(|e| werr(&self.dir, e))?;
        }
        Ok(())
    }

    /// The rows of the /body group written so far.
    pub fn body_rows(&self) -> usize {
        self.body.as_ref().map_or(0, |b| b.h5.rows())
    }

    /// The size of each text output on disk (call after `flush`).
    pub fn text_sizes(&self) -> Vec<(String, u64)> {
        TEXT_OUTPUTS
            .iter()
            .filter_map(|name| {
                let m = std::fs::metadata(self.dir.join(name)).ok()?;
                Some((name.to_string(), m.len()))
            })
            .collect()
    }

    /// Flush and close everything; returns the number of frames written.
    pub fn close(mut self) -> Result<usize, RunError> {
        self.flush()?;
        drop(self.body.take());
        Ok(self.h5.n_frames)
    }
}

/// The body's outputs: DIR/body.csv (every series row), the /body group and, for
/// a constant-speed entry, DIR/cp.csv (every frame).
struct BodyOutput {
    h5: crate::h5::BodyWriter,
    csv: std::io::BufWriter<std::fs::File>,
    cp: Option<(std::io::BufWriter<std::fs::File>, CpScale)>,
    /// cs.csv, a circle at constant speed: t, s_over_r (penetration V t / R)
    /// and the slamming coefficient cs = F_y / (rho V^2 R), every series row.
    cs: Option<(std::io::BufWriter<std::fs::File>, CpScale, f64)>,
    /// gauges.csv (`body.gauges`): t, then the pressure (Pa) at each gauge.
    gauges: Option<std::io::BufWriter<std::fs::File>>,
}

/// What turns a probe pressure into the similarity coordinates of wedge.md.
#[derive(Clone, Copy)]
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
        use sph_core::config::{MotionKind, Shape};
        let constant = b.config.motion == MotionKind::Constant;
        let y_free = case.water_top();
        let scale = CpScale {
            y_free,
            speed: b.config.entry_speed(),
            t_contact: (b.keel0.y - y_free) / b.config.entry_speed(),
            rho0: case.fluid.rho0,
        };
        // cp.csv's similarity coordinates are an upright wedge's.
        let cp = if constant && b.config.shape == Shape::Wedge && b.config.heel_deg == 0.0 {
            let f = text_output(dir, "cp.csv", "t,z_over_vt,cp", sizes)
                .map_err(|e| format!("cp.csv: {e}"))?;
            Some((f, scale))
        } else {
            None
        };
        let cs = if constant && b.config.shape == Shape::Circle {
            let f = text_output(dir, "cs.csv", "t,s_over_r,cs", sizes)
                .map_err(|e| format!("cs.csv: {e}"))?;
            Some((f, scale, b.config.half_breadth()))
        } else {
            None
        };
        Ok(BodyOutput {
            h5,
            csv,
            cp,
            cs,
            gauges,
        })
    }

    fn flush(&mut self) -> std::io::Result<()> {
        use std::io::Write;
        if let Some((f, _)) = &mut self.cp {
            f.flush()?;
        }
        if let Some((f, _, _)) = &mut self.cs {
            f.flush()?;
        }
        if let Some(f) = &mut self.gauges {
            f.flush()?;
        }
        self.csv.flush()
    }

    fn series(&mut self, sim: &Simulation, r: &Readings) -> std::io::Result<()> {
        use std::io::Write;
        let b = sim.body.as_ref().expect("body output without body");
        let fp = sim.probe_force(&r.probes);
        if let Some(g) = &mut self.gauges {
            let vals: Vec<String> = r
                .gauges
                .iter()
                .map(|s| format!("{:.9e}", s.pressure))
                .collect();
            writeln!(g, "{:.9e},{}", sim.time, vals.join(","))?;
        }
        let v = b.kin.vel;
        let f = sim.body_force;
        if let Some((out, sc, r)) = &mut self.cs {
            // The whole body's pair force; the penetration from first contact.
            let t = sim.time - sc.t_contact;
            if t > 0.0 {
                let cs = f.y / (sc.rho0 * sc.speed * sc.speed * *r);
                writeln!(out, "{:.9e},{:.6e},{:.6e}", sim.time, sc.speed * t / *r, cs)?;
            }
        }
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

    fn frame(&mut self, sim: &Simulation, samples: &[Sample]) -> Result<(), String> {
        use std::io::Write;
        let b = sim.body.as_ref().expect("body output without body");
        self.h5
            .append(sim.time, b.keel, sim.body_force, samples)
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

/// cavities.csv: every series row, the number of sealed air cavities and the
/// largest one's particles, volume, volume at the atmosphere's pressure (m^2;
/// a half domain's half), gauge pressure (Pa) and centre (m); empty fields
/// when none is sealed.
const CAVITIES_HEADER: &str = "t,sealed,particles,volume,volume_atm,pressure,x,y";

fn cavity_row(f: &mut impl std::io::Write, sim: &Simulation) -> std::io::Result<()> {
    let c = sim.sealed_cavities();
    match c.first() {
        Some(b) => writeln!(
            f,
            "{:.9e},{},{},{:.9e},{:.9e},{:.9e},{:.6e},{:.6e}",
            sim.time,
            c.len(),
            b.particles,
            b.volume,
            b.volume_atm,
            b.pressure,
            b.centre.x,
            b.centre.y
        ),
        None => writeln!(f, "{:.9e},0,,,,,,", sim.time),
    }
}

/// DIR/probes.csv: the pressure at fixed points (`output.probes`), one row per
/// series row: t, p0, p1, ... (Pa; 0 where the kernel support holds too little
/// fluid, see `sph_core::probes`).
struct PointProbes {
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
        Ok(Some(PointProbes { csv }))
    }

    fn sample(&mut self, time: f64, s: &[Sample]) -> std::io::Result<()> {
        use std::io::Write;
        let vals: Vec<String> = s.iter().map(|x| format!("{:.9e}", x.pressure)).collect();
        writeln!(self.csv, "{:.9e},{}", time, vals.join(","))
    }

    fn flush(&mut self) -> std::io::Result<()> {
        use std::io::Write;
        self.csv.flush()
    }
}
