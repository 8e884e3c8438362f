# Sourced by the set-up scripts: puts the tools the build needs on PATH.
# The bundled HDF5 (hdf5-metno's `static` feature) needs cmake >= 3.26; PyPI's
# `cmake` package provides one. numpy, h5py and pytest serve the Python tests,
# matplotlib the figures (and the tests that draw them), meshio the test that
# reads results.xdmf back, nbclient, nbformat and ipykernel the test that runs
# the example notebook.
py=${PYTHON:-python3}
need=()
$py -c "import cmake" 2>/dev/null || need+=(cmake)
$py -c "import numpy" 2>/dev/null || need+=(numpy)
$py -c "import h5py" 2>/dev/null || need+=(h5py)
$py -c "import pytest" 2>/dev/null || need+=(pytest)
$py -c "import matplotlib" 2>/dev/null || need+=(matplotlib)
$py -c "import meshio" 2>/dev/null || need+=(meshio)
$py -c "import nbclient" 2>/dev/null || need+=(nbclient)
$py -c "import nbformat" 2>/dev/null || need+=(nbformat)
$py -c "import ipykernel" 2>/dev/null || need+=(ipykernel)
$py -c "import maturin" 2>/dev/null || command -v maturin >/dev/null || need+=(maturin)
if [ ${#need[@]} -gt 0 ]; then
  echo "installing from PyPI: ${need[*]}"
  $py -m pip install --quiet --disable-pip-version-check "${need[@]}"
fi
cmake_bin=$($py -c "import cmake, os; print(os.path.join(cmake.CMAKE_BIN_DIR))")
export PATH="$cmake_bin:$PATH"
