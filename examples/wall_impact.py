"""Wall impact (cases/wall_impact.toml): a water slab hits the floor at 40 m/s.
At the case's c0 = 10 x the impact speed both wall models hold; at 5 x the
particles go through DBC walls first, and the run stops naming them.

    python examples/wall_impact.py [out_dir]
"""
import sys
from pathlib import Path

import sph

root = Path(sys.argv[1] if len(sys.argv) > 1 else "out/wall_impact")
for c0 in (400.0, 200.0):
    for walls in ("adami", "dbc"):
        out = root / f"c0_{c0:.0f}_{walls}"
        res = sph.run("cases/wall_impact.toml", out, overwrite=True,
                      overrides={"fluid.c0": c0, "physics.wall_model": walls})
        s = res.summary
        print(f"c0 = {c0:.0f} m/s, {walls} walls: {s['status']} after {s['steps']} steps"
              + (f"\n    {s['message']}" if s["status"] != "completed" else ""))
