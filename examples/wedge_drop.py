"""Free-falling wedge (cases/wedge_drop.toml): run the drop test and draw its
velocity and force against the experiment, and the flow after it separates at
the knuckles.

    python examples/wedge_drop.py [out_dir]
"""
import sys

import sph
import sph.plot

out = sys.argv[1] if len(sys.argv) > 1 else "out/wedge_drop_run"
res = sph.run("cases/wedge_drop.toml", out, overwrite=True)
print(res.summary["status"], res.summary["wall_seconds"], "s")
m = res.motion
print(f"velocity at the end: {-m['vy'][-1]:.3f} m/s (entry {sph.zhao1996_drop()['speed']} m/s)")
print(sph.plot.drop_history({"SPH": out}, f"{out}/drop_history.png"))
print(sph.plot.pressure_field(out, f"{out}/pressure.png", frame=8, window=0.45))
