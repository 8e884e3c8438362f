"""Accuracy against cost: run a case over a grid of settings and chart the
error of each run against its cost, with the Pareto front marked.

    python -m sph.sweep CASE --out DIR --grid KEY=V1,V2,... [--grid ...]
                        [--set KEY=VALUE ...] [--threads N] [--map KEY_X KEY_Y]
                        [--workers N | --scheduler ADDRESS]

Every combination of the ``--grid`` values (on top of the ``--set`` ones; a key
``a+b`` sets both keys to each value) is run
in its own folder under DIR, each in a child process so its peak memory can be
measured: one after another by default; ``--workers N`` runs them N at a time
on a Dask LocalCluster of this machine, and ``--scheduler ADDRESS`` sends them to
a running Dask scheduler (``tcp://host:8786``, or a scheduler file; for example
a dask-jobqueue Slurm or PBS cluster's), whose workers must see CASE and DIR at
the same paths (a shared file system). A run whose folder already holds a
finished ``metrics.json`` is not redone (the sweep resumes); a run that fails
(unstable, or refused) is recorded with its diagnosis; a run whose Dask worker
was lost is recorded as failed but not marked done, so the next call runs it
again. Writes DIR/sweep.csv (a row per point, in grid order whichever executor
ran them: settings, status, wall seconds, particle-steps, peak memory, errors) and DIR/pareto.png
(error against wall time, log scale, front joined and labelled); with
``--map KEY_X KEY_Y`` also DIR/stability.png, which of the runs stayed stable
over those two settings, one panel per combination of the other grid keys.

Errors by case (the scene's name):
  wedge       ``peak_cp_err`` |Cp_max / 6.93 - 1| (time-averaged, t >= 0.3 T,
              bins of 0.1 in z/(V t); similarity solution, Zhao & Faltinsen
              1993) -- the chart's error; ``peak_z_err``, ``force_coef``
              F/(rho V^3 t) and ``cp_noise`` (std/mean of Cp at z/(V t) in
              [-0.6, -0.4])
  dam_break   ``front_err`` the largest |Z/Z_MPS - 1| of the surge front against
              Koshizuka & Oka's MPS front, T <= 2.95
  hydrostatic ``pressure_err`` the largest |p - rho g (H - y)| / (rho g H) over
              depth bins of the last frame's middle half
"""
from __future__ import annotations

import argparse
import csv
import itertools
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np

from . import Results, read_cp

KO_MPS_T = np.array([0.416, 0.778, 1.226, 1.536, 2.043, 2.278, 2.604, 2.943])
KO_MPS_Z = np.array([1.091, 1.351, 1.771, 2.100, 2.707, 3.004, 3.481, 3.997])
SIMILARITY_PEAK = (0.4243, 6.93)


def wedge_errors(out: Path) -> Dict[str, float]:
    d = read_cp(out)
    T = d[:, 0].max()
    sel = d[:, 0] >= 0.3 * T
    edges = np.arange(-1.0, 0.7 + 1e-9, 0.1)
    prof = []
    for a, b in zip(edges[:-1], edges[1:]):
        m = sel & (d[:, 1] >= a) & (d[:, 1] < b)
        if m.any():
            prof.append((0.5 * (a + b), d[m, 2].mean()))
    zp, cp = max(prof, key=lambda p: p[1])
    m = Results(out).motion
    case = Results(out).case_dict()
    v = float(case["body"]["speed"])
    t, fy = m["t"], m["fy"]
    w = t >= 0.3 * T
    k = (fy[w] * t[w]).sum() / (t[w] ** 2).sum() / (float(case["fluid"]["rho0"]) * v**3)
    band = sel & (d[:, 1] >= -0.6) & (d[:, 1] < -0.4)
    noise = d[band, 2].std() / d[band, 2].mean() if band.any() else float("nan")
    return {"peak_cp": cp, "peak_cp_err": abs(cp / SIMILARITY_PEAK[1] - 1.0),
            "peak_z_err": abs(zp - SIMILARITY_PEAK[0]), "force_coef": k, "cp_noise": noise}


def dam_break_errors(out: Path) -> Dict[str, float]:
    res = Results(out)
    case = res.case_dict()
    a = case["water"][0]["x"][1] - case["water"][0]["x"][0]
    dx = res.attrs["dx"]
    T, Z = [], []
    for i in range(res.n_frames):
        f = res.frame(i)
        T.append(res.times[i] * np.sqrt(2 * 9.81 / a))
        Z.append((f["position"][f["kind"] == 0, 0].max() + 0.5 * dx) / a)
    z = np.interp(KO_MPS_T, T, Z)
    ok = KO_MPS_T <= max(T)
    return {"front_err": float(np.abs(z[ok] / KO_MPS_Z[ok] - 1).max())}


def hydrostatic_errors(out: Path) -> Dict[str, float]:
    res = Results(out)
    case = res.case_dict()
    f = res.frame(-1)
    w = case["water"][0]
    H, W = w["y"][1] - w["y"][0], w["x"][1] - w["x"][0]
    pos, p = f["position"], f["pressure"]
    m = (f["kind"] == 0) & (np.abs(pos[:, 0] - 0.5 * W) < 0.25 * W)
    rho_g = case["fluid"]["rho0"] * 9.81
    dev = (p[m] - rho_g * (H - pos[m, 1])) / (rho_g * H)
    bins = np.clip((pos[m, 1] / H * 10).astype(int), 0, 9)
    return {"pressure_err": float(max(abs(dev[bins == b].mean()) for b in range(10) if (bins == b).any()))}


ERRORS = {"wedge": (wedge_errors, "peak_cp_err"), "wedge_varres": (wedge_errors, "peak_cp_err"),
          "dam_break": (dam_break_errors, "front_err"),
          "hydrostatic": (hydrostatic_errors, "pressure_err")}


def short(key: str) -> str:
    """The last part of each dotted key: "time.cfl+time.cfl_force" -> "cfl+cfl_force"."""
    return "+".join(part.split(".")[-1] for part in key.split("+"))


def label_of(settings: Dict[str, str]) -> str:
    return " ".join(f"{short(k)}={v}" for k, v in settings.items())


def folder_of(settings: Dict[str, str]) -> str:
    s = "_".join(f"{short(k)}-{v}" for k, v in settings.items())
    return "".join(c if c.isalnum() or c in "-_." else "-" for c in s) or "base"


# The child's program: argv case, out, threads (0: all), parent pid, overrides.
# The child dies with the process that started it (PR_SET_PDEATHSIG, Linux):
# a lost Dask worker leaves no orphan writing into the folder its rerun uses.
_CHILD = ("import os, sys\n"
          "try:\n"
          "    import ctypes, signal\n"
          "    ctypes.CDLL(None).prctl(1, signal.SIGKILL)\n"
          "except (OSError, AttributeError):\n"
          "    pass\n"
          "if os.getppid() != int(sys.argv[4]):\n"
          "    sys.exit('sph.sweep: the process that started this run has gone')\n"
          "import sph\n"
          "try:\n"
          "    sph.run(sys.argv[1], sys.argv[2], overrides=sys.argv[5:], overwrite=True,"
          " threads=None if sys.argv[3] == '0' else int(sys.argv[3]))\n"
          "finally:\n"
          "    try:\n"
          "        hwm = [l.split()[1] for l in open('/proc/self/status') if l.startswith('VmHWM')][0]\n"
          "    except (OSError, IndexError):\n"
          "        hwm = ''\n"
          "    print('sph.sweep VmHWM', hwm, file=sys.stderr, flush=True)\n")


def run_one(case: str, out: Path, overrides: List[str], threads: Optional[int]) -> Dict:
    """One run in a child process: its summary, and its peak memory (MB).

    The peak is the child's own high-water mark (VmHWM, which exec resets),
    not its rusage, which on Linux also counts the parent's image before the
    exec (the sweep's, or a Dask worker's); rusage only where /proc is missing."""
    proc = subprocess.Popen([sys.executable, "-c", _CHILD, case, str(out), str(threads or 0), str(os.getpid()), *overrides],
                            stderr=subprocess.PIPE, text=True)
    err = proc.stderr.read() if proc.stderr else ""  # to EOF first: a full pipe would block the child
    _, status, usage = os.wait4(proc.pid, 0)
    lines = [line for line in err.strip().splitlines() if line.strip()]
    hwm = [line.split()[2:] for line in lines if line.startswith("sph.sweep VmHWM")]
    lines = [line for line in lines if not line.startswith("sph.sweep VmHWM")]
    peak_mb = int(hwm[-1][0]) / 1024.0 if hwm and hwm[-1] else usage.ru_maxrss / 1024.0
    summary = {}
    if (out / "summary.json").exists():
        summary = json.loads((out / "summary.json").read_text())
    if os.waitstatus_to_exitcode(status) != 0 and not summary:
        summary = {"status": "failed", "message": lines[-1] if lines else "no output"}
    return {"summary": summary, "peak_mb": peak_mb}


def run_point(case: str, out: Path, overrides: List[str], threads: Optional[int],
              settings: Dict[str, str], scene: str) -> Dict:
    """One point of the sweep: run it, form its errors, write its metrics.json
    (which marks it done) and return its row. Runs on a Dask worker as well."""
    errors = ERRORS.get(scene, (None, None))[0]
    r = run_one(case, out, overrides, threads)
    s = r["summary"]
    row = {"label": label_of(settings), **settings, "status": s.get("status", "failed"),
           "message": s.get("message", ""), "wall_s": s.get("wall_seconds", float("nan")),
           "particle_steps": s.get("steps", 0) * s.get("particles", 0), "peak_mb": round(r["peak_mb"], 1)}
    if row["status"] == "completed" and errors is not None:
        try:
            row.update(errors(out))
        except Exception as e:  # a metric that cannot be formed is a recorded failure
            row["status"], row["message"] = "failed", f"metrics: {e}"
    out.mkdir(parents=True, exist_ok=True)
    (out / "metrics.json").write_text(json.dumps(row, indent=1, default=float))
    return row


def run_on_dask(points, todo, case: Path, a, scene: str, report) -> None:
    """The points still to run, as tasks on Dask distributed: a LocalCluster of
    ``a.workers`` single-threaded worker processes, or the cluster behind
    ``a.scheduler``. Each task runs one point in its own child process (so the
    runs' threads are set by ``--threads``, not by Dask). A task whose worker
    dies is reported as failed and left without metrics.json, to be rerun."""
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError as e:
        raise SystemExit(f"--workers/--scheduler need Dask distributed ({e}); "
                         "install it with: python -m pip install distributed") from e
    threads = a.threads
    if a.workers is not None:
        if threads is None:  # share this machine's cores between the runs
            threads = max(1, (os.cpu_count() or 1) // a.workers)
        cluster = LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    else:
        cluster = None
        is_file = Path(a.scheduler).is_file()
        client = Client(scheduler_file=a.scheduler) if is_file else Client(a.scheduler)
    print(f"dask: {len(todo)} runs on {client.scheduler_info().get('address', a.scheduler)}, "
          f"{len(client.scheduler_info().get('workers', {}))} workers", flush=True)
    try:
        futures = {}
        for n in todo:
            settings, out, overrides = points[n]
            # pure=False: each call is a run, never a cached result; retries=0:
            # a run that kills its worker is reported, not tried again here.
            f = client.submit(run_point, str(case), out, overrides, threads, settings, scene,
                              key=f"sph-{out.name}-{n}", pure=False, retries=0)
            futures[f] = n
        for f in as_completed(futures):
            n = futures[f]
            try:
                row = f.result()
            except Exception as e:  # the worker died or the task could not run
                settings = points[n][0]
                row = {"label": label_of(settings), **settings, "status": "failed",
                       "message": f"dask: {type(e).__name__}: {e}", "wall_s": float("nan"),
                       "particle_steps": 0, "peak_mb": float("nan")}
            report(n, row)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def pareto(points):
    """Indices of the points no other point beats in both cost and error."""
    idx = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    front, best = [], float("inf")
    for i in idx:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m sph.sweep", description=__doc__.split("\n\n")[0])
    ap.add_argument("case")
    ap.add_argument("--out", required=True)
    ap.add_argument("--grid", action="append", default=[], metavar="KEY=V1,V2",
                    help="a case key and the values to sweep (repeatable)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a fixed override for every run (repeatable)")
    ap.add_argument("--threads", type=int, default=None, help="threads of each run (default: all cores)")
    ap.add_argument("--map", nargs=2, metavar=("KEY_X", "KEY_Y"),
                    help="also draw a stability map over these two grid keys")
    where = ap.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N",
                       help="run N points at a time on a Dask LocalCluster of this machine "
                            "(each run gets cores / N threads unless --threads is given)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="run the points on the workers of this Dask scheduler "
                            "(an address such as tcp://host:8786, or a scheduler file)")
    a = ap.parse_args(argv)
    if a.workers is not None and a.workers < 1:
        ap.error(f"--workers {a.workers}: expected at least 1")
    root = Path(a.out).resolve()
    root.mkdir(parents=True, exist_ok=True)
    grid = {}
    for g in a.grid:
        if "=" not in g:
            ap.error(f"--grid {g}: expected KEY=V1,V2,...")
        k, vs = g.split("=", 1)
        grid[k] = [v for v in vs.split(",") if v]
    case = Path(a.case).resolve()
    scene = case.stem
    try:
        import tomllib
    except ImportError:  # Python < 3.11
        import tomli as tomllib
    scene = tomllib.loads(case.read_text()).get("scene", {}).get("name", scene)
    key = ERRORS.get(scene, (None, None))[1]
    combos = list(itertools.product(*grid.values())) if grid else [()]
    points = []
    for combo in combos:
        settings = dict(zip(grid.keys(), combo))
        # A grid key "a+b" sets both keys to each value (e.g. two CFL numbers at once).
        overrides = a.set + [f"{kk}={v}" for k, v in settings.items() for kk in k.split("+")]
        points.append((settings, root / folder_of(settings), overrides))
    rows: List[Optional[Dict]] = [None] * len(points)
    todo = []
    for n, (settings, out, _) in enumerate(points):
        metrics_file = out / "metrics.json"
        if metrics_file.exists():
            rows[n] = json.loads(metrics_file.read_text())
            print(f"[{n + 1}/{len(points)}] {label_of(settings)}: done before ({rows[n]['status']})", flush=True)
        else:
            todo.append(n)

    def report(n: int, row: Dict) -> None:
        rows[n] = row
        print(f"[{n + 1}/{len(points)}] {row['label']}: {row['status']} "
              + (f"{key} = {row.get(key, float('nan')):.4f}, " if key else "")
              + f"{row['wall_s']:.1f} s {row['message']}", flush=True)

    if a.workers is None and a.scheduler is None:
        for n in todo:
            settings, out, overrides = points[n]
            report(n, run_point(str(case), out, overrides, a.threads, settings, scene))
    else:
        run_on_dask(points, todo, case, a, scene, report)

    fields = []
    for r in rows:
        fields += [k for k in r if k not in fields]
    with open(root / "sweep.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    print(root / "sweep.csv")
    if key:
        print(chart(rows, key, root / "pareto.png", f"{scene}: {key} against cost"))
    if a.map:
        print(stability_map(rows, a.map[0], a.map[1], grid, root / "stability.png"))
    return 0


def chart(rows, key, png, title):
    from .plot import _plt
    plt = _plt()
    ok = [r for r in rows if r["status"] == "completed" and key in r]
    fig, ax = plt.subplots(figsize=(8, 5.5))
    if ok:
        pts = [(r["wall_s"], r[key]) for r in ok]
        front = pareto(pts)
        ax.plot([p[0] for p in pts], [100 * p[1] for p in pts], "o", color="0.6", label="runs")
        fx = [pts[i][0] for i in front]
        fy = [100 * pts[i][1] for i in front]
        ax.plot(fx, fy, "o-", color="C3", label="Pareto front")
        for i, r in enumerate(ok):
            ax.annotate(r["label"], pts[i][0:1] + (100 * pts[i][1],), fontsize=6,
                        xytext=(3, 3), textcoords="offset points", color="C3" if i in front else "0.3")
    bad = [r for r in rows if r["status"] != "completed"]
    ax.set_xscale("log")
    if ok:
        ws = [r["wall_s"] for r in ok]
        ax.set_xlim(min(ws) / 1.5, max(ws) * 4.0)  # room for the labels
    ax.set_xlabel("wall time (s)")
    ax.set_ylabel(f"{key} (%)")
    ax.set_title(title + (f"  ({len(bad)} runs failed)" if bad else ""), fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=130)
    plt.close(fig)
    return png


def stability_map(rows, kx, ky, grid, png):
    from .plot import _plt
    plt = _plt()
    others = [k for k in grid if k not in (kx, ky)]
    groups = list(itertools.product(*[grid[k] for k in others])) or [()]
    fig, axes = plt.subplots(1, len(groups), figsize=(4 * len(groups), 3.6), squeeze=False)
    xs, ys = grid[kx], grid[ky]
    for ax, g in zip(axes[0], groups):
        sel = dict(zip(others, g))
        for r in rows:
            if all(str(r.get(k)) == v for k, v in sel.items()):
                i, j = xs.index(str(r[kx])), ys.index(str(r[ky]))
                stable = r["status"] == "completed"
                ax.plot(i, j, "o" if stable else "x", color="C2" if stable else "C3", ms=10, mew=2)
        ax.set_xticks(range(len(xs)), xs)
        ax.set_yticks(range(len(ys)), ys)
        ax.set_xlabel(kx)
        ax.set_ylabel(ky)
        ax.set_title(label_of(sel) or "all", fontsize=8)
        ax.set_xlim(-0.5, len(xs) - 0.5)
        ax.set_ylim(-0.5, len(ys) - 0.5)
    fig.suptitle("stable (o) or stopped as unstable (x)", fontsize=9)
    fig.tight_layout()
    fig.savefig(png, dpi=130)
    plt.close(fig)
    return png


if __name__ == "__main__":
    sys.exit(main())
