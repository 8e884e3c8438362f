"""Domain size and damping zones on the wedge case (issue 4; a reported figure).

    python scripts/wedge_domain.py [out_root]

Runs cases/wedge.toml at dx = 5 mm (half domain) on a large sea (12 x 6 final
wetted half-widths, 2.4 m x 1.2 m, damping zones) and on a sea half as wide and
half as deep (1.2 m x 0.6 m) with and without damping zones. Reports for each
small run its cost against the large one and the deviation of its vertical
force history from the large run's: the force is averaged over blocks of 5 % of
the run (the instantaneous force carries particle-scale acoustic noise), and the
deviation is the largest block difference over t in [0.2 T, T], relative to the
large run's mean force over that window. The ringing amplitude is the standard
deviation of F - (linear fit of F against t) over the same window.
"""
import sys
from pathlib import Path

import numpy as np

import sph

root = Path(sys.argv[1] if len(sys.argv) > 1 else "out/wedge_domain")
base = {"resolution.dx": 0.005}
runs = {
    "large, zones": {**base, "sea.width": 2.4, "sea.depth": 1.2},
    "small, zones": {**base, "sea.width": 1.2, "sea.depth": 0.6},
    "small, no zones": {**base, "sea.width": 1.2, "sea.depth": 0.6, "damping": []},
}
res = {}
for name, ov in runs.items():
    out = root / name.replace(", ", "_").replace(" ", "_")
    r = sph.run("cases/wedge.toml", out, overrides=ov, overwrite=True)
    b = np.loadtxt(out / "body.csv", delimiter=",", skiprows=1)
    res[name] = (r.summary["wall_seconds"], r.summary["particles"], b[:, 0], b[:, 6])
T = res["large, zones"][2].max()
edges = np.linspace(0.2 * T, T, 17)


def blocks(t, f):
    return np.array([f[(t >= a) & (t < b)].mean() for a, b in zip(edges[:-1], edges[1:])])


def ringing(t, f):
    m = t >= 0.2 * T
    k = np.polyfit(t[m], f[m], 1)
    return (f[m] - np.polyval(k, t[m])).std()


wl, nl, tl, fl = res["large, zones"]
bl = blocks(tl, fl)
scale = fl[tl >= 0.2 * T].mean()
print(f"large, zones: {nl} particles, {wl:.1f} s, ringing {ringing(tl, fl) / scale:.1%} of the mean force")
for name in ["small, zones", "small, no zones"]:
    w, n, t, f = res[name]
    dev = np.abs(blocks(t, f) - bl).max() / scale
    print(f"{name}: {n} particles, {w:.1f} s ({w / wl:.2f} of the large run's cost), "
          f"force deviation {dev:.1%}, ringing {ringing(t, f) / scale:.1%}", flush=True)
