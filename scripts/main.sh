#!/usr/bin/env bash
# The main job, end to end: build the solver and run the dam break into out/dam_break.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh
cargo build --release --locked -p sph-cli
./target/release/sph check cases/dam_break.toml
./target/release/sph run cases/dam_break.toml --out out/dam_break --overwrite
echo "results: out/dam_break/results.h5 (open out/dam_break/results.xdmf in ParaView)"
