"""Frames played in pvpython (Documentation/performance.md, "Playing frames").

At the default scene (the menu's Tornado), or the scene file of --scene: the Tornado is brought
to --start (untimed), then K frames are played one after the other, each an
UpdatePipeline(start + k · frame interval), k = 1..K, at Particle Time Budget 0 (every output
of the frame: the core, the funnel, the particle step and the particles' outputs, the Density),
and the wall time of each update is measured. What a user playing the animation waits for
before each render (the render itself is not included).

  pvpython scripts/play_rate.py [--start 3] [--frames 25] [--scene SCENE.json] [--plugin PATH]

One line, e.g.
  play start_s=3 frames=25 particles=90000 frame_update_median_ms=51.9 min_ms=44.7 max_ms=61.9
Not a test (timings depend on the machine).
"""
import argparse
import os
import time

from paraview.simple import LoadPlugin

HERE = os.path.dirname(os.path.abspath(__file__))
parser = argparse.ArgumentParser()
parser.add_argument("--start", type=float, default=3.0)
parser.add_argument("--frames", type=int, default=25)
parser.add_argument("--scene", default="")  # a scene file instead of the default scene
parser.add_argument("--plugin", default=os.environ.get("TWISTERFORGE_PLUGIN", os.path.join(
    HERE, "..", "build", "lib", "paraview-plugins", "TwisterForge", "TwisterForge.so")))
args = parser.parse_args()
if args.frames < 1:
    parser.error("--frames must be >= 1")
LoadPlugin(args.plugin, remote=False, ns=globals())

tornado = Tornado()  # noqa: F821 (the plugin's source)
if args.scene:
    tornado.SceneFile = os.path.abspath(args.scene)
tornado.ParticleTimeBudget = 0.0
tornado.UpdatePipeline(args.start)
steps = list(tornado.TimestepValues or [])  # the scene's frames
interval = steps[1] - steps[0] if len(steps) > 1 else 0.04
times = []
for k in range(1, args.frames + 1):
    begin = time.perf_counter()
    tornado.UpdatePipeline(args.start + interval * k)
    times.append(time.perf_counter() - begin)
particles = tornado.GetDataInformation(1).GetNumberOfPoints()
times.sort()
print("play start_s=%g frames=%d particles=%d frame_update_median_ms=%.1f min_ms=%.1f max_ms=%.1f"
      % (args.start, args.frames, particles, 1e3 * times[len(times) // 2], 1e3 * times[0],
         1e3 * times[-1]), flush=True)
