"""Cavity closure behind a wedge driven down at constant speed, single- against
two-phase (a validation run, not in CI: about 12 minutes on two cores).

    python scripts/wedge_cavity.py [out_root] [--reuse]

Runs cases/wedge_cavity.toml (B = 0.1 m, V = 1 m/s, Fr = V / sqrt(g B) = 1.01,
dx = 4 mm) four ways: single-phase (air.enabled=false); two-phase with the air
layer of the case (0.4 m wide around the wedge's path); two-phase with air over
the whole sea; and two-phase with physical air (c = 343 m/s, B = 1.0e5 Pa) at
dx = 8 mm. For each it prints and writes to out_root/cavity.csv: particles,
steps, wall time, the closure time and depth (also in units of sqrt(B/g) and
B), the keel's depth then, the number of air particles trapped, the peak
pressure of the trapped air after closure, and the mean vertical force on the
wedge before and after closure. Writes out_root/cavity_pressure.png (trapped
air pressure, and the pressure of the water lining the cavity, against time)
and snapshots of the two-phase run before and after closure
(out_root/cavity_before.png, cavity_after.png: pressure in colour, velocity
arrows, water only) and of the single-phase run after closure. --reuse keeps
finished runs.
"""
import csv
import sys
from pathlib import Path

import numpy as np

import sph
import sph.plot
from sph.cavity import cavity_history, closure

args = [a for a in sys.argv[1:] if not a.startswith("--")]
reuse = "--reuse" in sys.argv
root = Path(args[0] if args else "out/wedge_cavity")
case = Path(__file__).resolve().parents[1] / "cases" / "wedge_cavity.toml"
runs = {  # name: (folder, overrides)
    "single-phase": ("single-phase", ["air.enabled=false"]),
    "two-phase": ("two-phase", []),
    "two-phase, air everywhere": ("air_everywhere", ["air.width=0.6"]),
    "two-phase, c_air = 343 m/s, dx = 8 mm": ("physical_air", ["air.c0=343", "resolution.dx=0.008"]),
}
B, g, rho_g = 0.1, 9.81, 1000 * 9.81
ts = np.sqrt(B / g)


def jet_speed(out, t_c, hist, dx):
    """The re-entrant jets: the fastest downward water on the symmetry plane
    between the lid and the closure point, over the 0.1 s after closure (m/s)."""
    res = sph.Results(out)
    x0 = float(res.case_dict()["body"]["keel"][0])
    best = 0.0
    for i in np.flatnonzero((res.times >= t_c) & (res.times <= t_c + 0.1)):
        f = res.frame(i)
        m = ((f["kind"] == 0) & (f["position"][:, 0] < x0 + 1.5 * dx)
             & (f["position"][:, 1] > hist["lid_y"][i]) & (f["position"][:, 1] < 0.8))
        if m.any():
            best = max(best, float(-f["velocity"][m, 1].min()))
    return best


def trapped_pressure(out, t_c, hist):
    """Mean pressure of the air trapped at closure (followed by id) per frame."""
    res = sph.Results(out)
    b = res.case_dict()["body"]
    x0 = float(b["keel"][0])
    i_c = int(np.argmin(np.abs(res.times - t_c)))
    f = res.frame(i_c)
    lid, yc = hist["lid_y"][i_c], hist["closure_y"][i_c]
    ids = np.flatnonzero((f["kind"] == 3) & (f["position"][:, 0] <= x0 + float(b["half_breadth"]))
                         & (f["position"][:, 1] > lid) & (f["position"][:, 1] < yc))
    if len(ids) == 0:
        return len(ids), np.array([]), np.array([])
    t = res.times[i_c:]
    p = np.array([res.frame(i)["pressure"][ids].mean() for i in range(i_c, res.n_frames)])
    return len(ids), t, p


rows, curves = [], {}
root.mkdir(parents=True, exist_ok=True)
for name, (folder, sets) in runs.items():
    out = root / folder
    if not (reuse and (out / "summary.json").exists()):
        sph.run(case, out, overrides=sets, overwrite=True)
    res = sph.Results(out)
    s = res.summary
    hist = cavity_history(out)
    c = closure(hist)
    m = res.motion
    row = dict(run=name, particles=s["particles"], air_particles=s.get("air_particles", 0),
               steps=s["steps"], wall_s=round(float(s["wall_seconds"]), 1), status=s["status"])
    if c is not None:
        t_c, y_c = c
        n, tp, pp = trapped_pressure(out, t_c, hist)
        keel = float(np.interp(t_c, m["t"], m["y"]))
        before = m["fy"][(m["t"] > 0.05) & (m["t"] < t_c)].mean()
        after = m["fy"][(m["t"] >= t_c) & (m["t"] < t_c + 0.1)].mean()
        sealed = hist["sealed"].astype(bool)
        lining = hist["lining_pressure"][sealed]
        dx = float(res.case_dict()["resolution"]["dx"])
        row.update(jet_speed_m_s=round(jet_speed(out, t_c, hist, dx), 2))
        row.update(closure_t=round(t_c, 3), closure_t_over_sqrt_B_g=round(t_c / ts, 2),
                   closure_depth_m=round(0.8 - y_c, 4), closure_depth_over_B=round((0.8 - y_c) / B, 2),
                   keel_depth_over_B=round((0.8 - keel) / B, 2), trapped_air=n,
                   peak_air_pressure_Pa=round(float(pp.max()), 1) if len(pp) else "",
                   peak_over_rho_g_dc=round(float(pp.max()) / (rho_g * (0.8 - y_c)), 2) if len(pp) else "",
                   lining_pressure_sealed_Pa=round(float(np.nanmean(lining)), 1),
                   force_before_N_per_m=round(float(before), 1), force_after_N_per_m=round(float(after), 1))
        curves[name] = (tp, pp, hist["t"][sealed], lining)
    print(row, flush=True)
    rows.append(row)

keys = list(dict.fromkeys(k for r in rows for k in r))
with open(root / "cavity.csv", "w", newline="") as f:
    wr = csv.DictWriter(f, fieldnames=keys, restval="")
    wr.writeheader()
    wr.writerows(rows)
base = rows[0]["wall_s"]
for r in rows[1:]:
    print(f"cost {r['run']}: {r['wall_s'] / base:.2f} x single-phase ({r['particles']} particles)")

plt = sph.plot._plt()
fig, ax = plt.subplots(figsize=(7, 4))
for name, (tp, pp, tl, pl) in curves.items():
    if len(pp):
        ax.plot(tp / ts, pp / (rho_g * B), "-o", ms=3, label=f"{name}: trapped air")
    ax.plot(tl / ts, pl / (rho_g * B), ":", label=f"{name}: water lining the cavity")
ax.axhline(0, color="k", lw=0.5)
ax.set_xlabel("t / sqrt(B/g)")
ax.set_ylabel("pressure / (rho_w g B)")
ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(root / "cavity_pressure.png", dpi=120)
print(root / "cavity_pressure.png")
two = root / "two-phase"
res = sph.Results(two)
t_c = closure(cavity_history(two))[0]
for label, tt in (("before", t_c - 0.04), ("after", t_c + 0.04)):
    i = int(np.argmin(np.abs(res.times - tt)))
    print(sph.plot.pressure_field(two, root / f"cavity_{label}.png", frame=i, window=0.2))
res1 = sph.Results(root / "single-phase")
i = int(np.argmin(np.abs(res1.times - (t_c + 0.04))))
print(sph.plot.pressure_field(root / "single-phase", root / "cavity_after_single.png", frame=i, window=0.2))
