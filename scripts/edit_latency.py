"""Edit → picture in pvpython (Documentation/user-guide.md, "Responsive editing").

At the default scene (the menu's Tornado), or the scene file of --scene, for each time t: the Tornado is first brought to t
(as a user who has played the animation to t), then a property is edited (Core Circulation
× 1.05) and the wall time of UpdatePipeline(t) — and of the render, with --render (under
xvfb-run: Core, Funnel and Particles shown) — is measured:

  full      Particle Time Budget 0 (pvpython's default): every output at t;
  budgeted  Particle Time Budget B (--budget, default 0.25 s, the GUI's): the first picture
            (core, funnel and profile at t, the particles at the last whole frame reached
            within B, or the first of their parts on its way), then Resume Particles until they
            are at t (the time to the complete picture), as the GUI does by itself; on the way,
            the first picture whose particles are at t (particles_at_t_s: in parts, the first
            part done, share_at_t the fraction of the particles it shows). --parts sets
            Particle Parts (0, the default: automatic; 1: never, the particles at an earlier
            time until they catch up).

  pvpython scripts/edit_latency.py [--times 1,2,4] [--budget 0.25] [--parts P] [--render]
                                   [--scene SCENE.json] [--plugin PATH]
  xvfb-run -a pvpython scripts/edit_latency.py --render

One line per time and mode, e.g.
  t=1 full edit_to_picture_s=5.1 particles=24000
  t=1 budgeted first_picture_s=0.61 particles_time=0.2 particles_at_t_s=1.1 share_at_t=0.5
      complete_s=5.4 updates=9
Not a test (timings depend on the machine).
"""
import argparse
import os
import sys
import time

from paraview import servermanager
from paraview.simple import GetActiveViewOrCreate, LoadPlugin, OutputPort, Render, Show

HERE = os.path.dirname(os.path.abspath(__file__))
parser = argparse.ArgumentParser()
parser.add_argument("--times", default="1,2,4")
parser.add_argument("--budget", type=float, default=0.25)  # the GUI's (kGuiBudget)
parser.add_argument("--render", action="store_true")
parser.add_argument("--parts", type=int, default=0)  # Particle Parts (0 automatic, 1 never)
parser.add_argument("--scene", default="")  # a scene file instead of the default scene
parser.add_argument("--plugin", default=os.environ.get("TWISTERFORGE_PLUGIN", os.path.join(
    HERE, "..", "build", "lib", "paraview-plugins", "TwisterForge", "TwisterForge.so")))
args = parser.parse_args()
LoadPlugin(args.plugin, remote=False, ns=globals())


STATE = {"Lagging": 1, "Time": 3, "ParticleProgress": 4, "ParticleShare": 5}


def field(source, port, name):
    """A value of the Particles' field data as the GUI reads it: from the source's information
    property ParticleState (as pqTwisterForgeParticleFollower does: a few numbers from the
    server, not the output's data information, whose gathering computes every array's range)."""
    assert port == 1
    prop = source.SMProxy.GetProperty("ParticleState")
    source.SMProxy.UpdatePropertyInformation(prop)
    return prop.GetElement(STATE[name]) if prop.GetElement(0) > 0.5 else None


def picture(source, t):
    source.UpdatePipeline(t)
    if args.render:
        view = GetActiveViewOrCreate("RenderView")
        view.ViewTime = t
        Render(view)


for t in [float(x) for x in args.times.split(",")]:
    for mode in ("full", "budgeted"):
        tornado = Tornado()  # noqa: F821 (from the plug-in)
        if args.scene:
            tornado.SceneFile = os.path.abspath(args.scene)
        if args.render:
            view = GetActiveViewOrCreate("RenderView")
            for port in (0, 1, 2):
                Show(OutputPort(tornado, port), view)
        tornado.ParticleTimeBudget = args.budget if mode == "budgeted" else 0.0
        tornado.ParticleParts = args.parts
        tornado.UpdatePipeline(t)  # the animation played to t (not timed)
        while mode == "budgeted" and field(tornado, 1, "Lagging") == 1:
            tornado.InvokeCommand("ResumeParticles")
            tornado.UpdatePipeline(t)
        tornado.CoreCirculation = float(tornado.CoreCirculation) * 1.05  # the edit
        start = time.perf_counter()
        picture(tornado, t)
        first = time.perf_counter() - start
        n = tornado.GetDataInformation(1).GetNumberOfPoints()
        if mode == "full":
            print("t=%g full edit_to_picture_s=%.2f particles=%d" % (t, first, n), flush=True)
        else:
            behind = field(tornado, 1, "Time")
            updates = 1
            # The first picture whose particles are at t (in parts: the first part done).
            at_t, share = (first, field(tornado, 1, "ParticleShare")) if behind == t else (None, None)
            while field(tornado, 1, "Lagging") == 1:
                tornado.InvokeCommand("ResumeParticles")
                picture(tornado, t)
                updates += 1
                if at_t is None and field(tornado, 1, "Time") == t:
                    at_t = time.perf_counter() - start
                    share = field(tornado, 1, "ParticleShare")
            complete = time.perf_counter() - start
            print("t=%g budgeted budget_s=%g parts=%d first_picture_s=%.2f particles_time=%g "
                  "particles_at_t_s=%.2f share_at_t=%.2f complete_s=%.2f updates=%d particles=%d"
                  % (t, args.budget, args.parts, first, behind, at_t, share, complete, updates,
                     tornado.GetDataInformation(1).GetNumberOfPoints()), flush=True)
        from paraview.simple import Delete
        Delete(tornado)
