"""pvpython test of the debris and solids outputs (theory.md §9).

1. Properties: DebrisCount pieces on port 6 "Debris" with Velocity, Speed, Mass, Size,
   DebrisId, Age, never below the ground; SolidsSource = house on port 7 "Solids" with point
   arrays PieceId, Velocity, Broken and cell arrays PieceId, Broken, 12 triangles a plank.
2. The optional inputs: two boxes on the Solids input become two pieces (their own geometry,
   replacing the house); the points of a Line on DebrisSeeds become one debris piece each,
   falling from rest.
3. The command line: a house scene writes solids_NNNN.vtp, the debris scene debris_NNNN.vtp,
   listed in tornado.pvd as parts 7 "Solids" and 6 "Debris" (the source's output ports).
"""
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ElementTree

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
from paraview import servermanager  # noqa: E402
from paraview.simple import *  # noqa: E402,F401,F403
from vtkmodules.numpy_interface import dataset_adapter as dsa  # noqa: E402

import tftest  # noqa: E402
from tftest import check  # noqa: E402

tftest.load_plugin(globals())

# 1. Properties.
t = Tornado()
t.ParticlesPerStep = 0
t.ParticlesCondensationPerStep = 0
t.FunnelSwirl = 1
t.TimeFrames = 5
t.DebrisCount = 200
t.DebrisEmitRadius = 80.0
t.SolidsSource = 1
t.SolidsPosition = [50.0, 0.0, 0.0]
dt = t.TimeFrameInterval
time = 2 * dt
t.UpdatePipeline(time)
debris = servermanager.Fetch(t, idx=6)
check(debris.GetNumberOfPoints() == 200, "port 6 has 200 pieces, got %d" % debris.GetNumberOfPoints())
check(debris.GetNumberOfVerts() == 200, "port 6 has a vertex per piece")
for name, components in {"Velocity": 3, "Speed": 1, "Mass": 1, "Size": 1, "DebrisId": 1,
                         "Age": 1}.items():
    a = debris.GetPointData().GetArray(name)
    if check(a is not None, "Debris has array %s" % name):
        check(a.GetNumberOfComponents() == components, "Debris %s has %d components" % (name, components))
        check(np.all(np.isfinite(dsa.vtkDataArrayToVTKArray(a))), "Debris %s is finite" % name)
d = dsa.WrapDataObject(debris)
if debris.GetNumberOfPoints() == 200:
    check(np.min(np.asarray(d.Points)[:, 2]) >= 0.0, "no debris below the ground")
    check(np.allclose(np.asarray(d.PointData["Age"]), time), "Age is the time since emission")
    check(np.allclose(np.asarray(d.PointData["Mass"]), t.DebrisMass), "Mass is Debris Mass")
    check(len(np.unique(np.asarray(d.PointData["DebrisId"]))) == 200, "DebrisId unique")

solids = servermanager.Fetch(t, idx=7)
s = dsa.WrapDataObject(solids)
check(solids.GetNumberOfCells() > 0, "port 7 has the house's triangles")
for name in ("PieceId", "Velocity", "Broken"):
    check(solids.GetPointData().GetArray(name) is not None, "Solids point array %s" % name)
for name in ("PieceId", "Broken"):
    check(solids.GetCellData().GetArray(name) is not None, "Solids cell array %s" % name)
if solids.GetCellData().GetArray("PieceId") is not None:
    pieces = len(np.unique(np.asarray(s.CellData["PieceId"])))
    check(solids.GetNumberOfCells() == 12 * pieces,
          "12 triangles per plank (%d cells, %d pieces)" % (solids.GetNumberOfCells(), pieces))
check(servermanager.Fetch(t, idx=5) is not None, "port 5 (Terrain) exists")

# 2. The optional inputs.
a = Box(Center=[40.0, 0.0, 0.5], XLength=1.0, YLength=1.0, ZLength=1.0)
b = Box(Center=[40.0, 3.0, 1.0], XLength=2.0, YLength=1.0, ZLength=2.0)
boxes = AppendGeometry(Input=[a, b])
seeds = Line(Point1=[60.0, 0.0, 50.0], Point2=[60.0, 10.0, 50.0], Resolution=9)
t2 = Tornado(Solids=boxes, DebrisSeeds=seeds)
t2.ParticlesPerStep = 0
t2.ParticlesCondensationPerStep = 0
t2.FunnelSwirl = 1
t2.TimeFrames = 5
t2.UpdatePipeline(2 * dt)
solids = dsa.WrapDataObject(servermanager.Fetch(t2, idx=7))
if check(solids.GetNumberOfCells() == 24, "two boxes: 24 triangles, got %d" % solids.GetNumberOfCells()):
    check(sorted(np.unique(np.asarray(solids.CellData["PieceId"]))) == [0, 1], "two pieces")
    check(np.min(np.asarray(solids.Points)[:, 2]) > -0.02, "the boxes stand on the ground")
seeded = dsa.WrapDataObject(servermanager.Fetch(t2, idx=6))
if check(seeded.GetNumberOfPoints() == 10, "ten seeds, ten pieces, got %d" % seeded.GetNumberOfPoints()):
    z = np.asarray(seeded.Points)[:, 2]
    check(np.all(z < 50.0) and np.all(z > 40.0), "the seeded pieces fall from 50 m: %s" % z[:3])

# 3. The command line.
out = os.path.join(tftest.OUTPUT_DIR, "cli")
for scene, part, prefix in (("house_wedge.json", "7", "solids"), ("debris_cloud.json", "6", "debris")):
    shutil.rmtree(out, ignore_errors=True)
    path = os.path.join(tftest.SOURCE_DIR, "Data", "scenes", scene)
    r = subprocess.run([tftest.CLI, "run", path, "--out", out, "--frames", "2", "--quiet"],
                       capture_output=True, text=True)
    check(r.returncode == 0, "%s: twisterforge exit %d: %s" % (scene, r.returncode, r.stderr))
    for k in range(2):
        check(os.path.isfile(os.path.join(out, "%s_%04d.vtp" % (prefix, k))),
              "%s: %s_%04d.vtp written" % (scene, prefix, k))
    if r.returncode == 0:
        sets = list(ElementTree.parse(os.path.join(out, "tornado.pvd")).getroot().iter("DataSet"))
        check(sum(1 for d in sets if d.get("part") == part and d.get("name") == prefix.title() and
                  os.path.basename(d.get("file")).startswith(prefix + "_")) == 2,
              "%s: tornado.pvd lists the %s files as part %s named %s"
              % (scene, prefix, part, prefix.title()))

tftest.finish()
