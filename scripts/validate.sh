#!/usr/bin/env bash
# The long validation runs kept out of CI to shorten it (CI took 22 to 28
# minutes with them out): the tests marked #[ignore = "long validation ..."]
# (each one also prints its figures), run with the same build as the test
# suite. 7.5 minutes on two cores after `bash scripts/test.sh`, 327 s of it the
# first three tests and about 2 minutes the drop test at 5 mm; then the ParaView check of results.xdmf (scripts/paraview_check.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh
cargo test --workspace --locked "${cargo_hdf5[@]}" -- --ignored --nocapture
# results.xdmf in the real ParaView (installs Debian's paraview and xvfb when
# missing; about 2 minutes the first time, a few seconds after).
bash scripts/paraview_check.sh
# The other way of getting HDF5: where the suite used the system's library,
# check that the default build, HDF5 compiled from source, still builds (its
# own target folder; a few minutes, most of it HDF5's C sources).
if [ ${#cargo_hdf5[@]} -gt 0 ]; then
  $py -c "import cmake" 2>/dev/null || $py -m pip install --quiet --disable-pip-version-check cmake
  PATH="$($py -c "import cmake; print(cmake.CMAKE_BIN_DIR)"):$PATH" \
    cargo build --locked -p sph-py -p sph-cli --target-dir target/bundled-hdf5
  echo "the build with HDF5 from source (the default features) builds"
fi
