#!/usr/bin/env bash
# The main job, end to end: build the solver, run the wedge entry (the headline
# case) into out/wedge, and draw its figures (Cp against the similarity solution,
# the pressure field).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh
cargo build --release --locked -p sph-cli
./target/release/sph check cases/wedge.toml
./target/release/sph run cases/wedge.toml --out out/wedge --overwrite
$py -c "import matplotlib" 2>/dev/null || $py -m pip install --quiet --disable-pip-version-check matplotlib
$py -m pip install --quiet --disable-pip-version-check ./crates/sph-py
$py - <<'PY'
import sph.plot
print(sph.plot.cp_profile("out/wedge", "out/wedge/cp.png"))
print(sph.plot.pressure_field("out/wedge", "out/wedge/pressure.png"))
PY
echo "results: out/wedge (results.h5, results.xdmf for ParaView, body.csv, cp.csv, cp.png, pressure.png)"
