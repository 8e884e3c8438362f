"""Two builds of `sph` timed side by side: the step of each shipped scene,
the builds alternating round by round so that the shared machine's drift
falls on both, medians and their ratio printed.

    python3 scripts/compare_builds.py BASE NEW [--rounds R] [--threads T]
                                      [--steps S] [--case CASE:DX ...]

BASE and NEW are `sph` binaries (say, target/release/sph of two commits, or
one built with RUSTFLAGS="-C target-cpu=native"). Each round runs
`sph bench CASE --dx DX --threads T --steps S` once with each, in turn (which
goes first alternates), and reads its step time per particle-step. Default:
the dam break at 0.01 m and the wedge at 2.5 mm, five rounds, two threads.
"""
import argparse
import csv
import statistics
import subprocess
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_CASES = ["cases/dam_break.toml:0.01", "cases/wedge.toml:0.0025"]


def step_ns(binary, case, dx, threads, steps):
    """Median step time of one `sph bench` point, ns per particle-step."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "bench.csv"
        subprocess.run(
            [str(binary), "bench", str(ROOT / case), "--dx", str(dx), "--threads", str(threads),
             "--steps", str(steps), "--out", str(out)],
            check=True, capture_output=True, text=True,
        )
        row = next(csv.DictReader(out.open()))
        return float(row["step_ns"])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("base", help="the baseline sph binary")
    ap.add_argument("new", help="the sph binary measured against it")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--steps", type=int, default=20, help="timed steps per bench point (its median)")
    ap.add_argument("--case", action="append", help="CASE:DX, repeatable (default: the dam break and the wedge)")
    a = ap.parse_args()
    for b in (a.base, a.new):
        if not Path(b).is_file():
            ap.error(f"no sph binary at {b}")
    print("| scene | dx | base ns/particle-step | new ns/particle-step | new / base (median of rounds) |")
    print("|---|---|---|---|---|")
    for spec in a.case or DEFAULT_CASES:
        case, _, dx = spec.rpartition(":")
        if not case:
            ap.error(f"--case {spec}: expected CASE:DX")
        times = {"base": [], "new": []}
        ratios = []
        for r in range(a.rounds):
            order = ["base", "new"] if r % 2 == 0 else ["new", "base"]
            got = {k: step_ns(a.base if k == "base" else a.new, case, dx, a.threads, a.steps) for k in order}
            for k in got:
                times[k].append(got[k])
            ratios.append(got["new"] / got["base"])
            print(f"  round {r + 1}: {case} base {got['base']:.1f} new {got['new']:.1f} ns", flush=True)
        mb, mn = statistics.median(times["base"]), statistics.median(times["new"])
        print(f"| {Path(case).stem} | {dx} | {mb:.1f} | {mn:.1f} | {statistics.median(ratios):.3f} "
              f"(rounds {min(ratios):.3f} to {max(ratios):.3f}) |", flush=True)


if __name__ == "__main__":
    main()
