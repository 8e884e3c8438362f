"""Figures of a run, drawn with matplotlib (an optional dependency).

>>> import sph.plot
>>> sph.plot.cp_profile("out/wedge", "out/wedge/cp.png")
>>> sph.plot.pressure_field("out/wedge", "out/wedge/pressure.png")
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import numpy as np

from . import Results, read_cp, wedge_cp, wedge_reference, zhao1996_drop


def _plt():
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover - depends on the machine
        raise ImportError("sph.plot needs matplotlib: pip install matplotlib") from e
    return plt


def _case(res: Results) -> dict:
    try:
        import tomllib
    except ImportError:  # Python < 3.11
        import tomli as tomllib
    return tomllib.loads(res.case)


def _deadrise(res: Results) -> float:
    return float(_case(res)["body"]["deadrise_deg"])


def cp_profile(out_dir, png, t_from: float = 0.3, bin_width: float = 0.05) -> Path:
    """Cp against z/(V t) on the wedge face: every probe sample with t >= t_from x
    the run time (grey), their bin averages (black), and the references: linear
    Wagner, Wagner with the quadratic term, modified Logvinovich, and (30 deg) the
    similarity solution's peak. Returns the PNG path."""
    plt = _plt()
    res = Results(out_dir)
    beta = _deadrise(res)
    d = read_cp(out_dir)
    sel = d[:, 0] >= t_from * d[:, 0].max()
    z, cp = d[sel, 1], d[sel, 2]
    edges = np.arange(-1.0, 0.75 + 1e-9, bin_width)
    centres, means = [], []
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = (z >= lo) & (z < hi)
        if m.any():
            centres.append(0.5 * (lo + hi))
            means.append(cp[m].mean())
    zz = np.linspace(-0.999, np.pi / 2 - 1 - 1e-3, 400)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(z, cp, ".", color="0.8", ms=2, label="probe samples")
    ax.plot(centres, means, "k-o", ms=3, label="SPH, time-averaged")
    for model, style, name in [
        ("wagner", "--", "linear Wagner"),
        ("outer_quadratic", "-.", "Wagner + quadratic term"),
        ("mlm", ":", "modified Logvinovich"),
    ]:
        ax.plot(zz, [wedge_cp(model, beta, x) for x in zz], style, label=name)
    ref = wedge_reference(beta)
    ax.axhline(ref["cp_max_jet_root"], color="0.5", lw=0.8, label="jet-root bound $\\kappa^2$")
    if "similarity_peak" in ref:
        zp, cpp = ref["similarity_peak"]
        ax.plot([zp], [cpp], "r*", ms=12, label="similarity peak (Zhao & Faltinsen)")
    ax.set_xlim(-1, 0.75)
    ax.set_ylim(0, 1.6 * ref["cp_max_jet_root"])
    ax.set_xlabel("z / (V t)")
    ax.set_ylabel("Cp = p / (rho V^2 / 2)")
    ax.set_title(f"Wedge entry, deadrise {beta:g} deg")
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return Path(png)


def pressure_field(out_dir, png, frame: int = -1, water_only: bool = True, arrows: bool = True,
                   window: Optional[float] = None) -> Path:
    """The pressure field of one frame (last by default) with the body outline
    and velocity arrows; around the body when there is one (half-width `window`,
    default 1.5 x the half-breadth)."""
    plt = _plt()
    res = Results(out_dir)
    i = frame if frame >= 0 else res.n_frames + frame
    f = res.frame(i)
    pos, p, kind, vel = f["position"], f["pressure"], f["kind"], f["velocity"]
    body = res.body
    fig, ax = plt.subplots(figsize=(8, 5))
    sel = np.ones(len(p), bool)
    keel, w = None, None
    if body is not None:
        hb = float(_case(res)["body"]["half_breadth"])
        keel = body["keel"][np.argmin(np.abs(body["time"] - res.times[i]))]
        w = window or 1.5 * hb
        sel = (np.abs(pos[:, 0] - keel[0]) < w) & (pos[:, 1] > keel[1] - w)
    sym = _case(res).get("symmetry", {})
    if sym.get("enabled"):
        # A half-domain run: draw its mirror image too, so the figure shows the scene.
        x0 = sym.get("x", body["keel"][0][0] if body is not None else 0.0)
        mir = pos.copy()
        mir[:, 0] = 2 * x0 - mir[:, 0]
        vm = vel.copy()
        vm[:, 0] = -vm[:, 0]
        pos, vel = np.vstack([pos, mir]), np.vstack([vel, vm])
        p, kind, sel = np.concatenate([p, p]), np.concatenate([kind, kind]), np.concatenate([sel, sel])
        if body is not None:
            sel &= (np.abs(pos[:, 0] - keel[0]) < w) & (pos[:, 1] > keel[1] - w)
    fl = sel & (kind == 0)
    # Robust colour limits: a few splash particles should not set the scale.
    lo, hi = np.percentile(p[fl], [1, 99]) if fl.any() else (0.0, 1.0)
    sc = ax.scatter(pos[fl, 0], pos[fl, 1], c=p[fl], s=2, cmap="viridis", vmin=lo, vmax=hi)
    fig.colorbar(sc, ax=ax, label="pressure (Pa)")
    if not water_only:
        so = sel & (kind != 0)
        ax.scatter(pos[so, 0], pos[so, 1], c="0.6", s=1)
    bo = sel & (kind == 2)
    ax.scatter(pos[bo, 0], pos[bo, 1], c="k", s=1, label="body")
    if arrows:
        step = max(1, fl.sum() // 1500)
        idx = np.flatnonzero(fl)[::step]
        ax.quiver(pos[idx, 0], pos[idx, 1], vel[idx, 0], vel[idx, 1], color="w", width=0.002)
    ax.set_aspect("equal")
    ax.set_title(f"t = {res.times[i]:.5f} s")
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return Path(png)


def body_history(out_dir, png) -> Path:
    """The body's vertical force per metre (pair forces and probe integral) and
    vertical velocity against time, from body.csv."""
    plt = _plt()
    d = np.loadtxt(Path(out_dir) / "body.csv", delimiter=",", skiprows=1, ndmin=2)
    t, vy, fy, fyp = d[:, 0], d[:, 4], d[:, 6], d[:, 8]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    a1.plot(t * 1e3, fy / 1e3, label="SPH pair forces")
    a1.plot(t * 1e3, fyp / 1e3, label="probe pressure integral", alpha=0.8)
    a1.set_ylabel("vertical force (kN/m)")
    a1.legend(fontsize=8)
    a2.plot(t * 1e3, -vy)
    a2.set_ylabel("downward velocity (m/s)")
    a2.set_xlabel("t (ms)")
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return Path(png)


def gauges(out_dir, png) -> Path:
    """The pressure at each body gauge (gauges.csv) against time, labelled by
    the gauge's distance along the surface from the keel (``body.gauges``)."""
    plt = _plt()
    res = Results(out_dir)
    g = res.gauges
    if g is None:
        raise ValueError(f"{out_dir}: no gauges.csv (the case sets no body.gauges)")
    where = _case(res).get("body", {}).get("gauges", [])
    fig, ax = plt.subplots(figsize=(7, 4))
    for k, name in enumerate(n for n in g if n != "t"):
        s = f"s = {where[k] * 1e3:.0f} mm" if k < len(where) else name
        ax.plot(g["t"] * 1e3, g[name] / 1e3, label=s)
    ax.set_xlabel("t (ms)")
    ax.set_ylabel("gauge pressure (kPa)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return Path(png)


def drop_history(runs, png) -> Path:
    """Velocity and vertical force per metre of free-falling wedges against the
    Zhao, Faltinsen & Aarsnes (1996) drop test. ``runs`` maps a label to an
    output folder (e.g. one per resolution)."""
    plt = _plt()
    z = zhao1996_drop()
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 7), sharex=True)
    for label, out in runs.items():
        m = Results(out).motion
        a1.plot(m["t"] * 1e3, -m["vy"], label=label)
        a2.plot(m["t"] * 1e3, m["fy"] / 1e3, label=label, lw=0.8)
    a1.plot(z["t_v"] * 1e3, z["v"], "ks", label="experiment (rig velocity)")
    a1.plot(z["t_v"] * 1e3, z["v_2d"], "k^--", mfc="none",
            label="2D body under the measured section force")
    a1.set_ylabel("downward velocity (m/s)")
    a1.legend(fontsize=8)
    a2.plot(z["t_f"] * 1e3, z["f"] / 1e3, "ks", label="experiment (section force / 0.2 m)")
    a2.plot(z["t_f"] * 1e3, z["f_2d"] / 1e3, "k^--", mfc="none", label="Zhao et al., nonlinear 2D")
    a2.set_ylabel("vertical force (kN/m)")
    a2.set_xlabel("t (ms)")
    a2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return Path(png)


def front_history(out_dir, png, width: float = 1.0) -> Path:
    """Dam-break surge front x/a against t sqrt(2 g / a) (a = column width), with
    the Koshizuka & Oka (1996) and Martin & Moyce (1952) data."""
    plt = _plt()
    res = Results(out_dir)
    g = 9.81
    T, Z = [], []
    for i in range(res.n_frames):
        f = res.frame(i)
        x = f["position"][f["kind"] == 0, 0]
        T.append(res.times[i] * np.sqrt(2 * g / width))
        Z.append((x.max() + 0.5 * res.attrs["dx"]) / width)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(T, Z, "k-", label="SPH")
    ax.plot([0.381, 0.769, 1.153, 1.537, 1.935, 2.323, 2.719, 3.096],
            [1.111, 1.252, 1.505, 1.892, 2.241, 2.615, 3.003, 3.624], "s", label="Koshizuka & Oka, experiment")
    ax.plot([0.416, 0.778, 1.226, 1.536, 2.043, 2.278, 2.604, 2.943],
            [1.091, 1.351, 1.771, 2.100, 2.707, 3.004, 3.481, 3.997], "^", label="Koshizuka & Oka, MPS")
    ax.plot([0.832, 1.219, 1.997, 2.547, 3.345], [1.217, 1.474, 2.292, 2.995, 4.134], "o",
            label="Martin & Moyce, experiment")
    ax.set_xlabel("T = t sqrt(2 g / a)")
    ax.set_ylabel("Z = x / a")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return Path(png)
