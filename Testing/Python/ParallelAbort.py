"""Run by TestTornadoParallel.py abort under mpirun -np 2 pvbatch, and under pvpython (one
rank) for the reference. Arguments: a scene file, an output .npz.

  1. An abort on rank 0 only (its ProgressEvent observer sets AbortExecute, as ParaView's
     Abort button does on the process that shows progress) stops every rank at the same
     substep (the decision is collective): no rank hangs, every rank's Particles are at the
     same time, short of the requested one, with Lagging = 1; the next update (Resume
     Particles) reaches the requested frame on every rank.
  2. Particle Time Budget 1e-9 s: every update stops all ranks after one whole frame
     together; the requested frame is reached after exactly FRAME updates.
  The merged particles at the end of 1 and of 2 (ids, positions) go to the .npz, which the
  driver compares with the one-rank run's: identical.

Prints "abort: ok" when everything holds, "FAIL: ..." lines otherwise."""
import os
import sys

import numpy
from paraview import servermanager
from paraview.simple import LoadPlugin, OutputPort, ProgrammableFilter
from vtkmodules.util.numpy_support import vtk_to_numpy

FRAME = 4
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL: " + message, flush=True)


LoadPlugin(os.environ["TWISTERFORGE_PLUGIN"], remote=True, ns=globals())
ranks = servermanager.ActiveConnection.GetNumberOfDataPartitions()

# Each rank's Particles field data (Time, Lagging) as one point tagged with the rank.
INFO_SCRIPT = r"""
from vtkmodules.vtkCommonCore import vtkDoubleArray, vtkPoints
from vtkmodules.vtkCommonDataModel import vtkCellArray
from vtkmodules.vtkParallelCore import vtkMultiProcessController
fd = self.GetInput().GetFieldData()
out = self.GetOutput()
points = vtkPoints()
points.InsertNextPoint(0, 0, 0)
out.SetPoints(points)
verts = vtkCellArray()
verts.InsertNextCell(1)
verts.InsertCellPoint(0)
out.SetVerts(verts)
controller = vtkMultiProcessController.GetGlobalController()
for name, value in (("Rank", controller.GetLocalProcessId() if controller else 0),
                    ("Time", fd.GetArray("Time").GetValue(0) if fd.GetArray("Time") else -1),
                    ("Lagging", fd.GetArray("Lagging").GetValue(0) if fd.GetArray("Lagging") else -1)):
    a = vtkDoubleArray()
    a.SetName(name)
    a.InsertNextValue(float(value))
    out.GetPointData().AddArray(a)
"""


def particle_state(tornado, t):
    """(times of the ranks' Particles, their Lagging flags, merged ids, merged points)."""
    info = ProgrammableFilter(Input=OutputPort(tornado, 1), OutputDataSetType="vtkPolyData",
                              Script=INFO_SCRIPT)
    info.UpdatePipeline(t)
    merged = servermanager.Fetch(info)
    pd = merged.GetPointData()
    times, lagging = vtk_to_numpy(pd.GetArray("Time")), vtk_to_numpy(pd.GetArray("Lagging"))
    check(merged.GetNumberOfPoints() == ranks, "one info point a rank")
    tornado.UpdatePipeline(t)
    particles = servermanager.Fetch(tornado, None, None, 1)
    ids = vtk_to_numpy(particles.GetPointData().GetArray("ParticleId")).copy()
    points = vtk_to_numpy(particles.GetPoints().GetData()).copy()
    order = numpy.argsort(ids)
    from paraview.simple import Delete
    Delete(info)
    return times.copy(), lagging.copy(), ids[order], points[order]


# 1. An abort on rank 0 only.
tornado = Tornado(SceneFile=sys.argv[1])  # noqa: F821 (from the plug-in)
tornado.UpdatePipelineInformation()
T = tornado.TimestepValues[FRAME]
algorithm = tornado.GetClientSideObject()  # rank 0's
armed = [True]


def on_progress(obj, event):
    if armed and obj.GetProgress() >= 0.4:
        armed.pop()
        obj.SetAbortExecute(1)


algorithm.AddObserver("ProgressEvent", on_progress)
times, lagging, ids, points = particle_state(tornado, T)
print("after the abort: ranks %d, their particles at t = %s, Lagging %s" % (ranks, times, lagging),
      flush=True)
check(not armed, "the abort was asked for")
check(numpy.all(times == times[0]) and 0 < times[0] < T,
      "every rank stopped at the same time short of %g: %s" % (T, times))
check(numpy.all(lagging == 1), "Lagging = 1 on every rank: %s" % lagging)
tornado.InvokeCommand("ResumeParticles")
times, lagging, ids, points = particle_state(tornado, T)
check(numpy.all(times == T) and numpy.all(lagging == 0),
      "resumed: every rank at t = %g, not lagging: %s %s" % (T, times, lagging))
check(len(ids) > 0, "particles after the resume")
resumed = (ids, points)

# 2. A budget: one frame an update, on every rank together.
budgeted = Tornado(SceneFile=sys.argv[1])  # noqa: F821
budgeted.ParticleTimeBudget = 1e-9
for k in range(1, FRAME + 1):
    if k > 1:
        budgeted.InvokeCommand("ResumeParticles")
    times, lagging, ids, points = particle_state(budgeted, T)
    want = budgeted.TimestepValues[k]
    check(numpy.all(times == want), "update %d: every rank's Particles at t = %g: %s" % (k, want, times))
    check(numpy.all(lagging == (1 if k < FRAME else 0)), "update %d: Lagging %s" % (k, lagging))
check(numpy.array_equal(ids, resumed[0]) and numpy.array_equal(points, resumed[1]),
      "the budgeted run's particles equal the resumed run's")
numpy.savez(sys.argv[2], ids=resumed[0], points=resumed[1], budget_ids=ids, budget_points=points)
print("abort: ok" if not failures else "abort: failed", flush=True)
