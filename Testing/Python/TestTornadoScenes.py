"""Every example scene in Data/scenes/ runs through the plug-in in pvpython.

The scenes are globbed when the test runs, so a scene added later (the terrain's, say) is
covered without touching the test; a scene may name a data file next to it (a height field).
For each scene: its JSON has a name and a description (the examples are documentation); the
Tornado source announces frames × frame_interval as its time steps; the first few frames
update without any error; the Core is a polyline of finite points whose base is on the ground
at t = 0 and whose field data Time is the requested time; and a scene that seeds particles has
some after the first frame, all finite.
"""
import glob
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
from paraview.simple import *  # noqa: E402,F401,F403

import tftest  # noqa: E402
from tftest import check, close  # noqa: E402

tftest.load_plugin(globals())

FRAMES = 3  # frames 0, 1, 2 of every scene: seconds each
scenes = sorted(glob.glob(os.path.join(tftest.SOURCE_DIR, "Data", "scenes", "*.json")))
check(len(scenes) >= 7, "expected the default and the six paper-figure scenes, found %d: %r"
      % (len(scenes), [os.path.basename(s) for s in scenes]))

for path in scenes:
    label = os.path.basename(path)
    print("scene %s" % label, flush=True)
    doc = tftest.load_scene(path)
    check(doc.get("name"), "%s: no \"name\"" % label)
    check(doc.get("description"), "%s: no \"description\"" % label)
    time_doc = doc.get("time", {})
    frames = time_doc.get("frames", 100)
    interval = time_doc.get("frame_interval", 0.04)
    per_step = doc.get("particles", {}).get("per_step", 10)

    t = Tornado(SceneFile=path)
    errors = tftest.ErrorCapture(t)
    steps = list(t.TimestepValues)
    check(len(steps) == frames, "%s: %d time steps, the scene has %d frames"
          % (label, len(steps), frames))
    check(all(close(v, k * interval, 1e-12) for k, v in enumerate(steps)),
          "%s: time steps are not k x frame_interval" % label)
    for frame in range(min(FRAMES, len(steps))):
        time = steps[frame]
        core = tftest.fetch(t, time)
        where = "%s, frame %d" % (label, frame)
        # One line for the core, one more per suction vortex (theory.md §2.8; VortexId).
        lines = 1 + doc.get("core", {}).get("suction_vortices", 0)
        check(core.GetNumberOfPoints() >= 2 * lines and core.GetNumberOfLines() == lines,
              "%s: the Core has %d points and %d lines, %d expected"
              % (where, core.GetNumberOfPoints(), core.GetNumberOfLines(), lines))
        vortex = tftest.array_of(core.GetCellData(), "VortexId")
        check(vortex is not None and list(vortex) == list(range(lines)),
              "%s: VortexId %r, expected 0 .. %d" % (where, vortex, lines - 1))
        p = tftest.points_of(core)
        check(np.all(np.isfinite(p)), "%s: non-finite core points" % where)
        tt = tftest.field_value(core, "Time")
        check(tt is not None and close(tt, time, 1e-9), "%s: Time = %r, asked %r" % (where, tt, time))
        if frame == 0 and len(p):
            ground = doc.get("terrain", {}).get("type", "plane") == "plane"
            if ground:
                g = np.array(doc.get("terrain", {}).get("point", [0, 0, 0]), dtype=float)
                n = np.array(doc.get("terrain", {}).get("normal", [0, 0, 1]), dtype=float)
                n /= np.linalg.norm(n)
                check(abs(np.dot(p[0] - g, n)) < 1e-6,
                      "%s: the base is %.3g m off the ground plane" % (where, np.dot(p[0] - g, n)))
        if frame >= 1 and per_step > 0:
            particles = servermanager.Fetch(t, idx=1)
            q = tftest.points_of(particles)
            check(len(q) > 0, "%s: no particles though per_step = %d" % (where, per_step))
            check(np.all(np.isfinite(q)), "%s: non-finite particle positions" % where)
    check(not errors.errors, "%s: errors:\n%s" % (label, errors.text()))
    Delete(t)

tftest.finish()
