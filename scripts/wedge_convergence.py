"""Wedge-entry convergence and noise study (a long validation run, not in CI).

    python scripts/wedge_convergence.py [out_root] [--fine]

Runs cases/wedge.toml at three resolutions, and once without density diffusion,
and prints for each: particles, wall time, the time-averaged peak Cp and its
position (t in [0.3 T, T], bins of 0.1 in z/(V t)) against the similarity
solution (6.93 at 0.4243), the force coefficient F/(rho V^3 t) (pair forces and
probes), the gap between the two force estimates fitted from the time the
wetted width 2c spans 20 dx (as tests/wedge.rs does; the issue asks for 5 %),
and the Cp noise (std / mean at z/(V t) in [-0.6, -0.4]).
`--fine` adds dx = 1.25 mm (235,516 particles, about 25 minutes on two cores).
The probes are the case's (linear fit past the first water layer); add
`body.probe_method = "shepard"` to a run's overrides for the plain kernel average.
Writes out_root/convergence.csv.
"""
import csv
import sys
from pathlib import Path

import numpy as np

import sph

fine = "--fine" in sys.argv[1:]
args = [a for a in sys.argv[1:] if a != "--fine"]
root = Path(args[0] if args else "out/wedge_convergence")
runs = [
    ("dx=0.005", {"resolution.dx": 0.005}),
    ("dx=0.0035", {"resolution.dx": 0.0035}),
    ("dx=0.0025", {"resolution.dx": 0.0025}),
    ("dx=0.0025, no diffusion", {"resolution.dx": 0.0025, "physics.density_diffusion": "none"}),
]
if fine:
    runs.append(("dx=0.00125", {"resolution.dx": 0.00125}))
ref = sph.wedge_reference(30.0)
V = 5.0  # cases/wedge.toml's entry speed (m/s)
q = 1000.0 * V**3


def slope(f, t, w):
    """F = k t fitted through the origin over the samples w, as k / (rho V^3)."""
    return (f[w] * t[w]).sum() / (t[w] ** 2).sum() / q

rows = []
for name, ov in runs:
    out = root / name.replace("=", "").replace(", ", "_").replace(" ", "_")
    res = sph.run("cases/wedge.toml", out, overrides=ov, overwrite=True)
    s = res.summary
    d = sph.read_cp(out)
    T = d[:, 0].max()
    sel = d[:, 0] >= 0.3 * T
    edges = np.arange(-1.0, 0.7 + 1e-9, 0.1)
    prof = [(0.5 * (a + b), d[sel & (d[:, 1] >= a) & (d[:, 1] < b), 2].mean()) for a, b in zip(edges[:-1], edges[1:])]
    zp, cpp = max(prof, key=lambda p: p[1])
    b = np.loadtxt(out / "body.csv", delimiter=",", skiprows=1)
    t, fy, fyp = b[:, 0], b[:, 6], b[:, 8]
    w = t >= 0.3 * T
    k, kp = slope(fy, t, w), slope(fyp, t, w)
    # From the time the wetted width 2c = 2 kappa V t spans 20 spacings.
    w20 = t >= 10.0 * ov["resolution.dx"] / (ref["kappa"] * V)
    gap = slope(fyp, t, w20) / slope(fy, t, w20) - 1.0
    band = sel & (d[:, 1] >= -0.6) & (d[:, 1] < -0.4)
    noise = d[band, 2].std() / d[band, 2].mean()
    row = dict(run=name, particles=s["particles"], wall_s=round(float(s["wall_seconds"]), 1),
               peak_cp=round(float(cpp), 3), peak_z=round(float(zp), 3),
               peak_error_pct=round(float(100 * (cpp / ref["similarity_peak"][1] - 1)), 1), force_pair=round(float(k), 2),
               force_probe=round(float(kp), 2), gap_pct=round(float(100 * gap), 1),
               noise_pct=round(float(100 * noise), 1))
    print(row, flush=True)
    rows.append(row)
root.mkdir(parents=True, exist_ok=True)
with open(root / "convergence.csv", "w", newline="") as f:
    wr = csv.DictWriter(f, fieldnames=list(rows[0]))
    wr.writeheader()
    wr.writerows(rows)
print(root / "convergence.csv")
