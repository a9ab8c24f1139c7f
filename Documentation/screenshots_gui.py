"""Sets up the ParaView GUI for the user guide's screenshots (run by make_screenshots.sh inside
`scripts/paraview.sh --script=`), after exactly the README's steps: Sources > TwisterForge >
Tornado, Apply (the menu's action and the Apply button, as a click does), then the animation
moved to t = 2 s as Play would. Writes "ready" to the log (TWISTERFORGE_GUI_LOG) and returns:
the GUI stays open for the screenshot driver, which quits it."""
import os
import sys

sys.path.insert(0, os.path.join(os.environ["TWISTERFORGE_SOURCE_DIR"], "Testing", "GUI"))
from tfgui import note, new_tornado_applied  # noqa: E402
from paraview import simple  # noqa: E402

tornado = new_tornado_applied()
scene = simple.GetAnimationScene()
scene.UpdateAnimationUsingDataTimeSteps()
scene.AnimationTime = 2.0
simple.SetActiveSource(tornado)
# (no simple.Render(): its first call in a session resets the camera to every visible output, the ground included)
note("ready")
