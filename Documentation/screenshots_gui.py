"""Sets up the ParaView GUI for the user guide's screenshots (run by make_screenshots.sh inside
`scripts/paraview.sh --script=`), after exactly the README's steps: Sources > TwisterForge >
Tornado, Apply (the menu's action and the Apply button, as a click does), then the animation
moved to t = 2 s as Play would; the GUI then runs until the particles have caught up with
that time by themselves (Lagging = 0, the GUI's Particle Time Budget). Writes "ready" to the
log (TWISTERFORGE_GUI_LOG) and returns: the GUI stays open for the screenshot driver, which
quits it."""
import os
import sys

sys.path.insert(0, os.path.join(os.environ["TWISTERFORGE_SOURCE_DIR"], "Testing", "GUI"))
from tfgui import note, new_tornado_applied, wait  # noqa: E402
import time  # noqa: E402
from paraview import simple  # noqa: E402

tornado = new_tornado_applied()
scene = simple.GetAnimationScene()
scene.UpdateAnimationUsingDataTimeSteps()
scene.AnimationTime = 2.0
simple.SetActiveSource(tornado)
# (no simple.Render(): its first call in a session resets the camera to every visible output, the ground included)


def field(port, name):
    info = tornado.GetDataInformation(port).DataInformation.GetArrayInformation(name, 2)
    return info.GetComponentRange(0)[1] if info is not None else None


start = time.time()  # (the views render t = 2 s once the GUI runs)
while (field(0, "Time") != 2.0 or field(1, "Lagging") != 0) and time.time() - start < 300:
    wait(200)
note("particles at t = %s" % field(1, "Time"))
note("ready")
