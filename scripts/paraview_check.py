"""Run by ParaView's pvbatch (scripts/paraview_check.sh): opens OUT/results.xdmf
with ParaView's Xdmf3 reader, checks every frame's time, particle count and
point arrays, and the last frame's arrays value by value against results.h5
(the expectations file the wrapper wrote with h5py), then renders the last
frame coloured by pressure to a PNG.

    pvbatch scripts/paraview_check.py OUT EXPECTED.json PNG
"""
import json
import sys

from paraview import servermanager as sm
from paraview.simple import ColorBy, GetActiveViewOrCreate, Render, SaveScreenshot, Show, Xdmf3ReaderS
from paraview.vtk.util.numpy_support import vtk_to_numpy

out, expected_path, png = sys.argv[1:4]
exp = json.load(open(expected_path))
reader = Xdmf3ReaderS(FileName=[f"{out}/results.xdmf"])
times = list(reader.TimestepValues)
fail = []
if len(times) != len(exp["times"]) or max(abs(a - b) for a, b in zip(times, exp["times"])) > 1e-9:
    fail.append(f"times {times} against {exp['times']}")
for k, t in enumerate(times):
    reader.UpdatePipeline(time=t)
    grid = sm.Fetch(reader)
    if grid.GetNumberOfPoints() != exp["n"][k]:
        fail.append(f"frame {k}: {grid.GetNumberOfPoints()} points against {exp['n'][k]}")
    names = {grid.GetPointData().GetArrayName(i) for i in range(grid.GetPointData().GetNumberOfArrays())}
    if names != set(exp["fields"]):
        fail.append(f"frame {k}: point arrays {sorted(names)} against {sorted(exp['fields'])}")
# The last frame, value by value (ParaView reads what results.h5 holds).
pts = vtk_to_numpy(grid.GetPoints().GetData())
last = exp["last"]
pos = [row[:2] for row in pts.tolist()]
if pos != last["position"]:
    fail.append("last frame: positions differ from results.h5")
for name in exp["fields"]:
    a = vtk_to_numpy(grid.GetPointData().GetArray(name)).tolist()
    if a != last[name]:
        fail.append(f"last frame: {name} differs from results.h5")
    else:
        flat = [x for v in a for x in (v if isinstance(v, list) else [v])]
        print(f"  {name:9s} {min(flat):.6g} .. {max(flat):.6g}")
view = GetActiveViewOrCreate("RenderView")
view.ViewSize = [1000, 600]
view.ViewTime = times[-1]
display = Show(reader, view)
display.SetRepresentationType("Points")
display.PointSize = 3
ColorBy(display, ("POINTS", "pressure"))
display.RescaleTransferFunctionToDataRange(True)
display.SetScalarBarVisibility(view, True)
view.ResetCamera()
Render(view)
SaveScreenshot(png, view)
print(f"{len(times)} frames, {exp['n'][-1]} points in the last; rendered {png}")
if fail:
    print("FAILED:\n  " + "\n  ".join(fail))
    sys.exit(1)
print("ParaView reads results.xdmf as results.h5 holds it")
