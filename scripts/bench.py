"""Speed and scaling (issue 10): run `sph bench` over particle counts and thread
counts for the dam break and the wedge, then chart the result.

    python scripts/bench.py [out_dir] [--max N] [--steps S] [--figures DIR]

For each scene at about 1e4, 1e5, 1e6 and 4e6 particles (up to --max) and each
thread count from 1 to the cores available, `sph bench` times a whole step and,
separately, the neighbour search, the interaction passes and the bare kernel
sum as a gather and over the half stencil of the default pair loop (medians of
--steps rounds, each a step and each piece once, after 20 warm-up steps). Writes
out_dir/<scene>.csv, and to --figures (default out_dir):
  bench_cost.png     ns per particle-step against particle count, per piece;
  bench_scaling.png  speedup and parallel efficiency against threads (as the
                     seed paper's Fig. 3), one line per particle count.
Prints a markdown table of the rows. The 4e6 points take a few minutes each.
"""
import argparse
import csv
import os
import subprocess
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
# Water areas (m^2) of the shipped scenes at any dx: n_fluid = area / dx^2.
SCENES = {"dam_break": 2.0, "wedge": 0.36}


def sph_binary():
    subprocess.run(["cargo", "build", "--release", "--locked", "-p", "sph-cli"], cwd=ROOT, check=True)
    return ROOT / "target" / "release" / "sph"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", nargs="?", default="out/bench")
    ap.add_argument("--max", type=float, default=4e6, help="largest particle count (default 4e6)")
    ap.add_argument("--steps", type=int, default=10, help="timed repetitions per point (default 10)")
    ap.add_argument("--figures", default=None, help="where the PNGs go (default: out)")
    ap.add_argument("--plot-only", action="store_true", help="chart the CSVs already in out")
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    figs = Path(a.figures) if a.figures else out
    figs.mkdir(parents=True, exist_ok=True)
    sph = None if a.plot_only else sph_binary()
    cores = os.cpu_count() or 1
    rows = []
    for scene, area in SCENES.items():
        counts = [n for n in (1e4, 1e5, 1e6, 4e6) if n <= a.max]
        dxs = ",".join(f"{(area / n) ** 0.5:.6g}" for n in counts)
        path = out / f"{scene}.csv"
        if a.plot_only:
            with open(path) as f:
                rows += list(csv.DictReader(f))
            continue
        subprocess.run(
            [str(sph), "bench", str(ROOT / "cases" / f"{scene}.toml"), "--dx", dxs,
             "--threads", ",".join(str(t) for t in range(1, cores + 1)),
             "--steps", str(a.steps), "--warmup", "20", "--out", str(path)],
            check=True,
        )
        with open(path) as f:
            rows += list(csv.DictReader(f))
    for r in rows:
        for k, v in r.items():
            if k != "case":
                r[k] = float(v)
    chart_cost(rows, figs / "bench_cost.png")
    chart_scaling(rows, figs / "bench_scaling.png")
    table(rows)


def chart_cost(rows, path):
    fig, axes = plt.subplots(1, len(SCENES), figsize=(11, 4.2), sharey=True)
    for ax, scene in zip(axes, SCENES):
        for key, label, marker, colour in [
            ("step_ns", "whole step", "o", "C0"),
            ("interactions_ns", "interaction passes", "s", "C2"),
            ("bare_ns", "bare kernel sum", "^", "C4"),
            ("bare_half_ns", "bare sum, each pair once", "<", "C5"),
            ("search_ns", "neighbour search", "v", "C3"),
        ]:
            for t in sorted({r["threads"] for r in rows}):
                pts = sorted((r["particles"], r[key]) for r in rows if r["case"] == scene and r["threads"] == t)
                if pts:
                    ax.plot(*zip(*pts), marker=marker, color=colour, ls="-" if t == 1 else "--",
                            label=f"{label}, {t:.0f} thread{'s' if t > 1 else ''}",
                            alpha=1.0 if t == 1 else 0.6)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(scene.replace("_", " "))
        ax.set_xlabel("particles")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("wall time per particle-step (ns)")
    axes[0].legend(fontsize=7, ncol=2, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    print(f"-> {path}")


def chart_scaling(rows, path):
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    tmax = max(r["threads"] for r in rows)
    for scene, marker in zip(SCENES, "os"):
        for n in sorted({r["particles"] for r in rows if r["case"] == scene}):
            pts = {r["threads"]: r["step_ns"] for r in rows if r["case"] == scene and r["particles"] == n}
            if 1.0 not in pts:
                continue
            ts = sorted(pts)
            speed = [pts[1.0] / pts[t] for t in ts]
            a1.plot(ts, speed, marker + "-", label=f"{scene.replace('_', ' ')}, {n:.2g}")
            a2.plot(ts, [s / t for s, t in zip(speed, ts)], marker + "-")
    a1.plot([1, tmax], [1, tmax], "k:", label="ideal")
    a1.set_xlabel("threads")
    a1.set_ylabel("speedup of a step")
    a1.legend(fontsize=7)
    a2.axhline(0.9, color="k", ls=":", label="target 0.9")
    a2.set_xlabel("threads")
    a2.set_ylabel("parallel efficiency")
    a2.set_ylim(0, 1.1)
    a2.legend(fontsize=7)
    for ax in (a1, a2):
        ax.grid(True, alpha=0.3)
        ax.set_xticks(range(1, int(tmax) + 1))
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    print(f"-> {path}")


def table(rows):
    one = {(r["case"], r["particles"]): r["step_ns"] for r in rows if r["threads"] == 1}
    # Karp-Flatt: the serial fraction e = (1/S - 1/p) / (1 - 1/p) that explains
    # the measured speedup S on p threads (it also counts memory-bandwidth limits).
    print("| scene | particles | threads | ns/particle-step | particle-steps/s per core | speedup | efficiency | "
          "Karp-Flatt serial fraction | step / bare | step / half bare | search ns | bytes/particle |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in sorted(rows, key=lambda r: (r["case"], r["particles"], r["threads"])):
        base = one.get((r["case"], r["particles"]))
        s = base / r["step_ns"] if base else float("nan")
        p = r["threads"]
        kf = f"{(1 / s - 1 / p) / (1 - 1 / p):.3f}" if p > 1 else "-"
        print(f"| {r['case']} | {r['particles']:.0f} | {p:.0f} | {r['step_ns']:.0f} | {r['per_core']:.3g} | "
              f"{s:.2f} | {s / p:.2f} | {kf} | {r['step_over_bare']:.2f} | {r['step_over_bare_half']:.2f} | "
              f"{r['search_ns']:.1f} | "
              f"{r['heap_bytes_per_particle']:.0f} |")


if __name__ == "__main__":
    main()
