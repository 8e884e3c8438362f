"""Free-falling wedge: the drop test of Zhao, Faltinsen & Aarsnes (1996) at three
resolutions (a long validation run, not in CI: about 25 minutes on two cores,
20 of them for dx = 2.5 mm).

    python scripts/wedge_drop.py [out_root] [--reuse]

Runs cases/wedge_drop.toml at dx = 10, 5 (the default) and 2.5 mm and prints for
each: particles, steps, wall time, the velocity error against the measured rig
velocity and against a 2D body under the measured section force
(sph.zhao1996_drop()), the peak vertical force per metre (1 ms running mean)
and its time, when the inclined face is wetted to the knuckle, and how much of
the vertical side is wet after the flow separates (from 18 ms on). Writes
out_root/drop.csv, out_root/velocity.csv, out_root/drop_history.png (velocity
and force against the experiment) and pressure snapshots of the default run
before (10 ms) and after (20 ms) separation. --reuse keeps finished runs.
"""
import csv
import json
import sys
from pathlib import Path

import h5py
import numpy as np

import sph
import sph.plot

args = [a for a in sys.argv[1:] if not a.startswith("--")]
reuse = "--reuse" in sys.argv
root = Path(args[0] if args else "out/wedge_drop")
z = sph.zhao1996_drop()
runs = {"dx = 10 mm": 0.01, "dx = 5 mm": 0.005, "dx = 2.5 mm": 0.0025}


def smooth(t, f, w=0.0005):
    return np.array([f[(t >= tc - w) & (t <= tc + w)].mean() for tc in t])


def separation(out):
    """When the inclined face is wetted to the knuckle, and the largest wetted
    length of the vertical side from 18 ms on (probe validity in /body)."""
    with h5py.File(out / "results.h5", "r") as f:
        g = f["body"]
        n, s, ds = g["probe_normal"][:], g["probe_surface"][:], g["probe_ds"][:]
        valid, t = g["probe_valid"][:].astype(bool), g["time"][:]
    side = (n[:, 0] > 0.99) & (s[:, 1] > 0.25 * np.tan(np.radians(30.0)))
    wet_face = (valid[:, ~side] * ds[~side]).sum(axis=1)
    wet_side = (valid[:, side] * ds[side]).sum(axis=1)
    k = np.argmax(wet_face > 0.98 * ds[~side].sum())
    return t[k], wet_side[t >= 0.018].max()


rows, vel_rows = [], []
for name, dx in runs.items():
    out = root / f"dx{dx}"
    if reuse and (out / "summary.json").exists():
        summary = json.loads((out / "summary.json").read_text())
    else:
        summary = sph.run("cases/wedge_drop.toml", out, overrides={"resolution.dx": dx}, overwrite=True).summary
    m = sph.Results(out).motion
    t, v, fy = m["t"], -m["vy"], m["fy"]
    vs = np.interp(z["t_v"], t, v)
    err, err2d = vs - z["v"], vs - z["v_2d"]
    fs = smooth(t, fy)
    k = int(np.argmax(fs))
    t_knuckle, side_wet = separation(out)
    row = dict(run=name, particles=summary["particles"], steps=summary["steps"],
               wall_s=round(float(summary["wall_seconds"]), 1),
               max_err_to_7_5ms=round(float(np.abs(err[z["t_v"] <= 0.0075]).max()), 3),
               max_err_to_25ms=round(float(np.abs(err).max()), 3),
               max_err_2d=round(float(np.abs(err2d).max()), 3),
               peak_force_kN=round(float(fs[k] / 1e3), 2), peak_time_ms=round(float(t[k] * 1e3), 2),
               knuckle_wetted_ms=round(float(t_knuckle * 1e3), 2), side_wet_after_18ms_m=round(float(side_wet), 3))
    print(row, flush=True)
    rows.append(row)
    for tr, e, e2 in zip(z["t_v"], err, err2d):
        vel_rows.append(dict(run=name, t_ms=round(float(tr * 1e3), 1), err_measured=round(float(e), 3),
                             err_2d=round(float(e2), 3)))

root.mkdir(parents=True, exist_ok=True)
for fname, table in (("drop.csv", rows), ("velocity.csv", vel_rows)):
    with open(root / fname, "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=list(table[0]))
        wr.writeheader()
        wr.writerows(table)
print("measured peak force per metre: %.1f kN/m at 14.5 ms; nonlinear 2D: %.1f kN/m at 15.5 ms"
      % (z["f"].max() / 1e3, z["f_2d"].max() / 1e3))
print(sph.plot.drop_history({n: root / f"dx{dx}" for n, dx in runs.items()}, root / "drop_history.png"))
default = root / "dx0.005"
res = sph.Results(default)
for label, tt in (("before", 0.010), ("after", 0.020)):
    i = int(np.argmin(np.abs(np.asarray(res.times) - tt)))
    print(sph.plot.pressure_field(default, root / f"separation_{label}.png", frame=i, window=0.45))
