"""Wedge entry (cases/wedge.toml): run it and draw its figures (docs/validation.md).

    python examples/wedge.py [out_dir] [--movie]

With --movie it also writes OUT/wedge.gif (or OUT/wedge.mp4 where ffmpeg is
installed): the pressure field of every frame, the half domain mirrored.
"""
import shutil
import sys

import sph
import sph.plot

args = [a for a in sys.argv[1:] if a != "--movie"]
out = args[0] if args else "out/wedge"
res = sph.run("cases/wedge.toml", out, overwrite=True)
print(res.summary["status"], res.summary["wall_seconds"], "s")
print(sph.plot.cp_profile(out, f"{out}/cp.png"))
print(sph.plot.pressure_field(out, f"{out}/pressure.png"))
print(sph.plot.body_history(out, f"{out}/force.png"))
if "--movie" in sys.argv:
    movie = f"{out}/wedge.mp4" if shutil.which("ffmpeg") else f"{out}/wedge.gif"
    print(sph.plot.animate(out, movie))
