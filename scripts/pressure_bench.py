"""The pressure-quality benchmark of issue 27 (a reported figure, not a CI test).

    python3 scripts/pressure_bench.py OUT [--dx 0.005,0.0025] [--variants classic,riemann,...]
                                      [--deadrise 30] [--drop] [--threads 2] [--reuse]

Runs cases/wedge.toml (constant speed, g = 0) with each pair-term variant at
each dx and prints, for each run, the figures of the issue's target table:
- scatter: instantaneous probe Cp about its mean, std/mean over t in
  [0.3 T, T], in z/(V t) in [0.4, 0.5] (the peak) and in [-0.9, -0.4];
- the time-averaged peak Cp (bins of 0.1 in z/(V t) over [0.3 T, T]) and its
  position, against the similarity solution (6.93 at 30 deg, at 0.4243); the
  position also finer than the bins, as the vertex of a parabola through the
  profile in bins of 0.025 within 0.075 of its highest bin;
- the first water layer's pressure excess over the layers 1 to 3 dx behind
  it (frames every T/40 over [0.5 T, T], x/c in [0.3, 0.7]);
- the probe force against the pair force (F = k t fitted from the time the
  wetted width spans 20 dx), and the pair force's spread about its linear fit
  over [0.3 T, T] (std of fy - k t over the mean of fy);
- the cost per particle-step, as a ratio to the first variant's run at the
  same dx (one run each: the machines are noisy, so read it as +-10 %).
With --drop it also runs cases/wedge_drop.toml at the first dx and prints the
raw fy's std over 20-25 ms, its largest value and when, and the velocity
against the 2D reference (docs/validation.md, free bodies) to 25 ms.
Each line names the command that reproduces the run. Writes OUT/pressure_bench.csv.
Needs the `sph` Python module for the drop test's reference data
(`pip install ./crates/sph-py`, which scripts/test.sh does).
The probes read by the Shepard rule (0.5 dx into the water, no constants
chosen per case) unless a variant sets body.probe_method.
"""
import argparse
import csv
import json
import subprocess
from pathlib import Path

import h5py
import numpy as np

# Each variant spells out every key it depends on, so that it means the same
# whatever the shipped cases' defaults are (they are "riemann_shifting").
CLASSIC = {"physics.riemann": "false", "physics.shifting": "none", "physics.alpha": 0.02}
RIEMANN = {"physics.riemann": "true", "physics.alpha": 0, "physics.density_diffusion": "none"}
VARIANTS = {
    # the classic terms: Molteni diffusion on the wedge (g = 0), Fourtakas on
    # the drop test (g on), alpha 0.02 (the shipped cases' defaults before
    # issue 27)
    "classic": CLASSIC,
    "classic_linear_probes": {**CLASSIC, "body.probe_method": "linear"},
    # Riemann pair terms replace both the artificial viscosity and the diffusion
    "riemann": {**RIEMANN, "physics.shifting": "none"},
    "shifting": {**CLASSIC, "physics.shifting": "fickian"},
    "riemann_shifting": {**RIEMANN, "physics.shifting": "fickian"},
    # the shifted particles' density corrected by a Taylor step (Lind et al. 2012)
    "shifting_taylor": {**CLASSIC, "physics.shifting": "fickian", "physics.shifting_correction": "taylor"},
    "riemann_shifting_taylor": {**RIEMANN, "physics.shifting": "fickian", "physics.shifting_correction": "taylor"},
}
# Each of them in the symplectic scheme's one-pass form (issue 29), the same
# integrator with one neighbour loop a step: "classic_fused", ...
VARIANTS.update({f"{k}_fused": {**v, "time.scheme": "symplectic_fused"} for k, v in list(VARIANTS.items())})
CLASSIC_DIFFUSION = {"cases/wedge.toml": "molteni", "cases/wedge_drop.toml": "fourtakas"}
SIM_PEAK = {30.0: (6.93, 0.4243)}

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("out", type=Path)
parser.add_argument("--dx", default="0.005")
parser.add_argument("--variants", default=",".join(VARIANTS))
parser.add_argument("--deadrise", type=float, default=30.0)
parser.add_argument("--drop", action="store_true")
parser.add_argument("--threads", default="2")
parser.add_argument("--sph", default="target/release/sph")
parser.add_argument("--reuse", action="store_true", help="keep the runs that completed (their metrics are recomputed)")
parser.add_argument("--figure", type=Path, help="PNG: time-averaged Cp profiles of each variant at the last dx "
                    "(and, with --drop, the raw drop-test force histories)")
args = parser.parse_args()


def variant(name, case):
    """The overrides of a variant on a case (the classic diffusion is the case's own)."""
    ov = dict(VARIANTS[name])
    if ov.get("physics.shifting", "none") == "none":
        # (the drop case corrects its shifted densities)
        ov["physics.shifting_correction"] = "none"
    if ov["physics.riemann"] == "false":
        ov["physics.density_diffusion"] = CLASSIC_DIFFUSION[case]
    return ov


def run(case, out, ov):
    cmd = [args.sph, "run", case, "--out", str(out), "--overwrite", "--threads", args.threads]
    for k, v in ov.items():
        cmd += ["--set", f"{k}={v}"]
    done = out / "summary.json"
    if not (args.reuse and done.exists() and json.loads(done.read_text())["status"] == "completed"):
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return " ".join(cmd)


# Zhao, Faltinsen & Aarsnes (1996), from sph_core::reference::zhao1996: the
# measured velocity's times, the 2D reference velocity there, and the measured
# force per metre.
def zhao():
    import sph  # only the drop test needs the module

    return sph.zhao1996_drop()


def end_time(case, ov):
    """The run's end time, from `sph check`'s resolved scene."""
    cmd = [args.sph, "check", case] + sum((["--set", f"{k}={v}"] for k, v in ov.items()), [])
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    line = next(x for x in out.splitlines() if x.startswith("end time"))
    return float(line.split()[2])


def csv_rows(path):
    return np.loadtxt(path, delimiter=",", skiprows=1)


def first_layer_excess(out, dx, V, beta, T):
    normal = np.array([np.sin(beta), -np.cos(beta)])
    body = csv_rows(out / "body.csv")
    bins = np.arange(0.0, 4.01, 0.25)
    s, n = np.zeros(len(bins)), np.zeros(len(bins))
    with h5py.File(out / "results.h5") as f:
        for name in f["frames"]:
            fr = f["frames"][name]
            t = fr.attrs["time"]
            if t < 0.5 * T:
                continue
            keel = np.array([body[0, 1], np.interp(t, body[:, 0], body[:, 2])])
            c = np.pi / 2 * V * t / np.tan(beta)
            rel = fr["position"][:] - keel
            d = rel @ normal / dx
            kind = fr["kind"][:]
            sel = (kind == 0) & (rel[:, 0] > 0.3 * c) & (rel[:, 0] < 0.7 * c) & (d >= 0) & (d < bins[-1])
            k = np.digitize(d[sel], bins) - 1
            np.add.at(s, k, fr["pressure"][:][sel])
            np.add.at(n, k, 1)
    p = np.where(n > 0, s / np.maximum(n, 1), np.nan)
    first = np.nanmean(p[bins < 0.75])
    behind = np.nanmean(p[(bins >= 1.0) & (bins < 3.0)])
    return first / behind - 1.0


def wedge_metrics(out, dx, V, beta):
    d = csv_rows(out / "cp.csv")
    T = d[:, 0].max()
    sel = d[:, 0] >= 0.3 * T
    z, cp = d[:, 1], d[:, 2]

    def scatter(lo, hi):
        m = sel & (z >= lo) & (z < hi) & (cp != 0)
        return cp[m].std() / cp[m].mean()

    edges = np.arange(-1.0, 0.7 + 1e-9, 0.1)
    prof = [(0.5 * (a + b), cp[sel & (z >= a) & (z < b)].mean()) for a, b in zip(edges[:-1], edges[1:])]
    zp, cpp = max(prof, key=lambda p: p[1])
    # The peak's position finer than the bins: the vertex of a parabola
    # through the profile in bins of 0.025 within 0.075 of its highest bin.
    fine = np.arange(-1.0, 0.7 + 1e-9, 0.025)
    fz = 0.5 * (fine[:-1] + fine[1:])
    fcp = np.array([cp[sel & (z >= a) & (z < b)].mean() if (sel & (z >= a) & (z < b)).any() else np.nan
                    for a, b in zip(fine[:-1], fine[1:])])
    j = int(np.nanargmax(fcp))
    near = slice(max(j - 3, 0), j + 4)
    ok = np.isfinite(fcp[near])
    c2, c1, _ = np.polyfit(fz[near][ok], fcp[near][ok], 2)
    zfit = -c1 / (2 * c2) if c2 < 0 else fz[j]
    b = csv_rows(out / "body.csv")
    t, fy, fyp = b[:, 0], b[:, 6], b[:, 8]
    w = t >= 0.3 * T
    k = (fy[w] * t[w]).sum() / (t[w] ** 2).sum()
    spread = (fy[w] - k * t[w]).std() / fy[w].mean()
    kappa = np.pi / (2 * np.tan(beta))
    w20 = t >= 10.0 * dx / (kappa * V)
    kp20 = (fyp[w20] * t[w20]).sum() / (t[w20] ** 2).sum()
    k20 = (fy[w20] * t[w20]).sum() / (t[w20] ** 2).sum()
    s = json.loads((out / "summary.json").read_text())
    return dict(scatter_peak=scatter(0.4, 0.5), scatter_low=scatter(-0.9, -0.4), peak_cp=cpp, peak_z=zp, peak_z_fit=zfit,
                force_pair=k / (1000 * V ** 3), gap=kp20 / k20 - 1.0, spread=spread,
                ns_per_pstep=1e9 / float(s["particle_steps_per_second"]),
                steps=s.get("steps"), particles=s.get("particles"), wall_s=float(s["wall_seconds"])), T


def draw(rows):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    drops = [r for r in rows if "drop_fy_std" in r]
    fig, axes = plt.subplots(1, 2 if drops else 1, figsize=(12 if drops else 6.5, 4.5), squeeze=False)
    ax = axes[0][0]
    last = [r for r in rows if "peak_cp" in r]
    dx = last[-1]["dx_mm"]
    for r in (r for r in last if r["dx_mm"] == dx):
        out = Path(r["command"].split("--out ")[1].split()[0])
        d = csv_rows(out / "cp.csv")
        sel = d[:, 0] >= 0.3 * d[:, 0].max()
        e = np.arange(-1.0, 0.701, 0.05)
        z = 0.5 * (e[1:] + e[:-1])
        m = [d[sel & (d[:, 1] >= a) & (d[:, 1] < b), 2] for a, b in zip(e[:-1], e[1:])]
        ax.plot(z, [x.mean() if len(x) else np.nan for x in m], label=r["variant"])
    ax.plot([SIM_PEAK[30.0][1]], [SIM_PEAK[30.0][0]], "k*", ms=12, label="similarity peak")
    ax.set_xlabel("z / (V t)")
    ax.set_ylabel("Cp, time-averaged over [0.3 T, T]")
    ax.set_title(f"30 deg wedge, dx = {dx:g} mm (Shepard probes)")
    ax.legend(fontsize=8)
    if drops:
        ax = axes[0][1]
        for r in drops:
            out = Path(r["command"].split("--out ")[1].split()[0])
            b = csv_rows(out / "body.csv")
            ax.plot(b[:, 0] * 1e3, b[:, 6] / 1e3, lw=0.8, label=f"{r['variant']} (raw pair force)")
        ZHAO = zhao()
        ax.plot(ZHAO["t_f"] * 1e3, ZHAO["f"] / 1e3, "ko-", ms=3, label="measured (Zhao et al. 1996)")
        ax.set_xlabel("t (ms)")
        ax.set_ylabel("vertical force (kN/m)")
        ax.set_title(f"drop test, dx = {drops[0]['dx_mm']:g} mm")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.figure, dpi=110)
    print(args.figure)


def main():
    rows = []
    beta = np.radians(args.deadrise)
    V = 5.0
    peak_ref, z_ref = SIM_PEAK.get(args.deadrise, (float("nan"), float("nan")))
    for dx in [float(x) for x in args.dx.split(",")]:
        base_cost = None
        for name in args.variants.split(","):
            ov = {"resolution.dx": dx, "body.deadrise_deg": args.deadrise, "body.probe_method": "shepard"}
            ov.update(variant(name, "cases/wedge.toml"))
            # frames every T/40 for the first-layer profile
            out = args.out / f"wedge{args.deadrise:g}_dx{dx * 1e3:g}mm_{name}"
            ov["output.frame_interval"] = end_time("cases/wedge.toml", ov) / 40
            cmd = run("cases/wedge.toml", out, ov)
            m, T = wedge_metrics(out, dx, V, beta)
            m["first_layer"] = first_layer_excess(out, dx, V, beta, T)
            base_cost = base_cost or m["ns_per_pstep"]
            m["cost"] = m["ns_per_pstep"] / base_cost
            row = dict(variant=name, dx_mm=dx * 1e3, deadrise=args.deadrise,
                       peak_error_pct=100 * (m["peak_cp"] / peak_ref - 1), **m, command=cmd)
            rows.append(row)
            print(f"{name:22s} dx {dx * 1e3:4.2f} mm: scatter peak {100 * m['scatter_peak']:5.1f} %, "
                  f"low {100 * m['scatter_low']:4.1f} %; peak Cp {m['peak_cp']:.2f} at {m['peak_z']:.2f} "
                  f"({row['peak_error_pct']:+.1f} %), fitted position {m['peak_z_fit']:.3f}; first layer {100 * m['first_layer']:+.1f} %; "
                  f"probe/pair {100 * m['gap']:+.1f} %; F/(rho V^3 t) {m['force_pair']:.2f}; "
                  f"spread {100 * m['spread']:.1f} %; cost {m['cost']:.2f} ({m['wall_s']:.0f} s)", flush=True)
            print(f"    {cmd}", flush=True)
    if args.drop:
        ZHAO = zhao()
        dx = float(args.dx.split(",")[0])
        for name in args.variants.split(","):
            ov = {"resolution.dx": dx, "body.probe_method": "shepard"}
            ov.update(variant(name, "cases/wedge_drop.toml"))
            out = args.out / f"drop_dx{dx * 1e3:g}mm_{name}"
            cmd = run("cases/wedge_drop.toml", out, ov)
            b = csv_rows(out / "body.csv")
            t, vy, fy = b[:, 0], b[:, 4], b[:, 6]
            w = (t >= 0.020) & (t <= 0.025)
            i = np.argmax(fy)
            tv = ZHAO["t_v"][1:]
            dv = np.abs(np.interp(tv, t, -vy) - ZHAO["v_2d"][1:]).max()
            row = dict(variant=name, dx_mm=dx * 1e3, drop_fy_std=fy[w].std(), drop_fy_max=fy[i],
                       drop_fy_max_t=t[i], drop_dv_2d=dv, command=cmd)
            rows.append(row)
            print(f"drop {name:17s} dx {dx * 1e3:4.2f} mm: fy std 20-25 ms {fy[w].std() / 1e3:.1f} kN/m, "
                  f"max {fy[i] / 1e3:.1f} kN/m at {t[i] * 1e3:.1f} ms (measured 25.8 kN/m at 14.5 ms); "
                  f"velocity against 2D to 25 ms: {dv:.3f} m/s", flush=True)
            print(f"    {cmd}", flush=True)
    if args.figure:
        draw(rows)
    args.out.mkdir(parents=True, exist_ok=True)
    keys = sorted({k for r in rows for k in r}, key=lambda k: (k == "command", k))
    with open(args.out / "pressure_bench.csv", "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=keys)
        wr.writeheader()
        wr.writerows(rows)


main()
