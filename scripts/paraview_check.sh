#!/usr/bin/env bash
# results.xdmf opened by the real ParaView (Debian's, headless under Xvfb):
# every frame's time, particle count and point arrays, the last frame's
# values against results.h5, and a PNG of it coloured by pressure.
#     bash scripts/paraview_check.sh [OUT]
# Without OUT it runs a short dam break into out/paraview_check. Installs
# paraview, python3-paraview and xvfb from Debian's packages if missing.
# Part of the long validation (scripts/validate.sh), not of CI.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh
if ! command -v pvbatch >/dev/null || ! command -v xvfb-run >/dev/null \
   || ! dpkg -s python3-paraview >/dev/null 2>&1; then
  echo "installing from Debian: paraview python3-paraview xvfb xauth"
  apt-get install -y --no-install-recommends paraview python3-paraview xvfb xauth >/dev/null
fi
out=${1:-}
if [ -z "$out" ]; then
  out=out/paraview_check
  [ -x target/release/sph ] || cargo build --release -p sph-cli "${cargo_hdf5[@]}"
  target/release/sph run cases/dam_break.toml --out "$out" --overwrite \
    --set resolution.dx=0.05 --set time.end=0.2 --set output.frame_interval=0.05 >/dev/null
fi
$py - "$out" <<'PY'
import json, sys
import h5py
out = sys.argv[1]
with h5py.File(f"{out}/results.h5") as f:
    names = sorted(f["frames"])
    g = [f["frames"][k] for k in names]
    fields = ["velocity", "density", "pressure", "mass", "kind", "id"]
    last = {k: g[-1][k][:].tolist() for k in ["position"] + fields}
    exp = dict(times=[float(x.attrs["time"]) for x in g], n=[len(x["id"]) for x in g],
               fields=fields, last=last)
json.dump(exp, open(f"{out}/paraview_expected.json", "w"))
PY
# pvbatch runs Debian's own python3, not the one on PATH.
env -i PATH=/usr/bin:/bin HOME="$HOME" xvfb-run -a pvbatch scripts/paraview_check.py \
  "$(realpath "$out")" "$(realpath "$out")/paraview_expected.json" "$(realpath "$out")/paraview.png"
