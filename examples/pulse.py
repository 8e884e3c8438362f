"""Pulse test (cases/pulse.toml): a plane pressure pulse meets a rigid wall, then a
damping zone; plots the probe signals and prints the reflection coefficients.

    python examples/pulse.py [out_dir]
"""
import sys
from pathlib import Path

import numpy as np

import sph

out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/pulse")
variants = {
    "wall": {},
    "damping zone": {"damping": '[{side="left"},{side="right"}]'},
    "reference (6 m)": {"tank.width": 6, "water.0.x": [0, 6]},
}
sig = {}
for name, ov in variants.items():
    d = out / name.split()[0]
    sph.run("cases/pulse.toml", d, overrides=[f"{k}={v}" for k, v in ov.items()], overwrite=True)
    sig[name] = np.loadtxt(d / "probes.csv", delimiter=",", skiprows=1)
ref = sig["reference (6 m)"]
inc = np.abs(ref[ref[:, 0] < 0.03, 1]).max()
for name in ["wall", "damping zone"]:
    s = sig[name]
    m = s[:, 0] > 0.045
    r = np.abs(s[m, 1] - np.interp(s[m, 0], ref[:, 0], ref[:, 1])).max() / inc
    print(f"{name}: R_p = {r:.4f}")
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    for name, s in sig.items():
        ax.plot(1e3 * s[:, 0], s[:, 1], label=name)
    ax.set_xlabel("t (ms)")
    ax.set_ylabel("pressure at x = 1.5 m (Pa)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "probe_signals.png", dpi=120)
    print(out / "probe_signals.png")
except ImportError:
    print("matplotlib not installed: no plot")
