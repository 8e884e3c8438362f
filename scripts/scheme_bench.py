"""Whole runs of each shipped scene under two time schemes, side by side
(issue 29: the default scheme's two neighbour passes fused into one), or
under any variants of the case keys (`--variant`).

    python3 scripts/scheme_bench.py OUT [--rounds R] [--threads T] [--sph BINARY]
                                        [--schemes symplectic,symplectic_fused]
                                        [--variant NAME:KEY=VALUE,KEY=VALUE ...]
                                        [--case NAME:CASE:KEY=VALUE,... ...]

Each round runs every case once with each scheme, the order alternating from
round to round, so that the shared machine's drift falls on both; prints per
case the medians of the wall time and of the steps, the ratio of the wall
times (the first scheme over each other) and the particle-steps per second,
and writes OUT/scheme_bench.csv (one row per run). Default cases: the dam
break (dx 0.02 m, to t = 0.3 s), the wedge at 5 mm, the drop test at 5 mm (its
Riemann terms, shifting and Taylor correction) and the two-phase cavity at
8 mm to t = 0.1 s; three rounds on two threads. With `--variant` (at least
two) the variants replace the schemes, e.g. what the air costs:
`--variant air: --variant no_air:air.enabled=false`.
"""
import argparse
import csv
import json
import statistics
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_CASES = [
    "dam_break:cases/dam_break.toml:resolution.dx=0.02,time.end=0.3",
    "wedge:cases/wedge.toml:resolution.dx=0.005",
    "wedge_drop:cases/wedge_drop.toml:resolution.dx=0.005",
    "wedge_cavity:cases/wedge_cavity.toml:resolution.dx=0.008,time.end=0.1",
]


def run(sph, case, sets, out, threads):
    cmd = [str(sph), "run", str(ROOT / case), "--out", str(out), "--overwrite", "--threads", str(threads)]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    summary = json.loads((out / "summary.json").read_text())
    if summary["status"] != "completed":
        raise SystemExit(f"{' '.join(cmd)}: {summary['status']} ({summary['message']})")
    return summary


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", type=Path)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--sph", default=str(ROOT / "target" / "release" / "sph"))
    ap.add_argument("--schemes", default="symplectic,symplectic_fused")
    ap.add_argument("--variant", action="append", help="NAME:KEY=VALUE,... (instead of --schemes)")
    ap.add_argument("--case", action="append", help="NAME:CASE:KEY=VALUE,... (default: four shipped scenes)")
    args = ap.parse_args()
    if args.variant:
        variants = {}
        for spec in args.variant:
            name, _, sets = spec.partition(":")
            variants[name] = [x for x in sets.split(",") if x]
    else:
        variants = {s: [f"time.scheme={s}"] for s in args.schemes.split(",")}
    schemes = list(variants)
    if len(schemes) < 2 or args.rounds < 1:
        raise SystemExit("--schemes or --variant: at least two; --rounds: at least one")
    cases = []
    for spec in args.case or DEFAULT_CASES:
        name, case, sets = (spec.split(":") + [""])[:3]
        cases.append((name, case, [s for s in sets.split(",") if s]))
    args.out.mkdir(parents=True, exist_ok=True)
    rows = []
    for r in range(args.rounds):
        order = schemes if r % 2 == 0 else schemes[::-1]
        for name, case, sets in cases:
            for scheme in order:
                s = run(args.sph, case, sets + variants[scheme], args.out / f"{name}_{scheme}", args.threads)
                rows.append({"round": r, "case": name, "variant": scheme, "wall_s": s["wall_seconds"],
                             "steps": s["steps"], "particles": s["particles"],
                             "particle_steps_per_s": s["particle_steps_per_second"]})
                print(f"round {r}: {name:<13} {scheme:<17} {s['wall_seconds']:8.2f} s  {s['steps']} steps", flush=True)
    with (args.out / "scheme_bench.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"\nmedians of {args.rounds} rounds, {args.threads} threads ({args.sph}):")
    print("| case | particles | " + " | ".join(f"{s} wall s (steps)" for s in schemes)
          + " | " + " | ".join(f"{schemes[0]} / {s}" for s in schemes[1:]) + " |")
    print("|---" * (2 + 2 * len(schemes) - 1) + "|")
    for name, _, _ in cases:
        wall = {s: statistics.median(x["wall_s"] for x in rows if x["case"] == name and x["variant"] == s)
                for s in schemes}
        steps = {s: statistics.median(x["steps"] for x in rows if x["case"] == name and x["variant"] == s)
                 for s in schemes}
        n = "/".join(str(next(x["particles"] for x in rows if x["case"] == name and x["variant"] == s))
                     for s in schemes)
        print(f"| {name} | {n} | " + " | ".join(f"{wall[s]:.2f} ({steps[s]:.0f})" for s in schemes)
              + " | " + " | ".join(f"{wall[schemes[0]] / wall[s]:.2f}" for s in schemes[1:]) + " |")
    extra = "".join(f" --variant {v}" for v in args.variant or []) + "".join(f" --case {c}" for c in args.case or [])
    print(f"\nreproduce: python3 scripts/scheme_bench.py {args.out} --rounds {args.rounds} --threads {args.threads}{extra}")


if __name__ == "__main__":
    main()
