"""Runs a scene file through the Tornado source and prints each frame.

    pvpython Data/examples/run_scene.py [SCENE.json] [--frames N] [--plugin TwisterForge.so]

Prints, per frame, the time, the core's length and top, and the particle count; the outputs
are the Tornado's ports (Core, Particles, Funnel, Glyphs, Profile), fetched as VTK objects.
"""
import argparse
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import twisterforge_paths  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("scene", nargs="?", default=os.path.join(twisterforge_paths.SCENES, "default.json"))
parser.add_argument("--frames", type=int, default=10, help="frames to run (default 10)")
parser.add_argument("--plugin", default=twisterforge_paths.plugin())
args = parser.parse_args()

from paraview.simple import *  # noqa: E402,F401,F403
LoadPlugin(args.plugin, remote=False, ns=globals())

tornado = Tornado(SceneFile=args.scene)
times = tornado.TimestepValues
if not times:
    sys.exit("the scene could not be read: see the error above")
for frame, time in enumerate(times[:args.frames]):
    tornado.UpdatePipeline(time)
    core = servermanager.Fetch(tornado, idx=0)
    particles = servermanager.Fetch(tornado, idx=1)
    n = core.GetNumberOfPoints()
    if n < 2:
        sys.exit("frame %d: no core (an error above)" % frame)
    length = sum(math.dist(core.GetPoint(i), core.GetPoint(i + 1)) for i in range(n - 1))
    top = core.GetPoint(n - 1)
    print("frame %3d  t = %6.2f s  core %4d points, %7.1f m long, top (%.1f, %.1f, %.1f)  "
          "particles %6d" % (frame, time, n, length, top[0], top[1], top[2],
                             particles.GetNumberOfPoints()), flush=True)
