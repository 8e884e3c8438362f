"""Tensile instability (cases/tensile.toml): still water under a uniform
-5 kPa in a closed box. The cubic spline clumps far more than the Wendland
kernel; a run warns once more than 1 % of the fluid is clumped.

    python examples/tensile.py [out_dir]
"""
import sys
from pathlib import Path

import sph

root = Path(sys.argv[1] if len(sys.argv) > 1 else "out/tensile")
for kernel in ("wendland", "cubic_spline"):
    res = sph.run("cases/tensile.toml", root / kernel, overwrite=True,
                  overrides={"physics.kernel": kernel})
    warned = [w for w in res.summary["warnings"] if w.startswith("tensile")]
    print(f"{kernel}: {res.summary['status']}; " + (warned[0][:160] + " ..." if warned else "no clumping warning"))
