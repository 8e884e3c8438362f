"""Floating wedge (cases/wedge_float.toml): release it 2 cm too deep and plot
its heave as it oscillates and settles.

    python examples/wedge_float.py [out_dir]
"""
import sys

import sph
import sph.plot

out = sys.argv[1] if len(sys.argv) > 1 else "out/wedge_float"
res = sph.run("cases/wedge_float.toml", out, overrides={"body.keel": [0.8, 0.30]}, overwrite=True)
m = res.motion
print(res.summary["status"], res.summary["wall_seconds"], "s;",
      f"keel from 0.300 m to {m['y'][-1]:.4f} m (equilibrium 0.316 m after the level drops)")
print(sph.plot.body_history(out, f"{out}/heave.png"))
