"""Wedge entry (cases/wedge.toml): run it and draw its figures (docs/validation.md).

    python examples/wedge.py [out_dir]
"""
import sys

import sph
import sph.plot

out = sys.argv[1] if len(sys.argv) > 1 else "out/wedge"
res = sph.run("cases/wedge.toml", out, overwrite=True)
print(res.summary["status"], res.summary["wall_seconds"], "s")
print(sph.plot.cp_profile(out, f"{out}/cp.png"))
print(sph.plot.pressure_field(out, f"{out}/pressure.png"))
print(sph.plot.body_history(out, f"{out}/force.png"))
