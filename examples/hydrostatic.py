"""Hydrostatic tank (cases/hydrostatic.toml): run it and compare the pressure
profile with rho g (H - y).

    python examples/hydrostatic.py [out_dir]
"""
import sys

import numpy as np

import sph

out = sys.argv[1] if len(sys.argv) > 1 else "out/hydrostatic"
res = sph.run("cases/hydrostatic.toml", out, overwrite=True)
H, g, rho0 = 0.5, 9.81, 1000.0
dev = []
for i in range(res.n_frames - 5, res.n_frames):
    f = res.frame(i)
    fl = (f["kind"] == 0) & (np.abs(f["position"][:, 0] - 0.5) < 0.25)
    y = f["position"][fl, 1]
    dev.append((f["pressure"][fl] - rho0 * g * (H - y)) / (rho0 * g * H))
dev = np.concatenate(dev)
print(f"mean deviation from rho g (H - y): {100 * dev.mean():+.2f} % of rho g H")
