"""Reflection of a cylindrical pulse at 30 and 60 deg incidence (issue 4; a
reported figure, not a CI test).

    python scripts/oblique_reflection.py [out_root]

For each angle theta, a Gaussian pulse (1 kPa, w = 12 cm, dx = 2 cm, c0 = 50 m/s)
starts a distance d from the right-hand boundary of a 3 m x 4 m box of still
water; a probe at the same distance, offset 2 d tan(theta) along the boundary,
sees the direct wave and, later, the wave reflected at incidence theta. The
right boundary is a rigid wall or a damping zone; the other sides are damping
zones in every run. A reference run in a 6 m wide box gives the signal without
reflection in the window, and the amplitude after the reflected path's length.
R = max |p - p_ref| over the reflected arrival (+- 6 ms) / that amplitude.
"""
import math
import sys
from pathlib import Path

import numpy as np

import sph

root = Path(sys.argv[1] if len(sys.argv) > 1 else "out/oblique")
c0, H = 50.0, 4.0


def run(name, width, src, probes, right):
    zones = ['{side="left"}', '{side="top"}', '{side="bottom"}'] + (['{side="right"}'] if right == "zone" else [])
    ov = [
        f"tank.width={width}", f"tank.height={H}", f"water.0.x=[0,{width}]", f"water.0.y=[0,{H}]",
        "resolution.dx=0.02", "pulse.shape=cylinder", f"pulse.center=[{src[0]},{src[1]}]", "pulse.width=0.12",
        f"damping=[{','.join(zones)}]", "time.end=0.065", "output.frame_interval=0.065",
        f"output.probes=[{','.join(f'[{x},{y}]' for x, y in probes)}]",
    ]
    out = root / name
    sph.run("cases/pulse.toml", out, overrides=ov, overwrite=True)
    return np.loadtxt(out / "probes.csv", delimiter=",", skiprows=1)


for theta, d in [(30.0, 1.0), (60.0, 0.6)]:
    th = math.radians(theta)
    s = 2 * d * math.tan(th)
    xs = 3.0 - d
    src, probe = (xs, H / 2 - s / 2), (xs, H / 2 + s / 2)
    path = 2 * d / math.cos(th)
    t_refl = path / c0
    ref = run(f"ref{theta:g}", 6.0, src, [probe, (xs + path, src[1])], "zone")
    amp = np.abs(ref[:, 2]).max()
    res = {}
    zone_width = 20 * 1.3 * 0.02  # the default, 20 h
    for right in ["wall", "zone"]:
        width = 3.0 if right == "wall" else 3.0 + zone_width
        p = run(f"{right}{theta:g}", width, src, [probe], right)
        m = np.abs(p[:, 0] - t_refl) < 0.006
        res[right] = np.abs(p[m, 1] - np.interp(p[m, 0], ref[:, 0], ref[:, 1])).max() / amp
    print(f"theta {theta:g} deg: reflected arrival {1e3 * t_refl:.1f} ms, "
          f"R wall {res['wall']:.3f}, R damping zone {res['zone']:.3f}", flush=True)
