"""The drop test with zones following the wedge against the uniform drop test (issue 28).

    python scripts/levels_drop.py [out_root] [--dx 0.005] [--rounds 1] [--threads N]
        [--set KEY=VALUE ...] [--uniform-from DIR]

Runs cases/wedge_drop_varres.toml (three levels, zones moving with the wedge,
`resolution.adapt`) and cases/wedge_drop.toml uniform at the same finest dx
with the same physics (Riemann pair terms and particle shifting), alternately (`--rounds`
times, for the wall times' medians), and prints for each: particles at the
start, level changes, wall time, the largest |V - V_uniform| to 25 ms (over
the 6.15 m/s of the impact), the raw force's largest value and its time, and
the force averaged over blocks of 5 ms against the uniform run's. Issue 28
asks, at 2.5 mm: velocity and force within 2 % of the uniform run, at <= 30 %
of its wall time. `--set` overrides the levels' case only (for example its
zones: `--set 'resolution.zone=[{level=0,band=0.15},{level=1,band=0.3}]'`);
`--uniform-from` takes the uniform run already in DIR (made by this script
at the same dx) instead of running it again, its wall time as it was.
"""
import argparse
import statistics
from pathlib import Path

import numpy as np

import sph

ROOT = Path(__file__).resolve().parents[1]
parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("out_root", nargs="?", type=Path, default=Path("out/levels_drop"))
parser.add_argument("--dx", type=float, default=0.005)
parser.add_argument("--rounds", type=int, default=1)
parser.add_argument("--threads", type=int, default=None)
parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
parser.add_argument("--uniform-from", type=Path, default=None)
args = parser.parse_args()

runs = {
    "uniform": ("wedge_drop.toml", [f"resolution.dx={args.dx}"]),
    "levels": ("wedge_drop_varres.toml", [f"resolution.dx={args.dx}"] + args.set),
}
V0 = 6.15


def body(out):
    b = np.loadtxt(out / "body.csv", delimiter=",", skiprows=1)
    return b[:, 0], b[:, 4], b[:, 6]


walls = {name: [] for name in runs}
result = {}
if args.uniform_from:
    import json
    summary = json.loads((args.uniform_from / "summary.json").read_text())
    walls["uniform"].append(summary["wall_seconds"])
    result["uniform"] = (summary, body(args.uniform_from))
for _ in range(args.rounds):
    for name, (case, sets) in runs.items():
        if name == "uniform" and args.uniform_from:
            continue
        out = args.out_root / name
        res = sph.run(ROOT / "cases" / case, out, overrides=sets, threads=args.threads,
                      overwrite=True)
        walls[name].append(res.summary["wall_seconds"])
        result[name] = (res.summary, body(out))

tu, vu, fu = result["uniform"][1]
blocks = [(a, a + 0.005) for a in np.arange(0.0, 0.03 - 1e-9, 0.005)]
print(f"| drop test, dx = {1000 * args.dx:g} mm | particles at the end | splits / merges | wall time (s, median) | "
      "max abs(V - V_uniform) to 25 ms | largest raw fy | fy over 5 ms blocks against the uniform run |")
print("|---|---|---|---|---|---|---|")
for name in runs:
    s, (t, v, f) = result[name]
    wall = statistics.median(walls[name])
    wr = "" if name == "uniform" else f" ({wall / statistics.median(walls['uniform']):.2f} x)"
    k = int(np.argmax(f))
    peak = f"{f[k] / 1000:.1f} kN/m at {1000 * t[k]:.1f} ms"
    if name == "uniform":
        dv = "-"
        fb = ", ".join(f"{f[(t >= a) & (t < b)].mean() / 1000:.1f}" for a, b in blocks) + " kN/m"
        parts = f"{s['particles']}"
    else:
        n = min(len(t), len(tu))
        sel = t[:n] <= 0.025
        d = np.abs(v[:n] - vu[:n])[sel].max()
        dv = f"{d:.3f} m/s ({100 * d / V0:.2f} %)"
        fb = ", ".join(
            f"{100 * (f[(t >= a) & (t < b)].mean() / fu[(tu >= a) & (tu < b)].mean() - 1):+.1f} %"
            for a, b in blocks)
        parts = f"{s['particles']} ({s['particles'] / result['uniform'][0]['particles']:.2f} x)"
    print(f"| {name} | {parts} | {s.get('level_splits', 0)} / {s.get('level_merges', 0)} | {wall:.1f}{wr} | "
          f"{dv} | {peak} | {fb} |", flush=True)
print(f"python scripts/levels_drop.py {args.out_root} --dx {args.dx} --rounds {args.rounds}"
      + (f" --threads {args.threads}" if args.threads else "")
      + "".join(f" --set '{s}'" for s in args.set)
      + (f" --uniform-from {args.uniform_from}" if args.uniform_from else ""))
