"""Dam break (cases/dam_break.toml): run it and plot the surge front against the
experiments and Koshizuka & Oka's MPS.

    python examples/dam_break.py [out_dir]
"""
import sys

import sph
import sph.plot

out = sys.argv[1] if len(sys.argv) > 1 else "out/dam_break"
res = sph.run("cases/dam_break.toml", out, overwrite=True)
print(res.summary["status"], res.summary["wall_seconds"], "s")
print(sph.plot.front_history(out, f"{out}/front.png"))
print(sph.plot.pressure_field(out, f"{out}/pressure.png", frame=10))
