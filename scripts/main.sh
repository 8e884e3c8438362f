#!/usr/bin/env bash
# The main job, end to end: build the solver (with its Python module), run the
# wedge entry (the headline case) into out/wedge, and draw its figures (Cp against the similarity solution,
# the pressure field).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh
# One build serves both: the Python module carries the `sph` command
# (`python -m sph`, and the console script `sph`), so the solver is compiled
# once, with the profile and HDF5 the test suite shares.
# --no-build-isolation: build with the maturin env.sh provides, rather than
# one pip fetches into a throw-away environment each time.
$py -m pip install --quiet --disable-pip-version-check --no-build-isolation ./crates/sph-py
$py -m sph check cases/wedge.toml
$py -m sph run cases/wedge.toml --out out/wedge --overwrite
$py - <<'PY'
import sph.plot
print(sph.plot.cp_profile("out/wedge", "out/wedge/cp.png"))
print(sph.plot.pressure_field("out/wedge", "out/wedge/pressure.png"))
PY
echo "results: out/wedge (results.h5, results.xdmf for ParaView, body.csv, cp.csv, cp.png, pressure.png)"
