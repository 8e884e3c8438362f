"""The dam break with a coarse far field against the uniform dam break (issue 28).

    python scripts/levels_dam_break.py [out_root] [--dx 0.02] [--rounds 1]

Runs cases/dam_break.toml at `--dx` uniform, and with two resolution levels:
the column and the water around it fine (level 0 in x < 1.2 m), the rest of
the tank at 2 dx, and `resolution.adapt` on, so that the water the surge
carries out of the column's zone merges four to one. Alternates the two
(`--rounds` times, for the wall times' medians) and prints, for each, the
particles at the start and the end, the level changes, the wall time, and
the surge front against the uniform run's: Z = (largest x of the water plus
half its spacing) / a at the frames (every 0.02 s) with T = t sqrt(2 g / a)
in [0.4, 2.95], the largest difference over the uniform run's Z. Issue 28
asks for the front within 2 % of the uniform run.
"""
import argparse
import statistics
from pathlib import Path

import numpy as np

import sph

ROOT = Path(__file__).resolve().parents[1]
parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("out_root", nargs="?", type=Path, default=Path("out/levels_dam_break"))
parser.add_argument("--dx", type=float, default=0.02)
parser.add_argument("--rounds", type=int, default=1)
args = parser.parse_args()

A, G = 1.0, 9.81
common = [f"resolution.dx={args.dx}", "output.frame_interval=0.02"]
runs = {
    "uniform": common,
    "levels": common + [
        "resolution.levels=2",
        "resolution.zone=[{level=0,box=[0,1.2,0,2.2]}]",
        "resolution.adapt=true",
    ],
}


def fronts(out):
    r = sph.Results(out)
    rho0 = r.case_dict()["fluid"]["rho0"]
    t, z = [], []
    for i in range(r.n_frames):
        f = r.frame(i)
        w = f["kind"] == 0
        x = f["position"][w, 0]
        spacing = np.sqrt(f["mass"][w] / rho0)
        k = np.argmax(x + 0.5 * spacing)
        t.append(r.times[i] * np.sqrt(2 * G / A))
        z.append((x[k] + 0.5 * spacing[k]) / A)
    n0 = int((r.frame(0)["kind"] == 0).sum())
    n1 = int((r.frame(r.n_frames - 1)["kind"] == 0).sum())
    return np.array(t), np.array(z), n0, n1


walls = {name: [] for name in runs}
result = {}
for _ in range(args.rounds):
    for name, sets in runs.items():
        out = args.out_root / name
        res = sph.run(ROOT / "cases" / "dam_break.toml", out, overrides=sets, overwrite=True)
        walls[name].append(res.summary["wall_seconds"])
        result[name] = (res.summary, fronts(out))

tu, zu, _, _ = result["uniform"][1]
sel = (tu >= 0.4) & (tu <= 2.95)
print(f"| dam break, dx = {1000 * args.dx:g} mm | water particles, start / end | level splits / merges | wall time (s, median) | front against the uniform run, worst over T in [0.4, 2.95] |")
print("|---|---|---|---|---|")
for name in runs:
    s, (t, z, n0, n1) = result[name]
    wall = statistics.median(walls[name])
    wr = "" if name == "uniform" else f" ({wall / statistics.median(walls['uniform']):.2f} x)"
    if name == "uniform":
        dev = "-"
    else:
        d = (np.interp(tu[sel], t, z) - zu[sel]) / zu[sel]
        k = np.argmax(np.abs(d))
        dev = f"{100 * d[k]:+.2f} % at T = {tu[sel][k]:.2f}"
    print(f"| {name} | {n0} / {n1} | {s.get('level_splits', 0)} / {s.get('level_merges', 0)} | "
          f"{wall:.1f}{wr} | {dev} |", flush=True)
print(f"python scripts/levels_dam_break.py {args.out_root} --dx {args.dx} --rounds {args.rounds}")
