# Sourced by the set-up scripts: puts the tools the build needs on PATH and
# chooses where HDF5 comes from.
#
# HDF5: the system's library (Debian's libhdf5-dev, installed here with
# apt-get where it is missing and this is root) when pkg-config finds it; then
# every build of these scripts passes `--no-default-features` ($cargo_hdf5 for
# cargo, MATURIN_PEP517_ARGS for pip), which skips compiling HDF5's C sources,
# the longest step of a fresh build (the module's fresh build 137 s instead of
# 255 s on two cores). Otherwise, or with SPH_HDF5=bundled, HDF5 is built from
# source (hdf5-metno's `static` feature), which needs cmake >= 3.26; PyPI's
# `cmake` package provides one. numpy, h5py and pytest serve the Python tests,
# matplotlib the figures (and the tests that draw them), meshio the test that
# reads results.xdmf back, nbclient, nbformat and ipykernel the test that runs
# the example notebook.
py=${PYTHON:-python3}
cargo_hdf5=()
if [ "${SPH_HDF5:-}" != bundled ]; then
  if ! pkg-config --exists hdf5 2>/dev/null && [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "installing Debian's libhdf5-dev (HDF5 for the build)"
    { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends libhdf5-dev pkg-config; } >/dev/null 2>&1 \
      || echo "could not install libhdf5-dev: HDF5 will be built from source"
  fi
  if pkg-config --exists hdf5 2>/dev/null; then
    cargo_hdf5=(--no-default-features)
    export MATURIN_PEP517_ARGS="--no-default-features"
  fi
fi
if [ ${#cargo_hdf5[@]} -gt 0 ]; then
  echo "HDF5: the system's, $(pkg-config --modversion hdf5)"
else
  echo "HDF5: built from source"
  # Left by an earlier sourcing of this file that chose the system's.
  [ "${MATURIN_PEP517_ARGS:-}" != --no-default-features ] || unset MATURIN_PEP517_ARGS
fi
# The scripts build for this machine's processor (AVX2/AVX-512 where it has
# them): the step 4 to 12 % faster (scripts/compare_builds.py, docs/testing.md),
# the same results for any thread count. A binary so built may not run on an
# older processor; RUSTFLAGS="" (set, empty) builds for any x86-64.
export RUSTFLAGS="${RUSTFLAGS--C target-cpu=native}"
# What tests/python passes to cargo if it has to build the `sph` binary itself.
export SPH_CARGO_ARGS="${cargo_hdf5[*]}"
wanted="numpy h5py pytest matplotlib meshio nbclient nbformat ipykernel maturin"
[ ${#cargo_hdf5[@]} -gt 0 ] || wanted="cmake $wanted"
# One interpreter asks for all of them (find_spec: found, not imported).
read -r -a need <<< "$($py -c 'import sys, importlib.util as u; print(" ".join(m for m in sys.argv[1:] if u.find_spec(m) is None))' $wanted)"
if [ ${#need[@]} -gt 0 ]; then
  echo "installing from PyPI: ${need[*]}"
  $py -m pip install --quiet --disable-pip-version-check "${need[@]}"
fi
if [ ${#cargo_hdf5[@]} -eq 0 ]; then
  cmake_bin=$($py -c "import cmake; print(cmake.CMAKE_BIN_DIR)")
  export PATH="$cmake_bin:$PATH"
fi
