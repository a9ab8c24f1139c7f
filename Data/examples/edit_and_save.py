"""Loads an example scene into the Tornado's properties, edits it, starts its funnel from a
preset, saves it as a new scene file and checks that the file gives the same tornado.

    pvpython Data/examples/edit_and_save.py [--out my_tornado.json] [--frames N]

The same steps work in ParaView's Python Shell (View > Python Shell) on the selected Tornado.
"""
import argparse
import os
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import twisterforge_paths  # noqa: E402
import twisterforge_scene as tfs  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--out", default=os.path.join(tempfile.mkdtemp(prefix="twisterforge-"),
                                                  "my_tornado.json"))
parser.add_argument("--frames", type=int, default=3)
parser.add_argument("--plugin", default=twisterforge_paths.plugin())
args = parser.parse_args()

from paraview.simple import *  # noqa: E402,F401,F403
LoadPlugin(args.plugin, remote=False, ns=globals())

tornado = Tornado()
# 1. Start from the curved dynamic core of the paper's Fig. 8 ...
tfs.apply_scene(tornado, os.path.join(twisterforge_paths.SCENES, "curved_dynamic.json"))
# 2. ... with another core: the points of the interactive spline, base first ...
tornado.CorePoints = [0, 0, 0, 20, 0, 200, 150, 50, 450, 220, 150, 700, 200, 250, 1000]
tornado.CoreCirculation = 25000.0
# 3. ... and an hour-glass funnel, its keyframe then edited row by row (time, z, r).
rows = tfs.preset_to_keyframes(tornado, "hourglass", 1000.0, 120.0)
rows[0] = (0.0, 0.0, 160.0)  # a wider foot
tornado.FunnelKeyframes = [c for row in rows for c in row]
# 4. Save, and read the file back.
saved = tfs.save_scene(tornado, args.out)
print("saved", saved)
again = Tornado(SceneFile=saved)

time = tornado.TimestepValues[args.frames - 1]
tornado.UpdatePipeline(time)
again.UpdatePipeline(time)
a = servermanager.Fetch(tornado, idx=0)
b = servermanager.Fetch(again, idx=0)
same = a.GetNumberOfPoints() == b.GetNumberOfPoints() > 0 and all(
    a.GetPoint(i) == b.GetPoint(i) for i in range(a.GetNumberOfPoints()))
print("frame %d: the saved scene gives the %s core" % (args.frames - 1,
                                                      "same" if same else "a DIFFERENT"))
sys.exit(0 if same else 1)
