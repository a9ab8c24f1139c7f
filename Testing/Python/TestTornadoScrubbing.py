"""Scrubbing in pvpython (theory.md §7.2 "Time"): the frame reached by going forward, back and
forward again through the proxy (UpdatePipeline(time), as the time slider does) equals, bit
for bit, the same frame computed by a fresh source — the Core's points and arrays and the
particles' positions, ids and ages (the default scene with 32 segments and 2 particles a step).

Frames: forward to 14, back to 11 (the run restarts from the checkpoint at frame 10, kept every
10 frames), back to 4 (from t = 0), forward to 14 again (from the checkpoint at 10). Each of
the frames reached (14 twice, 11, 4) equals a fresh source's. The engine-level checks of which checkpoint
is used are in Testing/Cxx/TestSimulation.cpp.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
from paraview.simple import *  # noqa: E402,F401,F403

import tftest  # noqa: E402
from tftest import check  # noqa: E402

tftest.load_plugin(globals())


def state(t, frame):
    t.UpdatePipeline(t.TimestepValues[frame])
    core = servermanager.Fetch(t, idx=0)
    particles = servermanager.Fetch(t, idx=1)
    out = {"core points": tftest.points_of(core), "particle points": tftest.points_of(particles)}
    for name in tftest.CORE_POINT_ARRAYS:
        out["core " + name] = tftest.array_of(core.GetPointData(), name)
    for name in ("ParticleId", "Age", "Velocity"):
        out["particle " + name] = tftest.array_of(particles.GetPointData(), name)
    out["time"] = np.array([tftest.field_value(core, "Time")])
    return out


def same(a, b, label):
    for key in a:
        x, y = a[key], b[key]
        ok = x is not None and y is not None and x.shape == y.shape and np.array_equal(x, y)
        check(ok, "%s: %s differ" % (label, key))
    check(len(a["particle points"]) > 0, "%s: no particles to compare" % label)


# The default scene with fewer segments and particles: the same code paths, half the cost.
SCENE = tftest.derived_scene("scrubbing.json", {"core.segments": 32, "particles.per_step": 2})
scrubbed = Tornado(SceneFile=SCENE)
errors = tftest.ErrorCapture(scrubbed)
reached = {}
for frame in (14, 11, 4, 14):
    print("scrub to frame %d" % frame, flush=True)
    reached.setdefault(frame, []).append(state(scrubbed, frame))
for frame in (4, 11, 14):
    fresh = Tornado(SceneFile=SCENE)
    expected = state(fresh, frame)
    for k, got in enumerate(reached[frame]):
        same(got, expected, "frame %d (visit %d) vs a fresh source" % (frame, k + 1))
    Delete(fresh)
check(not errors.errors, "errors:\n" + errors.text())
Delete(scrubbed)
tftest.finish()
