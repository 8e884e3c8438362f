"""The rising bubble of Hysing et al. (2009), test case 2, against the
benchmark (a validation run, not in CI).

    python scripts/rising_bubble.py [out_root] [--dx 0.025,0.0167] [--end 3] [--reuse]

Runs cases/rising_bubble.toml at each dx to t = end and prints, for each, the
particles, wall time, the peak rise velocity and its time, and the centroid
height at t = 1, 2 and 3 with their errors against the MooNMD reference
(sph-methods.md F.5). Writes out_root/bubble.csv and out_root/bubble.png (rise
velocity and centroid against time, with the reference values), and
out_root/bubble_final.png (the particles at the end, air in red).
"""
import csv
import sys
from pathlib import Path

import numpy as np

import sph
import sph.plot

argv = sys.argv[1:]
opts = {a.split("=")[0]: a.split("=")[1] for a in argv if a.startswith("--") and "=" in a}
args = [a for a in argv if not a.startswith("--")]
reuse = "--reuse" in argv
root = Path(args[0] if args else "out/rising_bubble")
dxs = [float(x) for x in opts.get("--dx", "0.025,0.0167").split(",")]
end = float(opts.get("--end", "3"))
case = Path(__file__).resolve().parents[1] / "cases" / "rising_bubble.toml"
REF = {"v_max": 0.25022, "t_v_max": 0.7316, "yc": {1.0: 0.6871, 2.0: 0.9152, 3.0: 1.1376}}


def history(out):
    res = sph.Results(out)
    t, yc, vc = [], [], []
    for i in range(res.n_frames):
        f = res.frame(i)
        a = f["kind"] == 3
        vol = f["mass"][a] / f["density"][a]
        t.append(res.times[i])
        yc.append((f["position"][a, 1] * vol).sum() / vol.sum())
        vc.append((f["velocity"][a, 1] * vol).sum() / vol.sum())
    return np.array(t), np.array(yc), np.array(vc)


rows, curves = [], {}
root.mkdir(parents=True, exist_ok=True)
for dx in dxs:
    out = root / f"dx{dx}"
    if not (reuse and (out / "summary.json").exists()):
        sph.run(case, out, overrides={"resolution.dx": dx, "time.end": end,
                                      "output.frame_interval": 0.01}, overwrite=True)
    s = sph.Results(out).summary
    t, yc, vc = history(out)
    # Past the acoustic start-up (0.1 s), when the air's mean velocity spikes.
    late = t > 0.1
    k = int(np.flatnonzero(late)[np.argmax(vc[late])])
    row = dict(dx=dx, particles=s["particles"], steps=s["steps"], wall_s=round(s["wall_seconds"], 1),
               v_max=round(float(vc[k]), 4), v_max_err_pct=round(100 * (vc[k] / REF["v_max"] - 1), 1),
               t_v_max=round(float(t[k]), 3))
    for tr, yr in REF["yc"].items():
        if tr <= t[-1] + 1e-9:
            y = float(np.interp(tr, t, yc))
            row[f"yc_{tr:g}"] = round(y, 4)
            row[f"yc_{tr:g}_err_pct"] = round(100 * (y / yr - 1), 1)
    print(row, flush=True)
    rows.append(row)
    curves[dx] = (t, yc, vc)

keys = list(dict.fromkeys(k for r in rows for k in r))
with open(root / "bubble.csv", "w", newline="") as f:
    wr = csv.DictWriter(f, fieldnames=keys, restval="")
    wr.writeheader()
    wr.writerows(rows)
plt = sph.plot._plt()
fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
for dx, (t, yc, vc) in curves.items():
    a1.plot(t, vc, label=f"SPH dx = {dx}")
    a2.plot(t, yc, label=f"SPH dx = {dx}")
a1.plot([REF["t_v_max"]], [REF["v_max"]], "k*", ms=10, label="Hysing et al. peak")
a2.plot(list(REF["yc"]), list(REF["yc"].values()), "k*", ms=10, label="Hysing et al.")
a1.set_xlabel("t")
a1.set_ylabel("rise velocity")
a2.set_xlabel("t")
a2.set_ylabel("centroid y")
a1.legend()
a2.legend()
fig.tight_layout()
fig.savefig(root / "bubble.png", dpi=120)
f = sph.Results(root / f"dx{dxs[-1]}").frame(-1)
fig, ax = plt.subplots(figsize=(4, 7))
for k, c in ((0, "tab:blue"), (3, "tab:red"), (1, "0.5")):
    m = f["kind"] == k
    ax.scatter(f["position"][m, 0], f["position"][m, 1], s=1, c=c)
ax.set_aspect("equal")
fig.tight_layout()
fig.savefig(root / "bubble_final.png", dpi=120)
print(root / "bubble.png", root / "bubble_final.png")
