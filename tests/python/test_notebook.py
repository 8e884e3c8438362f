"""examples/wedge.ipynb runs from top to bottom (nbclient, a real kernel), at a
coarse resolution set through its parameters cell, and shows what it promises:
the run's HTML summary, the three figures and the peak Cp line."""
import json
import re
from pathlib import Path

import nbformat
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parents[2]
COARSE = {"resolution.dx": 0.005, "sea.width": 0.8, "sea.depth": 0.4}


def test_the_wedge_notebook_runs(tmp_path):
    nb = nbformat.read(ROOT / "examples" / "wedge.ipynb", as_version=4)
    params = [c for c in nb.cells if "parameters" in c.metadata.get("tags", [])]
    assert len(params) == 1, "the notebook has one cell tagged 'parameters'"
    out = tmp_path / "nb"
    params[0].source = f"OVERRIDES = {json.dumps(COARSE)}\nOUT = {str(out)!r}\n"
    # Raises CellExecutionError (with the cell and its traceback) if any cell fails.
    NotebookClient(nb, timeout=600, kernel_name="python3",
                   resources={"metadata": {"path": str(ROOT)}}).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    html = [o["data"]["text/html"] for o in outputs if "text/html" in o.get("data", {})]
    assert html and "completed" in html[0] and "results.h5" in html[0]
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) == 3
    for name in ("cp.png", "force.png", "pressure.png"):
        assert (out / name).stat().st_size > 10_000
    text = "".join(o.get("text", "") for o in outputs if o.get("output_type") == "stream")
    m = re.search(r"peak Cp ([0-9.]+) at z/\(V t\) = ([-0-9.]+); similarity solution 6.93", text)
    assert m, text
    # At 5 mm in a smaller sea the binned peak reads about +35 % high (classic
    # terms; docs/validation.md), but it is the jet root's peak: Cp within a
    # factor 2 of 6.93, within 0.15 of z/(V t) = 0.4243.
    assert 3.5 < float(m.group(1)) < 14 and abs(float(m.group(2)) - 0.4243) < 0.15
