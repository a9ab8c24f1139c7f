"""Run by TestTornadoParallel.py velocity under mpirun -np 2 pvbatch, in the pipeline (what the
written files cannot show: the writer leaves empty pieces out). Argument: a scene file.

  1. Every rank's Core piece carries the field data Scene, Circulation, CoreRadius, Time and
     CorePoints, and every rank computed the same core, bitwise (a Programmable Filter turns
     each rank's CorePoints into points tagged with the rank; the merge compares them); only
     rank 0's piece has the polyline.
  2. Tornado Velocity on the distributed Particles (each rank samples its own points, with the
     core its own Core piece carries) gives back the particles' own Velocity.
  The merged Profile table has its rows once (rank 0's).

Prints "pieces: ok" when everything holds, "FAIL: ..." lines otherwise."""
import os
import sys

import numpy
from paraview import servermanager
from paraview.simple import Calculator, LoadPlugin, OutputPort, ProgrammableFilter
from vtkmodules.util.numpy_support import vtk_to_numpy

failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL: " + message, flush=True)


LoadPlugin(os.environ["TWISTERFORGE_PLUGIN"], remote=True, ns=globals())
ranks = servermanager.ActiveConnection.GetNumberOfDataPartitions()
check(ranks == 2, "runs on 2 ranks (got %d)" % ranks)
tornado = Tornado(SceneFile=sys.argv[1])  # noqa: F821 (from the plug-in)
tornado.UpdatePipelineInformation()
t = tornado.TimestepValues[-1]

# 1. Each rank's Core piece, as points tagged with the rank.
CORE_SCRIPT = r"""
import zlib
from vtkmodules.vtkCommonCore import vtkDoubleArray, vtkPoints
from vtkmodules.vtkCommonDataModel import vtkCellArray
from vtkmodules.vtkParallelCore import vtkMultiProcessController
core = self.GetInput()
out = self.GetOutput()
fd = core.GetFieldData()
rank = vtkMultiProcessController.GetGlobalController().GetLocalProcessId()
corePoints = fd.GetArray("CorePoints")
n = corePoints.GetNumberOfTuples() if corePoints is not None else 0
points = vtkPoints()
points.SetDataTypeToDouble()
for i in range(n):
    points.InsertNextPoint(corePoints.GetTuple3(i))
out.SetPoints(points)
verts = vtkCellArray()
for i in range(n):
    verts.InsertNextCell(1)
    verts.InsertCellPoint(i)
out.SetVerts(verts)
scene = fd.GetAbstractArray("Scene")
values = {
    "Rank": rank,
    "Polyline": core.GetNumberOfPoints(),
    "Circulation": fd.GetArray("Circulation").GetValue(0) if fd.GetArray("Circulation") else -1,
    "CoreRadius": fd.GetArray("CoreRadius").GetValue(0) if fd.GetArray("CoreRadius") else -1,
    "Time": fd.GetArray("Time").GetValue(0) if fd.GetArray("Time") else -1,
    "SceneCrc": zlib.crc32(scene.GetValue(0).encode()) if scene is not None else -1,
}
for name, value in values.items():
    a = vtkDoubleArray()
    a.SetName(name)
    a.SetNumberOfTuples(n)
    a.Fill(float(value))
    out.GetPointData().AddArray(a)
"""
cores = ProgrammableFilter(Input=OutputPort(tornado, 0), OutputDataSetType="vtkPolyData",
                           Script=CORE_SCRIPT)
cores.UpdatePipeline(t)
merged = servermanager.Fetch(cores)
pd = merged.GetPointData()
if merged.GetNumberOfPoints() == 0 or pd.GetArray("Rank") is None:
    check(False, "no rank's Core carries CorePoints")
else:
    rank_of = vtk_to_numpy(pd.GetArray("Rank"))
    points = vtk_to_numpy(merged.GetPoints().GetData())
    tornado.UpdatePipeline(t)
    polyline = servermanager.Fetch(tornado, None, None, 0)  # the merged Core: piece 0's line
    line = vtk_to_numpy(polyline.GetPoints().GetData())
    for rank in range(ranks):
        mine = rank_of == rank
        check(mine.sum() > 0, "rank %d's Core carries CorePoints" % rank)
        check(numpy.array_equal(points[mine], line),
              "rank %d computed the core of the polyline (piece 0's), bitwise" % rank)
        for name in ("Circulation", "CoreRadius", "SceneCrc"):
            value = vtk_to_numpy(pd.GetArray(name))[mine]
            check(len(value) and value[0] != -1, "rank %d's Core carries %s" % (rank, name))
            check(numpy.all(value == vtk_to_numpy(pd.GetArray(name))[rank_of == 0][0]),
                  "rank %d's %s equals rank 0's" % (rank, name))
        time = vtk_to_numpy(pd.GetArray("Time"))[mine]
        check(len(time) and abs(time[0] - t) <= 1e-12, "rank %d's Core Time is %g" % (rank, t))
        polyline_points = vtk_to_numpy(pd.GetArray("Polyline"))[mine]
        expected = len(line) if rank == 0 else 0
        check(len(polyline_points) and polyline_points[0] == expected,
              "rank %d's Core polyline has %d points (expected %d)"
              % (rank, polyline_points[0] if len(polyline_points) else -1, expected))

# The Profile table from rank 0 only: the merge has its 200 samples once (theory.md §6).
tornado.UpdatePipeline(t)
profile = servermanager.Fetch(tornado, None, None, 4)
check(profile.GetNumberOfRows() == 200,
      "the merged Profile has its 200 rows once (got %d)" % profile.GetNumberOfRows())

# 2. Tornado Velocity on the distributed particles.
own = Calculator(Input=OutputPort(tornado, 1), ResultArrayName="OwnVelocity",
                 Function="Velocity")
ranked = ProgrammableFilter(Input=own, OutputDataSetType="vtkPolyData", Script=r"""
from vtkmodules.vtkCommonCore import vtkIntArray
from vtkmodules.vtkParallelCore import vtkMultiProcessController
out = self.GetOutput()
out.ShallowCopy(self.GetInput())
a = vtkIntArray()
a.SetName("Rank")
a.SetNumberOfTuples(out.GetNumberOfPoints())
a.Fill(vtkMultiProcessController.GetGlobalController().GetLocalProcessId())
out.GetPointData().AddArray(a)
""")
sampled = TornadoVelocity(Input=ranked, Tornado=OutputPort(tornado, 0))  # noqa: F821
sampled.UpdatePipeline(t)
data = servermanager.Fetch(sampled)
n = data.GetNumberOfPoints()
tornado.UpdatePipeline(t)
particles = tornado.GetDataInformation(1).GetNumberOfPoints()
check(n > 0 and n == particles, "Tornado Velocity has %d points, the particles %d" % (n, particles))
if n > 0 and data.GetPointData().GetArray("OwnVelocity") is not None:
    rank_of = vtk_to_numpy(data.GetPointData().GetArray("Rank"))
    for rank in range(ranks):
        check((rank_of == rank).sum() > 0, "rank %d sampled particles of its own" % rank)
    v = vtk_to_numpy(data.GetPointData().GetArray("Velocity"))
    mine = vtk_to_numpy(data.GetPointData().GetArray("OwnVelocity"))
    scale = float(numpy.max(numpy.abs(mine)))
    diff = float(numpy.max(numpy.abs(v - mine)))
    print("pieces: ranks %d particles %d (rank 1: %d) Tornado Velocity max |diff| %.3g m/s "
          "of max %.3g m/s" % (ranks, n, (rank_of == 1).sum(), diff, scale))
    check(diff <= 1e-9 * scale, "Tornado Velocity differs from the particles' by %.3g m/s" % diff)
else:
    check(False, "Tornado Velocity output lacks the particles' arrays")
print("pieces: ok" if not failures else "pieces: failed", flush=True)
