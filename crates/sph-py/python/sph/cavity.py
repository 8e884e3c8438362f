"""The air cavity behind a submerged body (cases/wedge_cavity.toml).

``cavity_history(out_dir)`` finds, in each frame of a run with a body and a
symmetry plane, whether water has closed over the body (on the plane, the
lowest water above the lid is more than 2 dx above it and below the undisturbed
surface), where, and the mean pressure of the air in the sealed cavity and of
the water lining it. The detection itself is in Rust
(``sph_core::postprocess::cavity``), shared with the Rust tests.
"""
from typing import Dict

import numpy as np

from . import Results, _core


def body_top(body: dict) -> float:
    """Height of a wedge's lid above its keel: the knuckle rise plus the sides
    (at least the body's particle layers, as the solver builds it)."""
    hb = float(body["half_breadth"])
    rise = hb * np.tan(np.radians(float(body["deadrise_deg"])))
    return rise + float(body.get("side_height", 0.0))


def cavity_history(out_dir) -> Dict[str, np.ndarray]:
    """Per frame: t, keel_y, lid_y, sealed, closure_y, air_pressure,
    air_particles, lining_pressure (NaN where there is none)."""
    res = Results(out_dir)
    case = res.case_dict()
    b = case["body"]
    dx = float(case["resolution"]["dx"])
    h = dx * float(case["resolution"].get("h_over_dx", 1.3))
    kernel = case.get("physics", {}).get("kernel", "wendland")
    x0 = float(case.get("symmetry", {}).get("x", b["keel"][0]))
    water_top = max(float(w["y"][1]) for w in case["water"])
    motion = res.motion
    top = body_top(b)
    rows = []
    for i, t in enumerate(res.times):
        f = res.frame(i)
        keel_y = float(np.interp(t, motion["t"], motion["y"]))
        c = _core.cavity(f["position"], f["kind"], f["pressure"], f["mass"] / f["density"],
                         x0, keel_y + top, float(b["half_breadth"]), water_top, dx, h, kernel)
        rows.append((t, keel_y, keel_y + top, c["sealed"], c["closure_y"], c["air_pressure"],
                     c["air_particles"], c["lining_pressure"]))
    names = ("t", "keel_y", "lid_y", "sealed", "closure_y", "air_pressure", "air_particles",
             "lining_pressure")
    return {n: np.array([r[k] for r in rows]) for k, n in enumerate(names)}


def closure(hist: Dict[str, np.ndarray], persist: int = 3):
    """The closure: the first frame from which the cavity stays sealed for
    `persist` frames (spray landing over the lid seals it for a frame or two
    before the cavity walls meet), as (time, closure height); None if never."""
    s = np.asarray(hist["sealed"], bool)
    for k in range(len(s) - persist + 1):
        if s[k:k + persist].all():
            return float(hist["t"][k]), float(hist["closure_y"][k])
    return None
