"""Run inside the ParaView GUI (scripts/paraview.sh --dr --script=THIS) by RunGuiSmoke.py:
with the plug-in, creates a Tornado in the GUI's pipeline, shows its core, funnel and particles,
advances to a later frame, renders, saves a screenshot, presses Save Scene, and quits with
os._exit (0 when every step worked). The outcome of each step goes to $TWISTERFORGE_GUI_LOG.
"""
import os
import traceback

out = os.environ["TWISTERFORGE_OUTPUT_DIR"]
log = open(os.environ.get("TWISTERFORGE_GUI_LOG", os.path.join(out, "gui.log")), "w")


def note(text):
    log.write(text + "\n")
    log.flush()


status = 1
try:
    from paraview.simple import *  # noqa: F401,F403
    # scripts/paraview.sh loaded the plug-in at start (its plugins file).
    if "Tornado" not in globals():
        LoadPlugin(os.environ["TWISTERFORGE_PLUGIN"], remote=False, ns=globals())
    note("plug-in loaded")
    tornado = Tornado(registrationName="Tornado")
    tornado.ParticlesPerStep = 4
    note("Tornado created")
    view = GetActiveViewOrCreate("RenderView")
    Show(Tube(Input=OutputPort(tornado, 0), Radius=6.0), view)
    funnel = Show(OutputPort(tornado, 2), view)
    funnel.Opacity = 0.4
    Show(OutputPort(tornado, 1), view)
    SetActiveSource(tornado)
    scene = GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    scene.AnimationTime = tornado.TimestepValues[5]
    view.ViewSize = [800, 600]
    ResetCamera(view)
    Render(view)
    note("rendered at t = %g" % scene.AnimationTime)
    SaveScreenshot(os.path.join(out, "gui_smoke.png"), view, ImageResolution=[800, 600])
    note("screenshot saved")
    tornado.SaveSceneFile = os.path.join(out, "gui_saved.json")
    tornado.InvokeCommand("SaveScene")
    note("scene saved: %s" % os.path.isfile(tornado.SaveSceneFile))
    status = 0
except Exception:
    note("FAILED:\n" + traceback.format_exc())
log.close()
os._exit(status)
