"""Why the probe force of the wedge exceeds its pair force (issue 3; a reported figure).

    python scripts/wedge_skin.py [out_root] [--figure docs/figures/wedge_skin.png]

Runs cases/wedge.toml (30 deg) at dx = 5 mm and 2.5 mm with a frame every
end/100 and averages the water's pressure by distance d from the wedge face
over x/c in [0.3, 0.7] (c the Wagner half-width) and t in [0.5 T, T]. The
first layer of water on the face (d < dx) carries a pressure above that of
the layers behind it; Shepard probes 0.5 dx into the water (run here with
body.probe_method = "shepard") read it, and the pair force, which moves the
water behind, does not. (The default linear-fit probes leave out the water
within 0.75 dx of the face.) Prints the profile, the excess of the first layer,
the two force coefficients and their gap, and draws the profiles.
"""
import argparse
from pathlib import Path

import numpy as np

import sph

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("out_root", nargs="?", type=Path, default=Path("out/wedge_skin"))
parser.add_argument("--figure", type=Path, help="PNG to draw")
args = parser.parse_args()
root, figure = args.out_root, args.figure

V, beta = 5.0, np.radians(30.0)
q = 0.5 * 1000.0 * V * V
normal = np.array([np.sin(beta), -np.cos(beta)])  # out of the right face, into the water
bins = np.arange(0.0, 6.01, 0.25)
profiles = {}
for dx in [0.005, 0.0025]:
    out = root / f"dx{dx * 1e3:g}mm"
    T = sph.check("cases/wedge.toml", {"resolution.dx": dx})["end"]
    r = sph.run("cases/wedge.toml", out,
                overrides={"resolution.dx": dx, "output.frame_interval": T / 100,
                           "body.probe_method": "shepard"}, overwrite=True)
    body = np.loadtxt(out / "body.csv", delimiter=",", skiprows=1)
    keel_t, keel_y = body[:, 0], body[:, 2]
    s, n = np.zeros(len(bins)), np.zeros(len(bins))
    for i, t in enumerate(r.times):
        if t < 0.5 * T:
            continue
        fr = r.frame(i)
        keel = np.array([body[0, 1], np.interp(t, keel_t, keel_y)])
        c = np.pi / 2 * V * t / np.tan(beta)
        rel = fr["position"] - keel
        d = rel @ normal / dx
        sel = (fr["kind"] == 0) & (rel[:, 0] > 0.3 * c) & (rel[:, 0] < 0.7 * c) & (d >= 0) & (d < bins[-1])
        k = np.digitize(d[sel], bins) - 1
        np.add.at(s, k, fr["pressure"][sel] / q)
        np.add.at(n, k, 1)
    cp = np.where(n > 0, s / np.maximum(n, 1), np.nan)
    profiles[dx] = cp
    t, fy, fp = body[:, 0], body[:, 6], body[:, 8]
    m = t >= 0.3 * T
    k_pair = (t[m] * fy[m]).sum() / (t[m] ** 2).sum() / (1000 * V ** 3)
    k_probe = (t[m] * fp[m]).sum() / (t[m] ** 2).sum() / (1000 * V ** 3)
    first = np.nanmean(cp[bins < 0.75])
    behind = np.nanmean(cp[(bins >= 1.0) & (bins < 3.0)])
    print(f"dx = {dx * 1e3:g} mm: first layer Cp {first:.2f}, layers behind (1 to 3 dx) {behind:.2f}: "
          f"excess {first / behind - 1:+.1%}; F/(rho V^3 t) pair {k_pair:.2f}, probes {k_probe:.2f} "
          f"(gap {k_probe / k_pair - 1:+.1%})", flush=True)

if figure:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    for dx, style in zip(profiles, ["C1o-", "C0s-"]):
        ax.plot(bins + 0.125, profiles[dx], style, ms=3, label=f"dx = {dx * 1e3:g} mm")
    ax.axvline(0.5, color="0.5", ls=":", lw=1)
    ax.text(0.55, ax.get_ylim()[0] + 0.05, "probes", color="0.4", fontsize=8)
    ax.set_xlabel("distance from the wedge face, d / dx")
    ax.set_ylabel("Cp, averaged over x/c in [0.3, 0.7], t in [0.5 T, T]")
    ax.set_title("The first layer of water on the face (30 deg wedge)")
    ax.legend()
    fig.tight_layout()
    figure.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(figure, dpi=130)
    print(f"figure: {figure}")
