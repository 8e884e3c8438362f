"""Still water over three resolution levels against the uniform run (issue 28).

    python scripts/levels_still.py [out_root] [--end 10] [--dx 0.01]

Water 0.48 m deep in cases/hydrostatic.toml's 1 m tank, the finest spacing
dx; the levels: 2 dx from y = 0.16 m for 0.2 < x < 0.8, dx from y = 0.32 m
for 0.36 < x < 0.64, 4 dx elsewhere. Runs, for `--end` s, the uniform run at
dx and the levels with and without the relaxation of the interfaces
(`resolution.relax_steps` = 100, or 0), each with the case's terms and with Fourtakas'
density diffusion. Prints each run's largest speed at the end and the worst
bin: the mean of p - rho g (H - y) over the water of each 0.1 m x 0.08 m bin
more than 4 cm below the surface, over rho g H (issue 28 asks 1 %, and
1 mm/s). About 15 minutes a run with levels at dx = 1 cm on two cores.
"""
import argparse
from pathlib import Path

import numpy as np

import sph

ROOT = Path(__file__).resolve().parents[1]
H = 0.48

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("out_root", nargs="?", type=Path, default=Path("out/levels_still"))
parser.add_argument("--end", type=float, default=10.0)
parser.add_argument("--dx", type=float, default=0.01)
args = parser.parse_args()

base = [
    f"water=[{{x=[0,1],y=[0,{H}]}}]",
    f"resolution.dx={args.dx}",
    f"time.end={args.end}",
    f"output.frame_interval={args.end}",
]
levels = [
    "resolution.levels=3",
    "resolution.zone=[{level=1,box=[0.2,0.8,0.16,1]},{level=0,box=[0.36,0.64,0.32,1]}]",
]
runs = {}
for diffusion in ["none", "fourtakas"]:
    d = [f"physics.density_diffusion={diffusion}"]
    runs[f"uniform, diffusion {diffusion}"] = base + d
    runs[f"levels unrelaxed, diffusion {diffusion}"] = base + d + levels + ["resolution.relax_steps=0"]
    runs[f"levels relaxed, diffusion {diffusion}"] = base + d + levels + ["resolution.relax_steps=100"]


def worst_bin(f):
    fl = f["kind"] == 0
    x, y = f["position"][fl, 0], f["position"][fl, 1]
    e = (f["pressure"][fl] - 1000 * 9.81 * (H - y)) / (1000 * 9.81 * H)
    bx, by = np.floor(x / 0.1).astype(int), np.floor(y / 0.08).astype(int)
    worst = 0.0
    for i in range(10):
        for j in range(6):
            s = (bx == i) & (by == j) & (y < H - 0.04)
            if s.sum() > 3:
                worst = max(worst, abs(e[s].mean()))
    return worst, np.linalg.norm(f["velocity"][fl], axis=1).max()


print(f"| run (dx = {args.dx} m, {args.end} s) | particles | largest speed (mm/s) | worst bin (% of rho g H) | wall time (s) |")
print("|---|---|---|---|---|")
for name, over in runs.items():
    res = sph.run(ROOT / "cases" / "hydrostatic.toml", args.out_root / name.replace(", ", "_").replace(" ", "_"),
                  overrides=over, overwrite=True)
    worst, vmax = worst_bin(res.frame(-1))
    s = res.summary
    print(f"| {name} | {s['particles']} | {1000 * vmax:.1f} | {100 * worst:.2f} | {s['wall_seconds']:.0f} |", flush=True)
