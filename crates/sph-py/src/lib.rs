//! `sph._core`: the compiled part of the Python module `sph`, a thin layer over
//! sph-io. Runs release the GIL; Ctrl-C (or any Python signal handler that
//! raises) stops a run cleanly: the frames written so far and summary.json stay,
//! and the exception is raised once the run has stopped.
//!
//! The Python package (`python/sph/__init__.py`) wraps these functions and reads
//! the results with h5py.

use pyo3::exceptions::{
    PyFileExistsError, PyFileNotFoundError, PyIsADirectoryError, PyOSError, PyPermissionError,
    PyRuntimeError, PyTypeError, PyUserWarning, PyValueError,
};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use sph_core::{scene, Case, Kind, Simulation};
use sph_io::{LoadError, Monitor, Progress, RunError, RunOptions, Summary};
use std::ffi::CString;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

pyo3::create_exception!(
    sph,
    CaseError,
    PyValueError,
    "A problem with a case file or an override (bad TOML, unknown key, invalid value)."
);

/// How often a running case looks for Python signals (Ctrl-C).
const SIGNAL_POLL: Duration = Duration::from_millis(200);

/// An `OSError` of the subclass matching `kind`. The message names the path, as
/// the CLI's does (`filename` is left unset: it would replace the message in `str()`).
fn os_error(kind: std::io::ErrorKind, message: String) -> PyErr {
    use std::io::ErrorKind as K;
    match kind {
        K::NotFound => PyFileNotFoundError::new_err(message),
        K::PermissionDenied => PyPermissionError::new_err(message),
        K::IsADirectory => PyIsADirectoryError::new_err(message),
        K::AlreadyExists => PyFileExistsError::new_err(message),
        _ => PyOSError::new_err(message),
    }
}

fn load_error(e: LoadError) -> PyErr {
    match &e {
        LoadError::Read { source, .. } => os_error(source.kind(), e.to_string()),
        // The CLI says `--set key=value: ...`; here it is an entry of `overrides`.
        LoadError::Override { text, message } => {
            CaseError::new_err(format!("override {text}: {message}"))
        }
        _ => CaseError::new_err(e.to_string()),
    }
}

fn run_error(e: RunError) -> PyErr {
    match e {
        RunError::Case(c) => CaseError::new_err(c.to_string()),
        RunError::Output { .. } => {
            // The CLI's advice, in Python terms.
            let message = e.to_string().replace("--overwrite", "overwrite=True");
            let kind = if message.contains("already holds a run") {
                std::io::ErrorKind::AlreadyExists
            } else {
                std::io::ErrorKind::Other
            };
            os_error(kind, message)
        }
        RunError::Write { .. } => os_error(std::io::ErrorKind::Other, e.to_string()),
        RunError::Threads(_) | RunError::Rank(..) => PyRuntimeError::new_err(e.to_string()),
        RunError::Resume(_) => PyRuntimeError::new_err(e.to_string().replace("--resume", "resume")),
    }
}

/// A float as a TOML float (always with a point or an exponent, so that it stays a float).
fn toml_float(x: f64) -> String {
    if x.is_nan() {
        "nan".to_string()
    } else {
        // Debug formatting gives the shortest round-tripping form: 0.1, 1.0, 1e-7, inf, -inf.
        format!("{x:?}")
    }
}

/// A Python value as TOML value text: bool -> true/false, str -> quoted string,
/// int/float as numbers (numpy scalars too), list/tuple -> array.
fn toml_value(v: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(b) = v.cast::<PyBool>() {
        return Ok(if b.is_true() { "true" } else { "false" }.to_string());
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(v.str()?.to_cow()?.into_owned());
    }
    if let Ok(f) = v.cast::<PyFloat>() {
        return Ok(toml_float(f.value()));
    }
    if let Ok(s) = v.cast::<PyString>() {
        // A JSON string literal is a valid TOML basic string.
        return Ok(serde_json::to_string(&s.to_cow()?).expect("a string serialises"));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items = v
            .try_iter()?
            .map(|item| toml_value(&item?))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(format!("[{}]", items.join(", ")));
    }
    // Other numbers (numpy scalars): integers through __index__, reals through __float__.
    if v.hasattr("__index__")? {
        return Ok(v.call_method0("__index__")?.str()?.to_cow()?.into_owned());
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(toml_float(x));
    }
    Err(PyTypeError::new_err(format!(
        "cannot use a {} as a case value (use a bool, number, str or list)",
        v.get_type().name()?
    )))
}

/// `overrides` as `key=value` strings: a dict {dotted key: value} or a list of
/// "key=value" strings (the CLI's `--set` syntax), applied in order.
fn override_strings(overrides: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<String>> {
    let Some(o) = overrides else {
        return Ok(Vec::new());
    };
    if o.is_none() {
        return Ok(Vec::new());
    }
    if let Ok(d) = o.cast::<PyDict>() {
        return d
            .iter()
            .map(|(k, v)| {
                let key: String = k
                    .extract()
                    .map_err(|_| PyTypeError::new_err("override keys must be str"))?;
                Ok(format!("{key}={}", toml_value(&v)?))
            })
            .collect();
    }
    if o.is_instance_of::<PyString>() {
        return Err(PyTypeError::new_err(
            "overrides must be a dict or a list of \"key=value\" strings, not a str",
        ));
    }
    o.try_iter()
        .map_err(|_| {
            PyTypeError::new_err("overrides must be a dict or a list of \"key=value\" strings")
        })?
        .map(|item| {
            item?
                .extract::<String>()
                .map_err(|_| PyTypeError::new_err("override list items must be \"key=value\" str"))
        })
        .collect()
}

fn load(case_path: &Path, overrides: &[String]) -> PyResult<Case> {
    sph_io::load_case(case_path, overrides).map_err(load_error)
}

/// Issue the case's warnings (valid settings likely to spoil the result) as
/// UserWarnings, pointing at the caller of `sph.run`.
fn warn_case(py: Python<'_>, case_path: &Path, case: &Case) -> PyResult<()> {
    for w in case.warnings() {
        let text = format!("{}: {w}", case_path.display()).replace('\0', " ");
        let text = CString::new(text).expect("no NUL left");
        // Level 1 is the caller of `_core.run` (the `sph.run` wrapper), 2 its caller.
        PyErr::warn(py, py.get_type::<PyUserWarning>().as_any(), &text, 2)?;
    }
    Ok(())
}

/// A Python dict from anything serialisable, through JSON (keeps key order).
fn to_py_dict<'py>(py: Python<'py>, value: &Summary) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// Stops the run when the watching (Python) thread has seen a signal.
struct StopFlag<'a>(&'a AtomicBool);

impl Monitor for StopFlag<'_> {
    fn progress(&mut self, _: &Progress) {}
    fn stop_requested(&mut self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// Run a case, writing results.h5, results.xdmf and summary.json into `out`.
///
/// `overrides` is a dict {dotted key: value} or a list of "key=value" strings.
/// `threads` defaults to all cores. The case's warnings (settings likely to spoil
/// the result) are issued as UserWarnings first. Returns the run summary
/// (summary.json) as a dict; a run that went unstable returns normally with status
/// "unstable". The GIL is released while the case runs; KeyboardInterrupt stops it
/// after the current step (status "interrupted" in summary.json) and is then raised.
#[pyfunction]
#[pyo3(signature = (case_path, out, overrides=None, threads=None, overwrite=false, resume=false, checkpoint_steps=None))]
#[allow(clippy::too_many_arguments)]
fn run<'py>(
    py: Python<'py>,
    case_path: PathBuf,
    out: PathBuf,
    overrides: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
    overwrite: bool,
    resume: bool,
    checkpoint_steps: Option<u64>,
) -> PyResult<Bound<'py, PyAny>> {
    if threads == Some(0) {
        return Err(PyValueError::new_err("threads must be at least 1"));
    }
    let overrides = override_strings(overrides)?;
    let case = load(&case_path, &overrides)?;
    warn_case(py, &case_path, &case)?;
    if checkpoint_steps == Some(0) {
        return Err(PyValueError::new_err("checkpoint_steps must be at least 1"));
    }
    let opts = RunOptions {
        out,
        threads,
        overwrite,
        resume,
        checkpoint_steps,
        checkpoint_seconds: Some(300.0),
        ranks: None,
    };
    let stop = AtomicBool::new(false);
    let mut interrupt: Option<PyErr> = None;
    // The run goes on a thread of its own; this (the caller's, usually the main)
    // thread waits for it and checks for signals, which Python only handles on the
    // main thread.
    let result = py.detach(|| {
        std::thread::scope(|s| {
            let (done_tx, done_rx) = mpsc::channel::<()>();
            let worker = s.spawn(|| {
                let _done = done_tx; // dropped, so signalled, however the run ends
                sph_io::run_case(&case, &opts, &mut StopFlag(&stop))
            });
            while let Err(mpsc::RecvTimeoutError::Timeout) = done_rx.recv_timeout(SIGNAL_POLL) {
                if interrupt.is_none() {
                    if let Err(e) = Python::attach(|py| py.check_signals()) {
                        interrupt = Some(e);
                        stop.store(true, Ordering::Relaxed);
                    }
                }
            }
            worker
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
        })
    });
    if let Some(e) = interrupt {
        return Err(e);
    }
    let summary = result.map_err(run_error)?;
    to_py_dict(py, &summary)
}

/// Validate a case (with overrides) and describe it without running it.
///
/// Returns a dict: "case" (the resolved TOML, every default filled in), "name",
/// "description", "warnings" (settings likely to spoil the result), "particles",
/// "fluid_particles" (water), "wall_particles", "body_particles", "air_particles",
/// "air_c0" (None single-phase), "dx", "h", "h_over_dx",
/// "c0", "max_speed", "scheme" ("symplectic", "symplectic_fused" or "verlet"), "dt" (the first time
/// step) and "dt_limits" (acoustic, force, viscous), "end", "frame_interval", "frames", "steps_estimate" and
/// "memory_bytes" (solver memory, approximate).
#[pyfunction]
#[pyo3(signature = (case_path, overrides=None))]
fn check<'py>(
    py: Python<'py>,
    case_path: PathBuf,
    overrides: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let overrides = override_strings(overrides)?;
    let case = load(&case_path, &overrides)?;
    let sim = py
        .detach(|| Simulation::new(&case))
        .map_err(|e| CaseError::new_err(e.to_string()))?;
    let count = |k| sim.particles.count(k);
    let (nf, nw, nb) = (count(Kind::Fluid), count(Kind::Wall), count(Kind::Body));
    let n = sim.particles.len();
    let prm = &sim.params;
    let end = case.end_time();
    let interval = case.frame_interval();
    let d = PyDict::new(py);
    d.set_item("case", sph_io::case::resolved_toml(&case))?;
    d.set_item("name", &case.scene.name)?;
    d.set_item("description", &case.scene.description)?;
    d.set_item("warnings", case.warnings())?;
    d.set_item("particles", n)?;
    d.set_item("fluid_particles", nf)?;
    d.set_item("wall_particles", nw)?;
    d.set_item("body_particles", nb)?;
    d.set_item("air_particles", count(Kind::Air))?;
    d.set_item("air_c0", prm.air.map(|a| a.eos.c0))?;
    d.set_item("dx", prm.dx)?;
    d.set_item("h", prm.h)?;
    d.set_item("h_over_dx", case.resolution.h_over_dx)?;
    d.set_item("c0", prm.eos.c0)?;
    d.set_item("max_speed", prm.max_speed)?;
    d.set_item(
        "scheme",
        match prm.scheme {
            sph_core::config::Scheme::Symplectic => "symplectic",
            sph_core::config::Scheme::SymplecticFused => "symplectic_fused",
            sph_core::config::Scheme::Verlet => "verlet",
        },
    )?;
    d.set_item("dt", sim.dt)?;
    let limits = PyDict::new(py);
    limits.set_item("acoustic", sim.limits.acoustic)?;
    limits.set_item("force", sim.limits.force)?;
    limits.set_item("viscous", sim.limits.viscous)?;
    d.set_item("dt_limits", limits)?;
    d.set_item("end", end)?;
    d.set_item("frame_interval", interval)?;
    // Frames at every interval before the end, plus the initial and the final one.
    d.set_item("frames", (end / interval - 1e-9).ceil() as usize + 1)?;
    d.set_item("steps_estimate", end / sim.dt)?;
    d.set_item("memory_bytes", n * scene::bytes_per_particle(&case))?;
    Ok(d)
}

/// The version of the solver (the sph-io crate).
#[pyfunction]
fn version() -> &'static str {
    sph_io::runner::VERSION
}

/// Wedge-entry reference pressure (sph_core::reference) at z/(V t) on the face:
/// `model` is "wagner" (linear, flat plate), "outer_quadratic" or "mlm"
/// (modified Logvinovich). Returns Cp = p / (rho V^2 / 2); NaN outside the
/// wetted face (z/(V t) not in (-1, pi/2 - 1)).
#[pyfunction]
fn wedge_cp(model: &str, beta_deg: f64, z_over_vt: f64) -> PyResult<f64> {
    use sph_core::reference as r;
    let xi = r::xi_of(z_over_vt);
    if !(0.0..1.0).contains(&xi) {
        return Ok(f64::NAN);
    }
    match model {
        "wagner" => Ok(r::cp_wagner(beta_deg, xi)),
        "outer_quadratic" => Ok(r::cp_outer_quadratic(beta_deg, xi)),
        "mlm" => Ok(r::cp_mlm(beta_deg, xi)),
        other => Err(pyo3::exceptions::PyValueError::new_err(format!(
            "model: unknown `{other}` (wagner, outer_quadratic, mlm)"
        ))),
    }
}

/// Wedge-entry reference numbers for a deadrise (degrees): kappa, the jet-root
/// bound kappa^2, the MLM peak (z/(V t), Cp), the force coefficients
/// F / (rho V^3 t) of linear Wagner and MLM, and (30 deg only) the similarity
/// solution's peak.
#[pyfunction]
fn wedge_reference<'py>(
    py: Python<'py>,
    beta_deg: f64,
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    use sph_core::reference as r;
    let d = pyo3::types::PyDict::new(py);
    d.set_item("kappa", r::kappa(beta_deg))?;
    d.set_item("cp_max_jet_root", r::cp_max_jet_root(beta_deg))?;
    let (xi, cp) = r::mlm_peak(beta_deg);
    d.set_item("mlm_peak", (r::z_over_vt(xi), cp))?;
    d.set_item("force_wagner", r::force_coefficient_wagner(beta_deg))?;
    d.set_item("force_mlm", r::force_coefficient_mlm(beta_deg))?;
    if (beta_deg - 30.0).abs() < 1e-9 {
        d.set_item("similarity_peak", r::SIMILARITY_30DEG_PEAK)?;
    }
    Ok(d)
}

/// The drop test of Zhao, Faltinsen & Aarsnes (1996) as digitised in wedge.md:
/// mass (kg/m), speed (m/s), the measured velocity (t_v s, v m/s downward), the
/// measured and nonlinear-2D force per metre (t_f s, f, f_2d N/m), and the
/// velocity of a 2D body under the measured force per metre (v_2d at t_v).
#[pyfunction]
fn zhao1996_drop<'py>(py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    use numpy::IntoPyArray;
    use sph_core::reference::zhao1996 as z;
    let d = pyo3::types::PyDict::new(py);
    d.set_item("mass", z::MASS)?;
    d.set_item("speed", z::SPEED)?;
    let tv: Vec<f64> = z::VELOCITY.iter().map(|r| r.0).collect();
    let v2: Vec<f64> = tv
        .iter()
        .map(|&t| z::velocity_2d_from_measured_force(t, 9.81))
        .collect();
    d.set_item(
        "v",
        z::VELOCITY
            .iter()
            .map(|r| r.1)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    d.set_item("v_2d", v2.into_pyarray(py))?;
    d.set_item("t_v", tv.into_pyarray(py))?;
    let col = |k: usize| -> Vec<f64> {
        z::SECTION_FORCE
            .iter()
            .map(|r| [r.0, r.1 / z::SECTION, r.2 / z::SECTION][k])
            .collect()
    };
    d.set_item("t_f", col(0).into_pyarray(py))?;
    d.set_item("f", col(1).into_pyarray(py))?;
    d.set_item("f_2d", col(2).into_pyarray(py))?;
    Ok(d)
}

/// A float vector handed back to Python.
type Array1<'py> = Bound<'py, numpy::PyArray1<f64>>;

fn vec2s(a: &numpy::PyReadonlyArray2<'_, f64>, name: &str) -> PyResult<Vec<sph_core::Vec2>> {
    let v = a.as_array();
    if v.ncols() != 2 {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "{name}: expected an (n, 2) array, got {:?}",
            v.shape()
        )));
    }
    Ok(v.rows()
        .into_iter()
        .map(|r| sph_core::Vec2::new(r[0], r[1]))
        .collect())
}

fn kernel_of(kind: &str, h: f64) -> PyResult<sph_core::kernel::Kernel> {
    use sph_core::kernel::{Kernel, KernelKind};
    let k = match kind {
        "wendland" => KernelKind::Wendland,
        "cubic_spline" => KernelKind::CubicSpline,
        other => {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "kernel: unknown `{other}` (wendland, cubic_spline)"
            )))
        }
    };
    if !(h.is_finite() && h > 0.0) {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "h: must be positive, got {h}"
        )));
    }
    Ok(Kernel::new(k, h))
}

fn same_len(n: usize, pairs: &[(&str, usize)]) -> PyResult<()> {
    for (name, m) in pairs {
        if *m != n {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "{name}: has {m} entries, expected {n}"
            )));
        }
    }
    Ok(())
}

/// Kernel interpolation of a particle field at points (sph_core::postprocess):
/// method "shepard" (zeroth order) or "linear" (first order, exact for linear
/// fields). Returns (values, filling): filling is sum W V, 1 inside the fluid;
/// points with no particle in reach get NaN.
#[pyfunction]
#[pyo3(signature = (position, volume, values, points, h, kernel="wendland", method="shepard"))]
#[allow(clippy::too_many_arguments)]
fn interpolate<'py>(
    py: Python<'py>,
    position: numpy::PyReadonlyArray2<'py, f64>,
    volume: numpy::PyReadonlyArray1<'py, f64>,
    values: numpy::PyReadonlyArray1<'py, f64>,
    points: numpy::PyReadonlyArray2<'py, f64>,
    h: f64,
    kernel: &str,
    method: &str,
) -> PyResult<(Array1<'py>, Array1<'py>)> {
    use sph_core::postprocess::Interp;
    let pos = vec2s(&position, "position")?;
    let pts = vec2s(&points, "points")?;
    let vol = volume.as_array().to_vec();
    let val = values.as_array().to_vec();
    same_len(pos.len(), &[("volume", vol.len()), ("values", val.len())])?;
    let m = match method {
        "shepard" => Interp::Shepard,
        "linear" => Interp::Linear,
        other => {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "method: unknown `{other}` (shepard, linear)"
            )))
        }
    };
    let k = kernel_of(kernel, h)?;
    let out = py.detach(|| sph_core::postprocess::interpolate(&k, &pos, &vol, &val, &pts, m));
    let (v, s): (Vec<f64>, Vec<f64>) = out.into_iter().unzip();
    Ok((
        numpy::PyArray1::from_vec(py, v),
        numpy::PyArray1::from_vec(py, s),
    ))
}

/// Free-surface particles by the divergence of position (div r < threshold;
/// 2 in the bulk of a 2D fluid). Returns a boolean array.
#[pyfunction]
#[pyo3(signature = (position, volume, h, kernel="wendland", threshold=1.5))]
fn free_surface<'py>(
    py: Python<'py>,
    position: numpy::PyReadonlyArray2<'py, f64>,
    volume: numpy::PyReadonlyArray1<'py, f64>,
    h: f64,
    kernel: &str,
    threshold: f64,
) -> PyResult<Bound<'py, numpy::PyArray1<bool>>> {
    let pos = vec2s(&position, "position")?;
    let vol = volume.as_array().to_vec();
    same_len(pos.len(), &[("volume", vol.len())])?;
    let k = kernel_of(kernel, h)?;
    let out = py.detach(|| sph_core::postprocess::free_surface(&k, &pos, &vol, threshold));
    Ok(numpy::PyArray1::from_vec(py, out))
}

/// The air cavity over a submerged body on the plane x0, from one frame's
/// position, kind, pressure and volume (m / rho): a dict with "sealed",
/// "closure_y", "air_pressure", "air_particles", "lining_pressure"
/// (see sph_core::postprocess::cavity).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (position, kind, pressure, volume, x0, lid_y, half_width, water_top, dx, h, kernel="wendland"))]
fn cavity<'py>(
    py: Python<'py>,
    position: numpy::PyReadonlyArray2<'py, f64>,
    kind: numpy::PyReadonlyArray1<'py, u8>,
    pressure: numpy::PyReadonlyArray1<'py, f64>,
    volume: numpy::PyReadonlyArray1<'py, f64>,
    x0: f64,
    lid_y: f64,
    half_width: f64,
    water_top: f64,
    dx: f64,
    h: f64,
    kernel: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let pos = vec2s(&position, "position")?;
    let kind = kind.as_array().to_vec();
    let p = pressure.as_array().to_vec();
    let vol = volume.as_array().to_vec();
    same_len(
        pos.len(),
        &[
            ("kind", kind.len()),
            ("pressure", p.len()),
            ("volume", vol.len()),
        ],
    )?;
    let k = kernel_of(kernel, h)?;
    let c = py.detach(|| {
        let surf = sph_core::postprocess::water_surface(&k, &pos, &kind, &vol);
        sph_core::postprocess::cavity(&pos, &kind, &p, &surf, x0, lid_y, half_width, water_top, dx)
    });
    let d = PyDict::new(py);
    d.set_item("sealed", c.sealed)?;
    d.set_item("closure_y", c.closure_y)?;
    d.set_item("air_pressure", c.air_pressure)?;
    d.set_item("air_particles", c.air_particles)?;
    d.set_item("lining_pressure", c.lining_pressure)?;
    Ok(d)
}

/// Cp samples (t, z/(V t), Cp) of one probe sample of a constant-speed wedge
/// entry, exactly as the solver writes them to cp.csv.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn wedge_cp_rows<'py>(
    py: Python<'py>,
    time: f64,
    keel_y: f64,
    surface_y: numpy::PyReadonlyArray1<'py, f64>,
    face: numpy::PyReadonlyArray1<'py, u32>,
    pressure: numpy::PyReadonlyArray1<'py, f64>,
    valid: numpy::PyReadonlyArray1<'py, u8>,
    y_free: f64,
    speed: f64,
    t_contact: f64,
    rho0: f64,
) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    let sy = surface_y.as_array().to_vec();
    let fc = face.as_array().to_vec();
    let p = pressure.as_array().to_vec();
    let ok: Vec<bool> = valid.as_array().iter().map(|&v| v != 0).collect();
    same_len(
        sy.len(),
        &[
            ("face", fc.len()),
            ("pressure", p.len()),
            ("valid", ok.len()),
        ],
    )?;
    let rows = sph_core::postprocess::cp_rows(
        time, keel_y, &sy, &fc, &p, &ok, y_free, speed, t_contact, rho0,
    );
    let n = rows.len();
    let flat: Vec<f64> = rows.into_iter().flatten().collect();
    use numpy::PyArrayMethods;
    numpy::PyArray1::from_vec(py, flat).reshape([n, 3])
}

/// Force of probe pressures on a body, F = - sum p n ds over valid probes (N/m).
#[pyfunction]
fn probe_force<'py>(
    normal: numpy::PyReadonlyArray2<'py, f64>,
    ds: numpy::PyReadonlyArray1<'py, f64>,
    pressure: numpy::PyReadonlyArray1<'py, f64>,
    valid: numpy::PyReadonlyArray1<'py, u8>,
) -> PyResult<(f64, f64)> {
    let n = vec2s(&normal, "normal")?;
    let d = ds.as_array().to_vec();
    let p = pressure.as_array().to_vec();
    let ok: Vec<bool> = valid.as_array().iter().map(|&v| v != 0).collect();
    same_len(
        n.len(),
        &[("ds", d.len()), ("pressure", p.len()), ("valid", ok.len())],
    )?;
    let f = sph_core::postprocess::probe_force(&n, &d, &p, &ok);
    Ok((f.x, f.y))
}

/// The `sph` command with these arguments (the program's name first), run in
/// this process without the GIL: its exit status (`sph.cli.main`, the console
/// script, exits with it).
#[pyfunction]
fn cli(py: Python<'_>, args: Vec<String>) -> i32 {
    py.detach(|| sph_cli::main_with_args(args))
}

#[pymodule]
#[pyo3(name = "_core")]
fn core_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(cli, m)?)?;
    m.add_function(wrap_pyfunction!(interpolate, m)?)?;
    m.add_function(wrap_pyfunction!(free_surface, m)?)?;
    m.add_function(wrap_pyfunction!(cavity, m)?)?;
    m.add_function(wrap_pyfunction!(wedge_cp_rows, m)?)?;
    m.add_function(wrap_pyfunction!(probe_force, m)?)?;
    m.add_function(wrap_pyfunction!(wedge_cp, m)?)?;
    m.add_function(wrap_pyfunction!(wedge_reference, m)?)?;
    m.add_function(wrap_pyfunction!(zhao1996_drop, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    m.add("CaseError", m.py().get_type::<CaseError>())?;
    m.add("__version__", sph_io::runner::VERSION)?;
    m.add("__commit__", sph_io::runner::COMMIT)?;
    Ok(())
}
