"""The Tornado's eight outputs in pvpython (theory.md §6), Tornado Velocity on an image grid, and
ParaView's Temporal Particles To Pathlines on the particle output.

The values themselves are checked against the engine in Testing/Cxx/TestTornadoFilters.cxx;
here the proxies, ports, arrays and ParaView's own filters on them.
"""
import math

import tftest
from tftest import check
from paraview.simple import *  # noqa: F401,F403

tftest.load_plugin(globals())
from vtkmodules.numpy_interface import dataset_adapter as dsa  # noqa: E402
import numpy as np  # noqa: E402

scene = tftest.load_scene(tftest.DEFAULT_SCENE)
dt = scene["time"]["frame_interval"]
t = Tornado(SceneFile=tftest.DEFAULT_SCENE)

# 1. Eight outputs (theory.md §6, Filters/vtkTornadoSource.h, Plugin/TwisterForge.xml): their
# count, names and data types, then the arrays of the particle, funnel and glyph outputs
# (theory.md §4).
ports = [("Core", "vtkPolyData"), ("Particles", "vtkPolyData"), ("Funnel", "vtkPolyData"),
         ("Glyphs", "vtkPolyData"), ("Profile", "vtkTable"), ("Terrain", "vtkPolyData"),
         ("Debris", "vtkPolyData"), ("Solids", "vtkPolyData"),
         ("Density", "vtkImageData")]
expected = {
    1: ("vtkPolyData", {"Velocity": 3, "Speed": 1, "StreamFunction": 1, "ParticleId": 1,
                        "Age": 1, "RadialDistance": 1, "ArcLength": 1, "Kind": 1}),
    2: ("vtkPolyData", {"StreamFunction": 1, "Velocity": 3, "ArcLength": 1}),
    3: ("vtkPolyData", {"Velocity": 3, "Speed": 1}),
}
time = 5 * dt
t.UpdatePipeline(time)
count = t.SMProxy.GetNumberOfOutputPorts()
check(count == len(ports), "%d output ports, got %d" % (len(ports), count))
for port, (name, cls) in enumerate(ports[:count]):
    got = t.SMProxy.GetOutputPortName(port)
    check(got == name, "port %d is named %s, got %s" % (port, name, got))
    info = t.GetDataInformation(port).GetDataClassName()
    check(info == cls, "port %d (%s) holds a %s, got %s" % (port, name, cls, info))
    fetched = servermanager.Fetch(t, idx=port).GetClassName()
    check(fetched == cls, "port %d (%s) fetches a %s, got %s" % (port, name, cls, fetched))
for port, (cls, arrays) in expected.items():
    data = servermanager.Fetch(t, idx=port)
    check(data.GetClassName() == cls, "port %d is a %s, got %s" % (port, cls, data.GetClassName()))
    check(data.GetNumberOfPoints() > 0, "port %d has points" % port)
    for name, components in arrays.items():
        a = data.GetPointData().GetArray(name)
        if check(a is not None, "port %d has array %s" % (port, name)):
            check(a.GetNumberOfComponents() == components,
                  "port %d array %s has %d components" % (port, name, components))
            values = dsa.vtkDataArrayToVTKArray(a)
            check(np.all(np.isfinite(values)), "port %d array %s is finite" % (port, name))

particles = dsa.WrapDataObject(servermanager.Fetch(t, idx=1))
ids = np.asarray(particles.PointData["ParticleId"])
check(len(np.unique(ids)) == len(ids), "particle ids are unique")
ages = np.asarray(particles.PointData["Age"])
check(np.all(ages > 0) and np.all(ages <= time + 1e-9), "particle ages in (0, t]")
speed = np.asarray(particles.PointData["Speed"])
velocity = np.asarray(particles.PointData["Velocity"])
check(np.allclose(speed, np.linalg.norm(velocity, axis=1)), "Speed = |Velocity|")
funnel = dsa.WrapDataObject(servermanager.Fetch(t, idx=2))
psi = np.asarray(funnel.PointData["StreamFunction"])
check(np.max(np.abs(psi)) < 1e-6 * scene["funnel"]["alpha"], "the funnel is the Psi = 0 surface")

table = servermanager.Fetch(t, idx=4)
check(table.GetClassName() == "vtkTable", "port 4 is a vtkTable")
names = [table.GetColumnName(i) for i in range(table.GetNumberOfColumns())]
check(names[0] == "ArcLength" and names[-1] == "Radius" and
      len(names) == 2 + len(scene["funnel"]["keyframes"]),
      "profile columns ArcLength, one per keyframe, Radius: %s" % names)
check(table.GetNumberOfRows() >= 2, "profile table has rows")

# 2. Tornado Velocity on a vtkImageData grid, through the Tornado input and the scene file.
grid = Wavelet(WholeExtent=[-6, 6, -6, 6, 0, 12])
grid_points = Transform(Input=grid)
grid_points.Transform.Scale = [20.0, 20.0, 60.0]
via_tornado = TornadoVelocity(Input=grid, Tornado=OutputPort(t, 0))
via_scene = TornadoVelocity(Input=grid, SceneFile=tftest.DEFAULT_SCENE)
via_tornado.UpdatePipeline(time)
via_scene.UpdatePipeline(time)
a = dsa.WrapDataObject(servermanager.Fetch(via_tornado))
b = dsa.WrapDataObject(servermanager.Fetch(via_scene))
check(a.VTKObject.GetClassName() == "vtkImageData", "Tornado Velocity keeps the input type")
for name in ("Velocity", "Speed", "StreamFunction", "RadialDistance", "ArcLength"):
    check(name in a.PointData.keys(), "Tornado Velocity adds %s" % name)
if "Velocity" in a.PointData.keys() and "Velocity" in b.PointData.keys():
    check(np.array_equal(np.asarray(a.PointData["Velocity"]), np.asarray(b.PointData["Velocity"])),
          "Tornado input and scene file give the same velocities")
    check(np.max(np.asarray(a.PointData["Speed"])) > 1.0, "the sampled flow is not zero")

# 3. Temporal Particles To Pathlines on the particle output (keys on ParticleId).
paths = TemporalParticlesToPathlines(Input=OutputPort(t, 1))
paths.IdChannelArray = "ParticleId"
paths.MaskPoints = 1
paths.MaxStepDistance = [1e4, 1e4, 1e4]
paths.MaxTrackLength = 10
for k in range(0, 6):
    paths.UpdatePipeline(k * dt)
lines = servermanager.Fetch(paths)
check(lines.GetNumberOfLines() > 0 and lines.GetNumberOfPoints() > lines.GetNumberOfLines(),
      "pathlines were built (%d lines, %d points)" % (lines.GetNumberOfLines(), lines.GetNumberOfPoints()))

tftest.finish()
