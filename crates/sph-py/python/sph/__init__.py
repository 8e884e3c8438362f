"""sph: run 2D weakly-compressible SPH cases and read their results.

The solver is the Rust crate sph-core; this package is a thin layer over it:

>>> import sph
>>> res = sph.run("cases/dam_break.toml", "out/dam_break",
...               overrides={"resolution.dx": 0.05}, overwrite=True)
>>> res.n_frames, res.summary["status"]
>>> f = res.frame_at(0.3)          # dict of numpy arrays
>>> f["position"].shape            # (n, 2)

A run writes ``results.h5`` (frames and time series), ``results.xdmf`` (for
ParaView) and ``summary.json`` into its output folder; :class:`Results` reads
them back with h5py.
"""

from __future__ import annotations

import json
import os
import warnings
from pathlib import Path
from typing import Any, Dict, Mapping, Optional, Sequence, Union

import h5py
import numpy as np

from . import _core
from ._core import CaseError, check, version, wedge_cp, wedge_reference, zhao1996_drop

__all__ = [
    "run",
    "check",
    "version",
    "Results",
    "CaseError",
    "wedge_cp",
    "wedge_reference",
    "zhao1996_drop",
    "read_cp",
    "section",
    "half_width",
    "__version__",
    "__commit__",
]

__version__: str = _core.__version__
#: The git commit the module was built from ("unknown" outside a checkout).
__commit__: str = _core.__commit__


def __dir__():
    """The package's API (``__all__``) and its modules, not the names its code
    imports (numpy, h5py, typing ...): what ``dir(sph)`` and tab completion show."""
    return sorted(__all__ + ["FRAME_FIELDS", "cavity", "cli", "plot", "sweep"])

PathLike = Union[str, "os.PathLike[str]"]
Overrides = Union[Mapping[str, Any], Sequence[str], None]

#: The particle arrays of a frame, as stored in results.h5.
FRAME_FIELDS = ("position", "velocity", "density", "pressure", "kind", "mass", "id")


def run(
    case_path: PathLike,
    out: PathLike,
    overrides: Overrides = None,
    threads: Optional[int] = None,
    overwrite: bool = False,
    resume: bool = False,
    checkpoint_steps: Optional[int] = None,
) -> "Results":
    """Run a case file and return its :class:`Results`.

    Parameters
    ----------
    case_path:
        The case file (TOML).
    out:
        The output folder; created if needed. It must not already hold a run
        unless ``overwrite`` is true.
    overrides:
        Case keys to change, as a dict ``{"resolution.dx": 0.01}`` (values are
        bools, numbers, strings or lists) or as a list of ``"key=value"`` strings
        like the command line's ``--set``.
    threads:
        Worker threads; default all cores.
    overwrite:
        Replace a run already in ``out``.
    resume:
        Continue the interrupted run in ``out`` from its checkpoint
        (``checkpoint.h5``; same case and overrides), bit-identical to an
        uninterrupted run.
    checkpoint_steps:
        Write a checkpoint every this many steps; one is also written every
        300 s of wall time and when the run is interrupted.

    Settings that are valid but likely to spoil the result (see ``check()``'s
    ``"warnings"``) are issued as UserWarnings before the run starts.

    The GIL is released while the case runs. Ctrl-C stops the run after the
    current step, keeping what was written, and raises KeyboardInterrupt.
    A run that went unstable returns normally (``summary["status"] ==
    "unstable"``, with the reason in ``summary["message"]``) and warns.

    Raises :class:`CaseError` (a ValueError) for a bad case or override,
    OSError for files that cannot be read or written, RuntimeError otherwise.
    """
    summary = _core.run(
        os.fspath(case_path), os.fspath(out), overrides, threads, overwrite, resume, checkpoint_steps
    )
    if summary.get("status") == "unstable":
        warnings.warn(
            f"the run went unstable: {summary.get('message', '')}",
            RuntimeWarning,
            stacklevel=2,
        )
    return Results(out, summary=summary)


class Results:
    """The output folder of a run: ``results.h5`` read with h5py, plus ``summary.json``.

    The file is opened for each access and closed again, so a Results object
    never keeps the run's file locked (a later run may overwrite it) and sees
    frames that a run still in progress adds.
    """

    def __init__(self, out_dir: PathLike, summary: Optional[Dict[str, Any]] = None):
        """Open the run in ``out_dir`` (which must hold ``results.h5``).

        ``summary`` is used instead of reading ``summary.json`` when given.
        """
        self.path = Path(out_dir)
        self.h5_path = self.path / "results.h5"
        if not self.h5_path.is_file():
            raise FileNotFoundError(
                f"{self.h5_path}: no results.h5 (is {self.path} the output folder of a run?)"
            )
        self._summary = summary
        with self._open():
            pass  # fail now, not at first use, if it is not an HDF5 file

    def _open(self) -> h5py.File:
        """Open results.h5 read-only (a context manager)."""
        return h5py.File(self.h5_path, "r")

    def __repr__(self) -> str:
        """A short description: folder and number of frames."""
        return f"Results({str(self.path)!r}, n_frames={self.n_frames})"

    def _repr_html_(self) -> str:
        """The run at a glance, for Jupyter: the scene, status, size, cost,
        build, warnings and the files in the folder, as an HTML table."""
        import html

        def cell(v: Any) -> str:
            return html.escape(str(v))

        s = self.summary or {}
        a = self.attrs
        try:
            scene = self.case_dict().get("scene", {})
        except Exception:  # an unreadable case text still shows the rest
            scene = {}
        rows = []

        def row(name: str, value: Any) -> None:
            rows.append(f"<tr><th style='text-align:left'>{cell(name)}</th><td style='text-align:left'>{cell(value)}</td></tr>")

        row("folder", self.path)
        if scene.get("name"):
            row("scene", scene["name"])
        if scene.get("description"):
            row("validates", scene["description"])
        if s:
            status = s.get("status", "?")
            row("status", f"{status}: {s['message']}" if s.get("message") else status)
            row("steps", f"{s.get('steps', 0):,} to t = {s.get('time', 0.0):.4g} s")
            kinds = [(k, s.get(f"{k}_particles", 0)) for k in ("fluid", "air", "wall", "body")]
            row("particles", f"{s.get('particles', 0):,} (" + ", ".join(f"{k} {n:,}" for k, n in kinds if n) + ")")
            row("wall time", f"{s.get('wall_seconds', 0.0):.1f} s on {s.get('threads', '?')} threads "
                f"({s.get('particle_steps_per_second', 0.0):.3g} particle-steps/s)")
        else:
            row("status", "no summary.json (still running, or killed)")
        row("frames", self.n_frames)
        row("resolution", f"dx = {a.get('dx', float('nan')):.4g} m, h = {a.get('h', float('nan')):.4g} m, "
            f"c0 = {a.get('c0', float('nan')):.4g} m/s")
        row("solver", f"{a.get('version', '?')} (commit {a.get('commit', 'unknown')})")
        for w in s.get("warnings", []):
            row("warning", w)
        files = sorted(p for p in self.path.iterdir() if p.is_file() and not p.name.startswith("."))
        row("files", ", ".join(f"{p.name} ({p.stat().st_size / 1e6:.3g} MB)" for p in files))
        return "<table>" + "".join(rows) + "</table>"

    def __len__(self) -> int:
        """The number of frames."""
        return self.n_frames

    @property
    def n_frames(self) -> int:
        """The number of particle frames in the file."""
        with self._open() as f:
            return len(f["frames"])

    def _frame_names(self, f: h5py.File) -> list:
        """The frame groups' names in time order."""
        return sorted(f["frames"].keys())

    @property
    def times(self) -> np.ndarray:
        """The simulated time of each frame (s), as a float64 array."""
        with self._open() as f:
            frames = f["frames"]
            return np.array(
                [frames[name].attrs["time"] for name in self._frame_names(f)],
                dtype=np.float64,
            )

    @property
    def steps(self) -> np.ndarray:
        """The step number of each frame, as a uint64 array."""
        with self._open() as f:
            frames = f["frames"]
            return np.array(
                [frames[name].attrs["step"] for name in self._frame_names(f)],
                dtype=np.uint64,
            )

    def frame(self, i: int) -> Dict[str, np.ndarray]:
        """Frame ``i`` (negative counts from the end) as a dict of numpy arrays.

        Keys: ``position`` (n, 2), ``velocity`` (n, 2), ``density`` (n),
        ``pressure`` (n), ``kind`` (n, uint8: 0 fluid, 1 wall, 2 body, 3 air),
        ``mass`` (n) and ``id`` (n, uint32), and in a run with resolution
        levels ``smoothing_length`` (n): each particle's h. Particles are
        ordered by id.
        """
        with self._open() as f:
            names = self._frame_names(f)
            n = len(names)
            if not -n <= i < n:
                raise IndexError(f"frame {i} out of range ({n} frames)")
            g = f["frames"][names[i]]
            d = {name: g[name][()] for name in FRAME_FIELDS}
            if "smoothing_length" in g:
                d["smoothing_length"] = g["smoothing_length"][()]
            return d

    def frame_at(self, t: float) -> Dict[str, np.ndarray]:
        """The frame nearest to simulated time ``t`` (s); see :meth:`frame`."""
        times = self.times
        if len(times) == 0:
            raise IndexError("the run has no frames")
        return self.frame(int(np.argmin(np.abs(times - t))))

    @property
    def series(self) -> Dict[str, np.ndarray]:
        """The global time series (/series): ``time``, ``step``, ``dt``,
        ``kinetic_energy`` and ``max_density_error``, one entry per row."""
        with self._open() as f:
            return {name: ds[()] for name, ds in f["series"].items()}

    @property
    def body(self) -> Optional[Dict[str, np.ndarray]]:
        """The rigid body's output (/body: probe geometry, and per frame the time,
        keel position, force and probe pressures) as numpy arrays; None when the
        case has no body."""
        with self._open() as f:
            if "body" not in f:
                return None
            g = f["body"]
            return {
                name: ds[()] for name, ds in g.items() if isinstance(ds, h5py.Dataset)
            }

    @property
    def case(self) -> str:
        """The resolved case (TOML, every default filled in) the run used."""
        with self._open() as f:
            value = f.attrs["case"]
        return value.decode() if isinstance(value, bytes) else str(value)

    @property
    def attrs(self) -> Dict[str, Any]:
        """The file's root attributes (program, version, case, dx, h, c0, rho0, ...)."""
        with self._open() as f:
            return {
                k: (v.decode() if isinstance(v, bytes) else v)
                for k, v in f.attrs.items()
            }

    def case_dict(self) -> Dict[str, Any]:
        """The resolved case, parsed."""
        try:
            import tomllib
        except ImportError:  # Python < 3.11
            import tomli as tomllib
        return tomllib.loads(self.case)

    def _kernel(self):
        c = self.case_dict()
        if c.get("resolution", {}).get("levels", 1) > 1:
            raise NotImplementedError(
                "resolution.levels > 1: interpolating frames whose smoothing length varies "
                "per particle is not supported yet (read frame()['smoothing_length'])"
            )
        return float(self.attrs["h"]), c.get("physics", {}).get("kernel", "wendland")

    def interpolate(self, field: str, points, frame: int = -1, method: str = "shepard"):
        """Kernel interpolation (in Rust) of a fluid field of one frame at points
        (m, 2): `method` "shepard" or "linear" (first order, exact for linear
        fields). Returns (values, filling); filling is 1 inside the fluid."""
        i = frame if frame >= 0 else self.n_frames + frame
        f = self.frame(i)
        fl = f["kind"] == 0
        h, kernel = self._kernel()
        vol = f["mass"][fl] / f["density"][fl]
        return _core.interpolate(
            np.ascontiguousarray(f["position"][fl]), vol, np.ascontiguousarray(f[field][fl], dtype=float),
            np.ascontiguousarray(points, dtype=float), h, kernel, method,
        )

    def grid(self, field: str, x, y, frame: int = -1, method: str = "shepard"):
        """A fluid field of one frame on the regular grid x (nx,) by y (ny,):
        an (ny, nx) array, NaN where no fluid is in reach."""
        xx, yy = np.meshgrid(np.asarray(x, float), np.asarray(y, float))
        pts = np.column_stack([xx.ravel(), yy.ravel()])
        v, _ = self.interpolate(field, pts, frame, method)
        return v.reshape(xx.shape)

    def free_surface(self, frame: int = -1, threshold: float = 1.5) -> np.ndarray:
        """Boolean mask over the frame's particles: fluid particles on a free
        surface (divergence of position below `threshold`; walls and bodies fill
        the kernel support like fluid, so a wetted wall is not a surface)."""
        i = frame if frame >= 0 else self.n_frames + frame
        f = self.frame(i)
        h, kernel = self._kernel()
        fs = _core.free_surface(np.ascontiguousarray(f["position"]), f["mass"] / f["density"], h, kernel, threshold)
        return fs & (f["kind"] == 0)

    def cp(self) -> np.ndarray:
        """Cp samples (t, z/(V t), Cp) of a constant-speed wedge entry, computed (in
        Rust, as the solver does for cp.csv) from the probe pressures in /body."""
        b = self.body
        if b is None:
            raise ValueError("the run has no body")
        c = self.case_dict()
        body = c["body"]
        speed = float(-body["velocity"][1] if "velocity" in body else body["speed"])
        y_free = max(w["y"][1] for w in c["water"])
        t_contact = (float(c["body"]["keel"][1]) - y_free) / speed
        rho0 = float(self.attrs["rho0"])
        sy = np.ascontiguousarray(b["probe_surface"][:, 1])
        face = np.ascontiguousarray(b["probe_face"], dtype=np.uint32)
        rows = [
            _core.wedge_cp_rows(float(t), float(k[1]), sy, face, np.ascontiguousarray(p), np.ascontiguousarray(v),
                                y_free, speed, t_contact, rho0)
            for t, k, p, v in zip(b["time"], b["keel"], b["probe_pressure"], b["probe_valid"])
        ]
        return np.vstack(rows) if rows else np.zeros((0, 3))

    def cp_along(self, sample: int = -1, speed: Optional[float] = None) -> Dict[str, np.ndarray]:
        """Cp along the body's surface at one probe sample, for any shape:
        ``s`` (m, the distance along the surface from the keel, positive
        counter-clockwise: up the right half), ``cp`` = p / (rho0 V^2 / 2),
        ``valid`` (False where the surface is dry) and the sample's ``t``,
        sorted by s. V is ``speed``, by default the case's entry speed
        (``body.speed``, or the downward part of ``body.velocity``)."""
        b = self.body
        if b is None:
            raise ValueError("the run has no body")
        if "probe_s" not in b:
            raise ValueError("this run's /body has no probe_s (written since issue 30)")
        body = self.case_dict()["body"]
        if speed is None:
            speed = -body["velocity"][1] if "velocity" in body else body.get("speed", 0.0)
        v = float(speed)
        if v <= 0.0:
            raise ValueError("give speed: the case's body.speed is not positive")
        q = 0.5 * float(self.attrs["rho0"]) * v * v
        order = np.argsort(b["probe_s"])
        return {
            "t": float(b["time"][sample]),
            "s": b["probe_s"][order],
            "cp": b["probe_pressure"][sample][order] / q,
            "valid": b["probe_valid"][sample][order].astype(bool),
        }

    def body_section(self, sample: int = -1) -> np.ndarray:
        """The body's section as drawn at one probe sample: a closed polygon
        (n, 2) in metres (a circle as 180 points), placed at the sample's keel
        and rotated by body.csv's theta at that time."""
        b = self.body
        if b is None:
            raise ValueError("the run has no body")
        poly = section(self.case_dict()["body"])
        t = float(b["time"][sample])
        theta = 0.0
        m = self.motion
        if m is not None and "theta" in m and len(m["t"]):
            theta = float(np.interp(t, m["t"], m["theta"]))
        c, s = np.cos(theta), np.sin(theta)
        rot = poly @ np.array([[c, s], [-s, c]])
        return rot + b["keel"][sample]

    @property
    def motion(self) -> Optional[Dict[str, np.ndarray]]:
        """The body's motion and load from body.csv, every series row: ``t``,
        keel ``x``, ``y``, centre-of-mass velocity ``vx``, ``vy``, water force
        ``fx``, ``fy`` (pair sums, N/m), ``fx_probe``, ``fy_probe``, rotation
        ``theta`` (rad), ``omega`` (rad/s) and the water's ``moment`` about the
        centre of mass (N m/m); None when the case has no body."""
        p = self.path / "body.csv"
        if not p.exists():
            return None
        d = np.genfromtxt(p, delimiter=",", names=True, ndmin=1)
        return {name: np.atleast_1d(d[name]) for name in d.dtype.names}

    @property
    def gauges(self) -> Optional[Dict[str, np.ndarray]]:
        """The body's pressure gauges from gauges.csv, every series row: ``t``
        and ``g0``, ``g1``, ... (Pa), gauge k at ``body.gauges[k]`` along the
        surface from the keel; None when the case has no gauges."""
        p = self.path / "gauges.csv"
        if not p.exists():
            return None
        d = np.genfromtxt(p, delimiter=",", names=True, ndmin=1)
        return {name: np.atleast_1d(d[name]) for name in d.dtype.names}

    @property
    def cavities(self) -> Optional[Dict[str, np.ndarray]]:
        """The sealed air cavities from cavities.csv (``air.cavities =
        "adiabatic"``), every series row: ``t``, ``sealed`` (how many) and
        the largest one's ``particles``, ``volume`` and ``volume_atm`` (m^2,
        the latter at the atmosphere's pressure; a half domain's half),
        ``pressure`` (gauge, Pa) and centre ``x``, ``y`` (m), NaN where none
        is sealed; None when the run wrote no cavities.csv."""
        p = self.path / "cavities.csv"
        if not p.exists():
            return None
        d = np.genfromtxt(p, delimiter=",", names=True, ndmin=1)
        return {name: np.atleast_1d(d[name]) for name in d.dtype.names}

    def probe_forces(self) -> np.ndarray:
        """Force of the probe pressures on the modelled body part at each probe
        sample, (samples, 2) in N/m (integrated in Rust)."""
        b = self.body
        if b is None:
            raise ValueError("the run has no body")
        n, ds = np.ascontiguousarray(b["probe_normal"]), np.ascontiguousarray(b["probe_ds"])
        return np.array([
            _core.probe_force(n, ds, np.ascontiguousarray(p), np.ascontiguousarray(v))
            for p, v in zip(b["probe_pressure"], b["probe_valid"])
        ])

    @property
    def summary(self) -> Optional[Dict[str, Any]]:
        """The run summary (summary.json): status, steps, time, particle counts,
        wall time, ...; None if the run wrote none (it was killed)."""
        if self._summary is None:
            p = self.path / "summary.json"
            if not p.is_file():
                return None
            self._summary = json.loads(p.read_text())
        return self._summary


def section(body: Dict[str, Any]) -> np.ndarray:
    """The section of a case's ``[body]`` table in its own frame (keel at the
    origin) as a closed polygon (n, 2): the wedge with its sides, the circle
    (180 points), the outline's points."""
    shape = body.get("shape", "wedge")
    if shape == "circle":
        r = float(body["radius"])
        th = np.linspace(0.0, 2 * np.pi, 180, endpoint=False)
        return np.column_stack([r * np.sin(th), r - r * np.cos(th)])
    if shape == "outline":
        return np.asarray(body["points"], dtype=float)
    b = float(body["half_breadth"])
    rise = b * np.tan(np.radians(float(body["deadrise_deg"])))
    top = rise + float(body.get("side_height", 0.0))
    pts = [[0.0, 0.0], [b, rise]] + ([[b, top], [-b, top]] if top > rise else []) + [[-b, rise]]
    return np.asarray(pts, dtype=float)


def half_width(body: Dict[str, Any]) -> float:
    """Half the width of a case's body section (m): a wedge's half-breadth,
    the radius, half an outline's extent in x."""
    x = section(body)[:, 0]
    return 0.5 * float(x.max() - x.min())


def read_cp(out_dir: PathLike) -> np.ndarray:
    """The rows of ``cp.csv`` of a wedge-entry run: columns t (s), z/(V t), Cp."""
    return np.loadtxt(Path(out_dir) / "cp.csv", delimiter=",", skiprows=1, ndmin=2)
