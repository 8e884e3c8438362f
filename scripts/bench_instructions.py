"""Instruction counts of a step and its pieces (issue 10), under valgrind's
callgrind: a measure that, unlike a timing, comes out the same on a shared
machine whatever its other tenants are doing.

    python3 scripts/bench_instructions.py [case] [--dx DX] [--warmup W] [--steps S]
                                          [--set key=value ...] [--sph BINARY]

Runs `sph bench CASE --threads 1` under `valgrind --tool=callgrind` and reads
the inclusive instruction counts of the pieces `sph bench` calls:
`Simulation::step` (warmup + steps calls), and `bench_neighbour_search`,
`bench_interactions`, `bare_kernel_sum` and `bare_half_kernel_sum` (steps
calls each). Prints instructions per particle and call, and the step's ratios
to the two bare sums. On one thread the step's instructions are the work of
any thread count (the loops are the same; only rayon's splitting adds).

Default: the dam break of issue 10's target (dx = 0.01 m, h = 1.4 dx), 20
warm-up steps and 5 measured ones (about a minute; valgrind runs the program
some 50 times slower).
"""
import argparse
import csv
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PIECES = {
    "step": "sph_core::solver::Simulation::step",
    "search": "sph_core::solver::Simulation::bench_neighbour_search",
    "interactions": "sph_core::solver::Simulation::bench_interactions",
    "bare": "sph_core::solver::Simulation::bare_kernel_sum",
    "bare_half": "sph_core::solver::Simulation::bare_half_kernel_sum",
}


def inclusive_counts(out_file):
    """Inclusive instruction counts per function name, from callgrind_annotate."""
    text = subprocess.run(
        ["callgrind_annotate", "--inclusive=yes", "--show-percs=no", "--threshold=100", out_file],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    counts = {}
    for line in text.splitlines():
        m = re.match(r"\s*([\d,]+)\s+\S*?:(\S+)", line)
        if m:
            name = m.group(2)
            counts[name] = max(counts.get(name, 0), int(m.group(1).replace(",", "")))
    return counts


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", nargs="?", default=str(ROOT / "cases" / "dam_break.toml"))
    ap.add_argument("--dx", type=float, default=0.01)
    ap.add_argument("--warmup", type=int, default=20)
    ap.add_argument("--steps", type=int, default=5)
    ap.add_argument("--sph", help="an sph binary to measure (default: build target/release/sph), e.g. another commit's")
    ap.add_argument("--set", action="append", default=None, help="case overrides (default: resolution.h_over_dx=1.4)")
    args = ap.parse_args()
    if args.steps < 1:
        sys.exit("--steps: must be at least 1")
    sets = args.set if args.set is not None else ["resolution.h_over_dx=1.4"]
    for tool in ("valgrind", "callgrind_annotate"):
        if shutil.which(tool) is None:
            sys.exit(f"{tool} not found: install Debian's valgrind package")
    if args.sph:
        sph = Path(args.sph)
    else:
        subprocess.run(["cargo", "build", "--release", "--locked", "-p", "sph-cli"], cwd=ROOT, check=True)
        sph = ROOT / "target" / "release" / "sph"
    with tempfile.TemporaryDirectory() as tmp:
        out, table = os.path.join(tmp, "callgrind.out"), os.path.join(tmp, "bench.csv")
        cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", str(sph), "bench", args.case]
        for s in sets:
            cmd += ["--set", s]
        cmd += ["--dx", str(args.dx), "--threads", "1", "--warmup", str(args.warmup)]
        cmd += ["--steps", str(args.steps), "--out", table]
        print("$ " + " ".join(cmd), flush=True)
        subprocess.run(cmd, check=True, stderr=subprocess.DEVNULL)
        with open(table) as f:
            particles = int(next(csv.DictReader(f))["particles"])
        counts = inclusive_counts(out)
    calls = {k: args.steps for k in PIECES}
    calls["step"] = args.warmup + args.steps
    per = {}
    for key, name in PIECES.items():
        if name not in counts:
            sys.exit(f"{name}: not in the callgrind profile (inlined into its caller?)")
        per[key] = counts[name] / (calls[key] * particles)
    print(f"{particles} particles, instructions per particle and call:")
    for key in PIECES:
        print(f"  {key:>13} {per[key]:9.0f}")
    print(f"  step / bare      {per['step'] / per['bare']:.3f}")
    print(f"  step / bare_half {per['step'] / per['bare_half']:.3f}")


if __name__ == "__main__":
    main()
