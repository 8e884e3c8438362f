"""The wedge's Pareto chart with and without resolution levels (issue 28).

    python scripts/levels_pareto.py [out_root] [--dx 0.005,0.0035,0.0025] [--threads 2]

Sweeps cases/wedge.toml and cases/wedge_varres.toml over the same finest
spacings with `python -m sph.sweep` (each point in its own child process;
finished points are not redone), then draws both on one chart of the
time-averaged peak-Cp error against the similarity solution (Zhao &
Faltinsen's 6.93, as sph.sweep measures it) over wall time, each with its
Pareto front, into OUT/wedge_levels_pareto.png, and prints the table.
"""
import argparse
import csv
import subprocess
import sys
from pathlib import Path

from sph.plot import _plt
from sph.sweep import pareto

ROOT = Path(__file__).resolve().parents[1]
ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("out_root", nargs="?", type=Path, default=Path("out/levels_pareto"))
ap.add_argument("--dx", default="0.005,0.0035,0.0025")
ap.add_argument("--threads", type=int, default=2)
a = ap.parse_args()

series = {"uniform (cases/wedge.toml)": "wedge", "levels (cases/wedge_varres.toml)": "wedge_varres"}
rows = {}
for label, case in series.items():
    out = a.out_root / case
    subprocess.run([sys.executable, "-m", "sph.sweep", str(ROOT / "cases" / f"{case}.toml"),
                    "--out", str(out), "--threads", str(a.threads),
                    "--grid", f"resolution.dx={a.dx}"], check=True)
    with open(out / "sweep.csv") as f:
        rows[label] = [r for r in csv.DictReader(f) if r["status"] == "completed"]

plt = _plt()
fig, ax = plt.subplots(figsize=(7, 4.8))
print("| run | finest dx (mm) | wall (s) | peak Cp | error against 6.93 | F/(rho V^3 t) |")
print("|---|---|---|---|---|---|")
for (label, rs), colour in zip(rows.items(), ["C0", "C3"]):
    pts = [(float(r["wall_s"]), float(r["peak_cp_err"])) for r in rs]
    front = sorted(pareto(pts), key=lambda i: pts[i][0])
    ax.plot([p[0] for p in pts], [100 * p[1] for p in pts], "o", color=colour, alpha=0.5)
    ax.plot([pts[i][0] for i in front], [100 * pts[i][1] for i in front], "o-", color=colour,
            label=label)
    for r, p in zip(rs, pts):
        dx = 1000 * float(r["resolution.dx"])
        ax.annotate(f"{dx:g} mm", (p[0], 100 * p[1]), fontsize=7, xytext=(3, 3),
                    textcoords="offset points", color=colour)
        print(f"| {label} | {dx:g} | {p[0]:.1f} | {float(r['peak_cp']):.3f} | "
              f"{100 * p[1]:.1f} % | {float(r['force_coef']):.2f} |")
ax.set_xscale("log")
ax.set_xlabel(f"wall time (s, {a.threads} threads)")
ax.set_ylabel("peak Cp error against the similarity solution (%)")
ax.set_title("30 deg wedge: accuracy against cost, uniform and with resolution levels", fontsize=9)
ax.legend(fontsize=8)
fig.tight_layout()
png = a.out_root / "wedge_levels_pareto.png"
fig.savefig(png, dpi=130)
print(png)
