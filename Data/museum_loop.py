"""TwisterForge museum loop: a ParaView Python state that plays a tornado animation on its own,
over and over.

    paraview --script=Data/museum_loop.py                 # the kiosk: plays, loops forever
    (or File > Load State..., pick this file, "Python state file")
    pvpython Data/museum_loop.py --frames 3 --out DIR     # a check: renders 3 frames to PNGs

Why a Python state and not a .pvsm: a .pvsm stores absolute paths (the plug-in, the scene file)
and needs the plug-in loaded before it is opened, so it breaks on another machine or checkout;
this file finds the plug-in and the scene relative to itself (or $TWISTERFORGE_PLUGIN,
$TWISTERFORGE_MUSEUM_SCENE), loads the plug-in, and builds the same pipeline everywhere.

The pipeline: the Tornado of Data/scenes/life_cycle.json (birth to dissipation) in the one
look of twisterforge.look (the GUI's Apply and the demo show the same); the animation in
"Snap To TimeSteps" mode with Loop on, started at once.
"""
import os
import sys



def _here():
    """This file's folder. `paraview --script=` runs it without __file__: then the code
    object's file name, $TWISTERFORGE_SOURCE_DIR/Data, or ./Data (run from the checkout)."""
    try:
        return os.path.dirname(os.path.abspath(__file__))
    except NameError:
        pass
    import inspect
    name = inspect.currentframe().f_code.co_filename
    if os.path.isfile(name):
        return os.path.dirname(os.path.abspath(name))
    root = os.environ.get("TWISTERFORGE_SOURCE_DIR", os.getcwd())
    return os.path.join(root, "Data")


HERE = _here()
ROOT = os.path.normpath(os.path.join(HERE, ".."))
PLUGIN = os.environ.get("TWISTERFORGE_PLUGIN", os.path.join(
    ROOT, "build", "lib", "paraview-plugins", "TwisterForge", "TwisterForge.so"))
SCENE = os.environ.get("TWISTERFORGE_MUSEUM_SCENE",
                       os.path.join(HERE, "scenes", "life_cycle.json"))

# --frames N --out DIR: the batch check (pvpython); nothing: the looping kiosk (GUI).
frames, out = None, None
argv = list(sys.argv[1:]) if hasattr(sys, "argv") else []
if "--frames" in argv:
    frames = int(argv[argv.index("--frames") + 1])
if "--out" in argv:
    out = argv[argv.index("--out") + 1]

from paraview.simple import *  # noqa: E402,F401,F403

LoadPlugin(PLUGIN, remote=False, ns=globals())

tornado = Tornado(registrationName="Tornado", SceneFile=SCENE)
view = GetActiveViewOrCreate("RenderView")
view.ViewSize = [1280, 720]
# The one look (twisterforge.look, embedded in the plug-in): the camera from the side, the
# sky and the ground, the dust, the funnel, the title, the time, the scale, the legend and
# the peak wind with its Enhanced Fujita class. The camera frames the whole life.
from twisterforge.look import apply_look  # noqa: E402

look = apply_look(tornado, view)

# Keep the rendered geometry of every frame: the first loop computes the tornado, the later
# ones replay it without recomputing (the run restarts from t = 0 otherwise at each loop).
try:
    settings = GetSettingsProxy("GeneralSettings")
    settings.CacheGeometryForAnimation = 1
    settings.AnimationGeometryCacheLimit = 4096000  # kB
except (AttributeError, TypeError):
    pass

scene = GetAnimationScene()
scene.UpdateAnimationUsingDataTimeSteps()
scene.PlayMode = "Snap To TimeSteps"
scene.Loop = 1

if frames is None:
    Render(view)
    scene.Play()  # Loop on: plays until the window is closed
else:
    os.makedirs(out or ".", exist_ok=True)
    times = tornado.TimestepValues
    for k in range(min(frames, len(times))):
        scene.AnimationTime = times[k]
        Render(view)
        SaveScreenshot(os.path.join(out or ".", "museum_%04d.png" % k), view,
                       ImageResolution=[1280, 720])
    print("rendered %d frames of %s" % (min(frames, len(times)), os.path.basename(SCENE)))
