"""Tests of the Python module `sph` (crates/sph-py): runs from Python, reading the
results back, agreement with the `sph` command line, and error reporting.

Needs the module installed (`pip install ./crates/sph-py`). The command-line
comparison uses target/debug/sph, else target/release/sph, else builds it.
"""

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import sph

ROOT = Path(__file__).resolve().parents[2]
CASES = ROOT / "cases"
DAM_BREAK = CASES / "dam_break.toml"
SHORT = {
    "resolution.dx": 0.1,
    "time.end": 0.05,
    "output.frame_interval": 0.025,
}


def cli_binary() -> Path:
    """The `sph` binary, built with cargo if there is none."""
    for profile in ("debug", "release"):
        p = ROOT / "target" / profile / "sph"
        if p.is_file():
            return p
    # The HDF5 the set-up scripts chose (scripts/env.sh sets SPH_CARGO_ARGS).
    extra = os.environ.get("SPH_CARGO_ARGS", "").split()
    subprocess.run(["cargo", "build", "-p", "sph-cli", *extra], cwd=ROOT, check=True)
    p = ROOT / "target" / "debug" / "sph"
    assert p.is_file(), f"cargo build -p sph-cli did not produce {p}"
    return p


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    """The short dam break run from Python on one thread."""
    out = tmp_path_factory.mktemp("py") / "run"
    return sph.run(DAM_BREAK, out, overrides=SHORT, threads=1)


def test_the_package_shows_only_its_api():
    names = set(dir(sph))
    assert not names & {"np", "os", "json", "h5py", "Any", "Dict", "Mapping", "warnings", "Path"}
    assert set(sph.__all__) <= names
    for name in sph.__all__:
        obj = getattr(sph, name)
        if callable(obj):
            assert (obj.__doc__ or "").strip(), f"sph.{name} has no docstring"


def test_version():
    v = sph.version()
    assert isinstance(v, str) and v
    assert sph.__version__ == v


def test_run_reads_back(short_run):
    res = short_run
    s = res.summary
    assert s["status"] == "completed"
    assert s["threads"] == 1
    assert s["frames"] == 3
    assert res.n_frames == 3 == len(res)
    np.testing.assert_allclose(res.times, [0.0, 0.025, 0.05], rtol=0, atol=1e-12)
    n = s["particles"]
    assert n > 0
    for i in range(3):
        f = res.frame(i)
        assert f["position"].shape == (n, 2)
        assert f["velocity"].shape == (n, 2)
        for key in ("density", "pressure", "kind", "id"):
            assert f[key].shape == (n,)
        assert f["position"].dtype == np.float64
        np.testing.assert_array_equal(f["id"], np.arange(n))
        assert np.count_nonzero(f["kind"] == 0) == s["fluid_particles"]
    # Water has started to fall and spread.
    assert not np.array_equal(res.frame(0)["position"], res.frame(-1)["position"])
    np.testing.assert_array_equal(res.frame_at(0.026)["position"], res.frame(1)["position"])
    series = res.series
    assert set(series) >= {"time", "step", "dt", "kinetic_energy", "max_density_error"}
    # Rows from t = 0, in order, every few steps (output.series_every).
    assert series["time"][0] == 0.0 and series["step"][0] == 0
    assert np.all(np.diff(series["time"]) > 0) and series["time"][-1] <= 0.05 + 1e-12
    assert np.all(np.diff(series["step"].astype(np.int64)) > 0)
    assert len(series["time"]) == len(series["kinetic_energy"]) > 1
    assert res.body is None
    assert "dx = 0.1" in res.case
    # A fresh Results reads the same folder.
    again = sph.Results(res.path)
    assert again.summary == s
    with pytest.raises(IndexError):
        res.frame(3)


def test_a_run_with_resolution_levels_reads_back(tmp_path):
    """Each frame of a variable-resolution run holds every particle's
    smoothing length and its mass, which vary with the level; the summary
    counts each level; interpolation, which takes one h, refuses it."""
    res = sph.run(CASES / "pulse_levels.toml", tmp_path / "out",
                  overrides={"time.end": 0.002, "output.frame_interval": 0.001}, threads=1)
    f = res.frame(-1)
    n = res.summary["particles"]
    assert f["smoothing_length"].shape == (n,)
    assert sum(res.summary["level_particles"]) == n
    fluid = f["kind"] == 0
    h, m = f["smoothing_length"][fluid], f["mass"][fluid]
    # Three levels: masses 1, 4 and 16 times the finest's.
    assert np.allclose(sorted(set(np.round(m / m.min()))), [1, 4, 16])
    assert h.min() == pytest.approx(0.013) and h.max() == pytest.approx(0.052)
    with pytest.raises(NotImplementedError, match="resolution.levels"):
        res.interpolate("pressure", [[1.0, 0.15]])


def test_xdmf_reads_back_with_meshio(short_run):
    # results.xdmf is XDMF 3: meshio's time-series reader (which refuses XDMF
    # 2) reads every frame's fields, and they are results.h5's.
    import meshio  # installed by scripts/env.sh
    res = short_run
    with meshio.xdmf.TimeSeriesReader(res.path / "results.xdmf") as r:
        points, cells = r.read_points_cells()
        assert r.num_steps == res.n_frames == 3
        np.testing.assert_array_equal(points, res.frame(0)["position"])
        assert cells[0].type == "vertex" and len(cells[0].data) == len(points)
        for k in range(r.num_steps):
            t, point_data, _ = r.read_data(k)
            f = res.frame(k)
            assert t == pytest.approx(res.times[k], abs=1e-12)
            assert set(point_data) == {"velocity", "density", "pressure", "mass", "kind", "id"}
            for key, values in point_data.items():
                np.testing.assert_array_equal(values, f[key])


def test_animate_writes_a_gif_of_every_frame(short_run, tmp_path):
    import shutil

    import sph.plot
    from PIL import Image  # matplotlib's own dependency

    gif = sph.plot.animate(short_run.path, tmp_path / "db.gif", fps=5)
    with Image.open(gif) as im:
        assert im.n_frames == short_run.n_frames == 3
    with pytest.raises(ValueError, match="gif or .mp4"):
        sph.plot.animate(short_run.path, tmp_path / "db.avi")
    if shutil.which("ffmpeg") is None:
        with pytest.raises(RuntimeError, match="ffmpeg"):
            sph.plot.animate(short_run.path, tmp_path / "db.mp4")
    else:
        assert sph.plot.animate(short_run.path, tmp_path / "db.mp4").stat().st_size > 0


def test_the_module_carries_the_sph_command(short_run, tmp_path):
    # `python -m sph` (and the console script `sph`, the same entry point) is
    # the Rust command compiled into the module: one build serves both.
    import importlib.metadata as md

    scripts = {e.name: e.value for e in md.entry_points(group="console_scripts")}
    assert scripts.get("sph") == "sph.cli:main"
    py = [sys.executable, "-m", "sph"]
    r = subprocess.run(py + ["check", str(DAM_BREAK)], capture_output=True, text=True)
    assert r.returncode == 0 and "particles   5000 fluid" in r.stdout, r.stderr
    r = subprocess.run(py + ["nonsense"], capture_output=True, text=True)
    assert r.returncode == 2 and "unrecognized subcommand" in r.stderr
    out = tmp_path / "cli_run"
    args = ["run", str(DAM_BREAK), "--out", str(out), "--threads", "1"]
    for k, v in SHORT.items():
        args += ["--set", f"{k}={v}"]
    r = subprocess.run(py + args, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    # It ends by saying where the outputs are and how to plot them.
    assert f"outputs in {out}: results.h5" in r.stderr and "sph.plot.pressure_field" in r.stderr
    np.testing.assert_array_equal(sph.Results(out).frame(-1)["position"], short_run.frame(-1)["position"])
    r = subprocess.run(py + args, capture_output=True, text=True)
    assert r.returncode == 1 and "--overwrite" in r.stderr


def test_cli_gives_bitwise_equal_positions(short_run, tmp_path):
    out = tmp_path / "cli"
    cmd = [str(cli_binary()), "run", str(DAM_BREAK), "--out", str(out), "--threads", "1"]
    for k, v in SHORT.items():
        cmd += ["--set", f"{k}={v}"]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    cli = sph.Results(out)
    assert cli.n_frames == short_run.n_frames
    np.testing.assert_array_equal(cli.times, short_run.times)
    for i in range(cli.n_frames):
        a, b = cli.frame(i), short_run.frame(i)
        assert a["position"].tobytes() == b["position"].tobytes(), f"frame {i}"
        assert a["density"].tobytes() == b["density"].tobytes(), f"frame {i}"


def test_overrides_as_list_match_dict(tmp_path):
    info_dict = sph.check(DAM_BREAK, SHORT)
    info_list = sph.check(DAM_BREAK, [f"{k}={v}" for k, v in SHORT.items()])
    assert info_dict == info_list


def test_check_reports_the_time_scheme_and_its_memory():
    plain = sph.check(DAM_BREAK, SHORT)
    verlet = sph.check(DAM_BREAK, {**SHORT, "time.scheme": "verlet"})
    assert plain["scheme"] == "symplectic"
    assert verlet["scheme"] == "verlet"
    # The Verlet scheme keeps v and rho one step back: 24 bytes per particle.
    assert verlet["memory_bytes"] - plain["memory_bytes"] == 24 * plain["particles"]


def test_existing_run_needs_overwrite(short_run):
    with pytest.raises(FileExistsError, match="overwrite=True"):
        sph.run(DAM_BREAK, short_run.path, overrides=SHORT)


def test_missing_case_file(tmp_path):
    missing = tmp_path / "no_such_case.toml"
    with pytest.raises((OSError, ValueError)) as e:
        sph.run(missing, tmp_path / "out")
    assert str(missing) in str(e.value)
    with pytest.raises(FileNotFoundError):
        sph.check(missing)
    assert not (tmp_path / "out").exists()


def test_unknown_override_key(tmp_path):
    with pytest.raises(ValueError, match="bogus_key"):
        sph.check(DAM_BREAK, {"time.bogus_key": 1.0})
    with pytest.raises(sph.CaseError, match="bogus_key"):
        sph.run(DAM_BREAK, tmp_path / "out", {"time.bogus_key": 1.0})


def test_bad_overrides():
    out_of_range = r"override water\.5\.x=\[0, 1\]: index 5 is out of range"
    with pytest.raises(sph.CaseError, match=out_of_range):
        sph.check(DAM_BREAK, {"water.5.x": [0, 1]})
    with pytest.raises(sph.CaseError, match="expected key=value"):
        sph.check(DAM_BREAK, ["time.end"])
    with pytest.raises(TypeError):
        sph.check(DAM_BREAK, "time.end=1")
    with pytest.raises(ValueError, match="threads"):
        sph.run(DAM_BREAK, "unused", threads=0)


def test_invalid_value_names_key():
    with pytest.raises(sph.CaseError, match="resolution.dx"):
        sph.check(DAM_BREAK, {"resolution.dx": -1.0})


def test_case_warnings(tmp_path):
    """A low speed of sound is valid but warned about, as by the CLI."""
    low_c0 = dict(SHORT, **{"fluid.c0_factor": 5.0, "time.end": 0.01})
    assert sph.check(DAM_BREAK, SHORT)["warnings"] == []
    info = sph.check(DAM_BREAK, low_c0)
    assert any("fluid.c0" in w for w in info["warnings"])
    with pytest.warns(UserWarning, match="fluid.c0"):
        res = sph.run(DAM_BREAK, tmp_path / "low_c0", low_c0, threads=1)
    assert res.summary["warnings"] == info["warnings"]


def test_check():
    info = sph.check(DAM_BREAK, {"resolution.dx": 0.1})
    assert info["fluid_particles"] > 0 and info["wall_particles"] > 0
    assert info["particles"] == info["fluid_particles"] + info["wall_particles"]
    assert info["c0"] > 0 and info["dt"] > 0 and info["h"] > 0
    assert "[resolution]" in info["case"]
    # Strings and lists go through as TOML strings and arrays.
    info2 = sph.check(
        DAM_BREAK,
        {
            "resolution.dx": 0.1,
            "physics.density_diffusion": "molteni",
            "physics.gravity": [0, -9.0],
        },
    )
    assert 'density_diffusion = "molteni"' in info2["case"]
    assert info2["c0"] < info["c0"]


def test_interrupt_stops_run_and_gil_is_released(tmp_path):
    """Ctrl-C (SIGINT) during a run raises KeyboardInterrupt soon after, leaves a
    readable file and summary.json with status "interrupted"; meanwhile other
    Python threads run (the GIL is released)."""
    out = tmp_path / "long"
    ticks = []
    stop_ticking = threading.Event()

    def tick():
        while not stop_ticking.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.01)

    # A shell starts background jobs with SIGINT ignored, and Python then installs
    # no handler: put Python's own in place for the test.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    ticker = threading.Thread(target=tick)
    timer = threading.Timer(1.0, os.kill, (os.getpid(), signal.SIGINT))
    ticker.start()
    started = time.monotonic()
    timer.start()
    try:
        # About 30 s of work on two cores (so a missed interrupt fails the test
        # rather than hanging it); the interrupt comes after 1 s.
        with pytest.raises(KeyboardInterrupt):
            sph.run(DAM_BREAK, out, overrides={"resolution.dx": 0.02, "time.end": 0.6})
    finally:
        timer.cancel()
        stop_ticking.set()
        ticker.join()
        signal.signal(signal.SIGINT, previous)
    assert time.monotonic() - started < 10
    assert len([t for t in ticks if t > started + 0.2]) > 10
    res = sph.Results(out)
    assert res.summary["status"] == "interrupted"
    assert res.n_frames >= 1
    assert res.frame(-1)["position"].shape == (res.summary["particles"], 2)


def test_wedge_references_match_the_reference_sheet():
    # shared/reference/wedge.md: kappa^2 = 7.40 and linear Wagner F/(rho V^3 t) = 23.26 at 30 deg;
    # keel Cp = 2 kappa (linear Wagner), 2 kappa - 1 (MLM).
    ref = sph.wedge_reference(30.0)
    assert abs(ref["cp_max_jet_root"] - 7.40) < 0.005
    assert abs(ref["force_wagner"] - 23.26) < 0.01
    assert ref["similarity_peak"] == (0.4243, 6.93)
    k = ref["kappa"]
    assert abs(sph.wedge_cp("wagner", 30.0, -1.0) - 2 * k) < 1e-9
    assert abs(sph.wedge_cp("mlm", 30.0, -1.0) - (2 * k - 1)) < 1e-9
    assert np.isnan(sph.wedge_cp("mlm", 30.0, 0.9))
    with pytest.raises(ValueError, match="model"):
        sph.wedge_cp("nope", 30.0, 0.0)


def test_short_wedge_run_writes_cp_and_body(tmp_path):
    # A coarse, short wedge entry from Python: cp.csv in similarity coordinates and
    # body.csv exist, Cp lies on the face (-1 <= z/(V t)), and /body holds the probes.
    res = sph.run(
        CASES / "wedge.toml",
        tmp_path / "w",
        overrides={"resolution.dx": 0.01, "sea.width": 0.8, "sea.depth": 0.4, "time.end": 0.003},
        overwrite=True,
    )
    cp = sph.read_cp(tmp_path / "w")
    assert cp.shape[1] == 3 and len(cp) > 0
    assert (cp[:, 1] >= -1.0 - 1e-9).all()
    body = res.body
    assert body["probe_pressure"].shape[1] == len(body["probe_ds"])
    import csv

    rows = list(csv.reader(open(tmp_path / "w" / "body.csv")))
    assert rows[0] == ["t", "x", "y", "vx", "vy", "fx", "fy", "fx_probe", "fy_probe",
                       "theta", "omega", "moment"]


def test_gauges_read_back_and_plot(tmp_path):
    # Gauges on the face of a coarse, short wedge entry: Results.gauges gives
    # gauges.csv (a row per body.csv row, a column per gauge), a gauge below the
    # water line reads a positive pressure by the end and one above it none,
    # and sph.plot.gauges draws them.
    import sph.plot

    res = sph.run(
        CASES / "wedge.toml",
        tmp_path / "w",
        overrides={"resolution.dx": 0.01, "sea.width": 0.8, "sea.depth": 0.4, "time.end": 0.003,
                   "body.gauges": [0.01, 0.2]},
        overwrite=True,
    )
    g = res.gauges
    assert list(g) == ["t", "g0", "g1"]
    assert len(g["t"]) == len(res.motion["t"])
    # At 3 ms the keel is 15 mm down: 10 mm along the face is under water
    # (5 mm up), 0.2 m is 0.1 m up, dry.
    assert g["g0"][-1] > 0.0 and g["g1"][-1] == 0.0
    png = sph.plot.gauges(tmp_path / "w", tmp_path / "g.png")
    assert png.exists() and png.stat().st_size > 1000


def test_free_body_motion_reads_back_and_falls_as_g_t2_over_2(tmp_path):
    # A floating-wedge case with the body lifted clear of the water: Results.motion
    # gives body.csv as arrays, and the keel falls as g t^2 / 2 (exact for the
    # integrator: 1e-9 m).
    res = sph.run(CASES / "wedge_float.toml", tmp_path / "f",
                  overrides={"resolution.dx": 0.02, "time.end": 0.05, "body.keel": [0.8, 0.7]})
    m = res.motion
    assert set(m) >= {"t", "y", "vy", "fy", "theta", "omega", "moment"}
    assert len(m["t"]) > 5
    np.testing.assert_allclose(m["y"], 0.7 - 0.5 * 9.81 * m["t"] ** 2, atol=1e-9)
    np.testing.assert_allclose(m["vy"], -9.81 * m["t"], atol=1e-9)
    assert (m["fy"] == 0).all()


def test_drop_reference_is_consistent():
    # The digitised drop test: the 2D velocity from the measured force ends
    # 0.1 to 0.3 m/s below the rig's measured velocity at 25 ms (wedge.md).
    z = sph.zhao1996_drop()
    assert z["mass"] == 241.0 and z["v"][0] == 6.15
    assert len(z["t_v"]) == len(z["v"]) == len(z["v_2d"])
    assert 0.1 < z["v"][-1] - z["v_2d"][-1] < 0.3
    assert abs(z["f"].max() - 25750.0) < 1e-6


def test_linear_interpolation_is_exact_away_from_boundaries():
    dx = 0.02
    xs = (np.arange(40) + 0.5) * dx
    xx, yy = np.meshgrid(xs, xs)
    pos = np.column_stack([xx.ravel(), yy.ravel()])
    field = 2.0 + 3.0 * pos[:, 0] - 4.0 * pos[:, 1]
    vol = np.full(len(pos), dx * dx)
    pts = np.array([[0.3, 0.41], [0.5, 0.5], [0.613, 0.277]])
    exact = 2.0 + 3.0 * pts[:, 0] - 4.0 * pts[:, 1]
    v, fill = sph._core.interpolate(pos, vol, field, pts, 1.3 * dx, "wendland", "linear")
    assert np.allclose(v, exact, atol=1e-9)
    assert np.allclose(fill, 1.0, atol=0.05)
    # Shepard is zeroth order: close, not exact, for a linear field.
    s, _ = sph._core.interpolate(pos, vol, field, pts, 1.3 * dx, "wendland", "shepard")
    assert np.allclose(s, exact, atol=1e-2)
    with pytest.raises(ValueError, match="method"):
        sph._core.interpolate(pos, vol, field, pts, 1.3 * dx, "wendland", "cubic")


def test_hydrostatic_pressure_interpolates_within_one_percent(tmp_path):
    # The first frame of the hydrostatic tank holds p = rho g (H - y): interpolated on
    # a grid inside the water (away from walls and surface) within 1 % of rho g H.
    res = sph.run(CASES / "hydrostatic.toml", tmp_path / "hs",
                  overrides={"resolution.dx": 0.025, "time.end": 0.01}, overwrite=True)
    x = np.linspace(0.2, 0.8, 7)
    y = np.linspace(0.1, 0.4, 7)
    p = res.grid("pressure", x, y, frame=0)
    ref = 1000 * 9.81 * (0.5 - y)[:, None]
    assert np.abs(p - ref).max() < 0.01 * 1000 * 9.81 * 0.5
    fs = res.free_surface(frame=0)
    f = res.frame(0)
    top = (f["kind"] == 0) & (f["position"][:, 1] > 0.48)
    deep = (f["kind"] == 0) & (f["position"][:, 1] < 0.4) & (np.abs(f["position"][:, 0] - 0.5) < 0.3)
    assert fs[top].all() and not fs[deep].any()


def test_cp_from_results_matches_cp_csv(tmp_path):
    res = sph.run(CASES / "wedge.toml", tmp_path / "w",
                  overrides={"resolution.dx": 0.01, "sea.width": 0.8, "sea.depth": 0.4, "time.end": 0.004},
                  overwrite=True)
    mine = res.cp()
    csv = sph.read_cp(tmp_path / "w")
    assert mine.shape == csv.shape and len(csv) > 0
    assert np.allclose(mine, csv, rtol=1e-5, atol=1e-6)
    # The probe force integrated from /body equals body.csv's at the same instants
    # (the symmetric half model reports twice the half's vertical force).
    fp = res.probe_forces()
    body = np.loadtxt(tmp_path / "w" / "body.csv", delimiter=",", skiprows=1)
    last_t = res.body["time"][-1]
    row = body[np.argmin(np.abs(body[:, 0] - last_t))]
    assert abs(row[0] - last_t) < 1e-12
    assert abs(2 * fp[-1, 1] - row[8]) < 1e-6 * max(1.0, abs(row[8]))


def test_resume_needs_a_checkpoint(short_run, tmp_path):
    # A finished run keeps no checkpoint, so resume=True is refused with the reason.
    out = tmp_path / "r"
    sph.run(DAM_BREAK, out, overrides=SHORT)
    assert not (out / "checkpoint.h5").exists()
    with pytest.raises(RuntimeError, match="no checkpoint.h5"):
        sph.run(DAM_BREAK, out, overrides=SHORT, resume=True)


def test_sweep_records_errors_failures_and_resumes(tmp_path):
    # Two dam-break runs, one stable and one past the stable time step: the CSV
    # holds both (the failed one with its diagnosis), the chart and the map are
    # drawn, and a second call redoes nothing.
    import csv

    from sph import sweep

    args = [str(DAM_BREAK), "--out", str(tmp_path / "sw"), "--set", "resolution.dx=0.1",
            "--set", "time.end=0.2", "--set", "time.cfl_force=2",
            "--grid", "time.cfl=0.25,2", "--grid", "resolution.h_over_dx=1.3",
            "--map", "time.cfl", "resolution.h_over_dx"]
    assert sweep.main(args) == 0
    rows = list(csv.DictReader(open(tmp_path / "sw" / "sweep.csv")))
    assert [r["status"] for r in rows] == ["completed", "unstable"]
    assert float(rows[0]["front_err"]) < 0.2
    assert "density" in rows[1]["message"] and float(rows[0]["peak_mb"]) > 0
    assert int(rows[0]["particle_steps"]) > 0
    for png in ("pareto.png", "stability.png"):
        assert (tmp_path / "sw" / png).stat().st_size > 1000
    stamp = (tmp_path / "sw" / "cfl-0.25_h_over_dx-1.3" / "results.h5").stat().st_mtime
    assert sweep.main(args) == 0
    assert (tmp_path / "sw" / "cfl-0.25_h_over_dx-1.3" / "results.h5").stat().st_mtime == stamp



def test_sweep_on_a_dask_cluster_gives_the_serial_table(tmp_path):
    # The same four dam-break points (two stable, two past the stable step) run
    # one after another and on a 2-worker Dask LocalCluster: the two sweep.csv
    # hold the same rows in the same (grid) order, errors and diagnoses to the
    # last digit; only the wall time differs, and the peak memory within 10 %.
    # A second call on the cluster redoes nothing.
    # scripts/test.sh installs Dask distributed from PyPI.
    import csv

    from sph import sweep

    args = [str(DAM_BREAK), "--set", "resolution.dx=0.1", "--set", "time.end=0.2",
            "--set", "time.cfl_force=2", "--grid", "time.cfl=0.25,2",
            "--grid", "resolution.h_over_dx=1.3,1.5", "--threads", "1"]
    assert sweep.main(args + ["--out", str(tmp_path / "serial")]) == 0
    assert sweep.main(args + ["--out", str(tmp_path / "dask"), "--workers", "2"]) == 0
    serial = list(csv.DictReader(open(tmp_path / "serial" / "sweep.csv")))
    dask = list(csv.DictReader(open(tmp_path / "dask" / "sweep.csv")))
    assert [r["status"] for r in dask] == ["completed", "completed", "unstable", "unstable"]
    assert [r["label"] for r in dask] == [r["label"] for r in serial]
    for a, b in zip(serial, dask):
        assert a.keys() == b.keys()
        for k in a:
            if k == "peak_mb":
                assert abs(float(b[k]) / float(a[k]) - 1) < 0.1, (a["label"], a[k], b[k])
            elif k != "wall_s":
                assert a[k] == b[k], (a["label"], k, a[k], b[k])
    assert float(dask[0]["front_err"]) < 0.2 and "density" in dask[2]["message"]
    stamp = (tmp_path / "dask" / "cfl-0.25_h_over_dx-1.3" / "results.h5").stat().st_mtime
    assert sweep.main(args + ["--out", str(tmp_path / "dask"), "--workers", "2"]) == 0
    assert (tmp_path / "dask" / "cfl-0.25_h_over_dx-1.3" / "results.h5").stat().st_mtime == stamp

def test_frames_of_a_killed_run_read_back_and_resume(tmp_path):
    # SIGKILL a CLI run once it has written a checkpoint and a few frames: every
    # frame on disk reads back through h5py and Results, and resume=True finishes
    # the run with the frames an uninterrupted run writes.
    over = {"resolution.dx": 0.02, "time.end": 0.15, "output.frame_interval": 0.02}
    out = tmp_path / "killed"
    cmd = [str(cli_binary()), "run", str(DAM_BREAK), "--out", str(out), "--checkpoint-every", "40"]
    for k, v in over.items():
        cmd += ["--set", f"{k}={v}"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    start = time.time()
    while True:
        assert proc.poll() is None, "the run ended before it was killed"
        assert time.time() - start < 120, "no checkpoint after 120 s"
        xdmf = out / "results.xdmf"
        if (out / "checkpoint.h5").exists() and xdmf.exists() and xdmf.read_text().count("<Time ") >= 4:
            break
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    import h5py

    with h5py.File(out / "results.h5", "r") as f:
        names = sorted(f["frames"])
        assert len(names) >= 4
        for n in names:
            assert np.isfinite(f["frames"][n]["position"][()]).all()
    res = sph.Results(out)
    for i in range(res.n_frames):
        assert np.isfinite(res.frame(i)["density"]).all()
    resumed = sph.run(DAM_BREAK, out, overrides=over, resume=True)
    assert resumed.summary["status"] == "completed" and resumed.summary["resumed_from_step"] > 0
    whole = sph.run(DAM_BREAK, tmp_path / "whole", overrides=over)
    assert resumed.n_frames == whole.n_frames
    for i in range(whole.n_frames):
        assert resumed.frame(i)["position"].tobytes() == whole.frame(i)["position"].tobytes(), f"frame {i}"


def test_two_phase_wedge_cavity_frames_and_cavity_history(tmp_path):
    """A coarse two-phase cavity run (dx = 1 cm): the check reports the air,
    frames mark it kind 3, the cavity is found to close (the detection itself is
    sph_core::postprocess::cavity, tested in tests/two_phase.rs), and the
    water-only pressure plot is drawn."""
    import sph.cavity
    import sph.plot

    case = CASES / "wedge_cavity.toml"
    over = {"resolution.dx": 0.01, "time.end": 0.26, "output.frame_interval": 0.02}
    info = sph.check(case, over)
    assert info["air_particles"] > 0 and info["air_c0"] == pytest.approx(info["c0"])
    single = sph.check(case, {**over, "air.enabled": False})
    assert single["air_particles"] == 0 and single["air_c0"] is None
    res = sph.run(case, tmp_path / "cav", overrides=over)
    assert res.summary["air_particles"] == info["air_particles"]
    kinds = set(np.unique(res.frame(0)["kind"]))
    assert kinds == {0, 1, 2, 3}
    hist = sph.cavity.cavity_history(tmp_path / "cav")
    t_c, y_c = sph.cavity.closure(hist)
    assert 0.1 < t_c < 0.26 and y_c < 0.8
    png = sph.plot.pressure_field(tmp_path / "cav", tmp_path / "cav.png", window=0.2)
    assert png.stat().st_size > 10_000
    both = sph.plot.pressure_field(tmp_path / "cav", tmp_path / "cav_air.png", window=0.2, phases="both")
    assert both.stat().st_size > png.stat().st_size  # the air's particles are drawn too
    with pytest.raises(ValueError, match="phases"):
        sph.plot.pressure_field(tmp_path / "cav", tmp_path / "x.png", phases="air")


def test_results_show_an_html_summary_in_jupyter(short_run):
    html = short_run._repr_html_()
    s = short_run.summary
    assert html.startswith("<table>") and html.endswith("</table>")
    assert "completed" in html and f"{s['particles']:,}" in html
    assert f"commit {sph.__commit__}" in html and "results.h5 (" in html
    assert "<script" not in html


def test_version_names_the_commit():
    out = subprocess.run([sys.executable, "-m", "sph", "--version"], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == f"sph {sph.__version__} (commit {sph.__commit__})"
    head = subprocess.run(["git", "rev-parse", "--short=10", "HEAD"], cwd=ROOT,
                          capture_output=True, text=True)
    if head.returncode == 0:  # a git checkout: the build is of its HEAD
        assert sph.__commit__ == head.stdout.strip()
    else:
        assert sph.__commit__ == "unknown"


def test_a_cylinder_reads_back_along_its_arc_and_plots(tmp_path):
    # Issue 30: a coarse, short cylinder entry (cases/cylinder.toml at R/10):
    # cs.csv (t, s_over_r, cs) with the penetration V t / R, Cp along the arc
    # length from the keel (sorted, within half the perimeter, the wetted
    # probes at the bottom), the section placed at the keel, and the figures.
    import sph.plot

    out = tmp_path / "c"
    res = sph.run(CASES / "cylinder.toml", out,
                  overrides={"resolution.dx": 0.0055, "time.end": 0.003}, overwrite=True)
    r, v = 0.055, 2.955
    cs = np.loadtxt(out / "cs.csv", delimiter=",", skiprows=1, ndmin=2)
    assert open(out / "cs.csv").readline().strip() == "t,s_over_r,cs"
    assert np.allclose(cs[:, 1], v * cs[:, 0] / r, rtol=1e-5)
    assert (cs[cs[:, 1] > 0.05, 2] > 0).all()
    c = res.cp_along(-1)
    assert (np.diff(c["s"]) > 0).all() and np.abs(c["s"]).max() <= np.pi * r + 1e-9
    wet = c["s"][c["valid"]]
    assert len(wet) > 0 and np.abs(wet).max() < 0.5 * np.pi * r  # only the bottom is wet
    assert c["cp"][c["valid"] & (np.abs(c["s"]) < 0.01)].min() > 0
    poly = res.body_section(-1)
    keel = res.body["keel"][-1]
    assert np.allclose(np.linalg.norm(poly - (keel + [0, r]), axis=1), r)
    assert abs(sph.half_width(res.case_dict()["body"]) - r) < 1e-12
    for name, fig in [("outline.png", sph.plot.body_outline), ("cp_arc.png", sph.plot.cp_arc),
                      ("cs.png", sph.plot.slamming_coefficient)]:
        assert fig(out, out / name).stat().st_size > 1000, name


def test_sealed_cavities_are_written_and_read(tmp_path):
    # The air cylinder of cases/gas_cylinder.toml, sealed from the start:
    # cavities.csv has one cavity every series row, at the atmosphere's
    # pressure to within the start's acoustic ringing; the soft law writes none.
    small = {"resolution.dx": 0.005, "time.end": 0.002}
    out = tmp_path / "adiabatic"
    sph.run(CASES / "gas_cylinder.toml", out, overrides=small)
    c = sph.Results(out).cavities
    assert c is not None and len(c["t"]) > 5
    assert (c["sealed"] == 1).all()
    assert (c["particles"] == c["particles"][0]).all() and c["particles"][0] > 21
    assert np.all(np.abs(c["pressure"]) < 100.0), c["pressure"]
    assert np.allclose(c["x"], 0.1, atol=1e-3) and np.allclose(c["y"], 0.1, atol=1e-3)
    soft = tmp_path / "soft"
    sph.run(CASES / "gas_cylinder.toml", soft, overrides={**small, "air.cavities": "soft"})
    assert sph.Results(soft).cavities is None
