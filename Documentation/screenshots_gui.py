"""Sets up the ParaView GUI for the user guide's screenshots (run by make_screenshots.sh,
inside `paraview --script=`): the hour-glass example scene loaded into the Tornado's
properties (so the panel shows them), core tube, funnel, dust, and the Profile output in a
Line Chart View beside the render view, at t = 0.4 s. The GUI then stays open for the
screenshot driver, which quits it."""
import os
import sys

root = os.environ["TWISTERFORGE_SOURCE_DIR"]
sys.path.insert(0, os.path.join(root, "Data", "examples"))
from paraview.simple import *  # noqa: F401,F403
LoadPlugin(os.environ["TWISTERFORGE_PLUGIN"], remote=False, ns=globals())
import twisterforge_scene as tfs  # noqa: E402

tornado = Tornado(registrationName="Tornado")
tfs.apply_scene(tornado, os.path.join(root, "Data", "scenes", "hourglass.json"))
view = GetActiveViewOrCreate("RenderView")
tube = Tube(registrationName="Core tube", Input=OutputPort(tornado, 0), Radius=5.0)
tube_display = Show(tube, view)
tube_display.ColorArrayName = ["POINTS", ""]
tube_display.DiffuseColor = [0.2, 0.2, 0.25]
funnel = Show(OutputPort(tornado, 2), view)
ColorBy(funnel, ("POINTS", "ArcLength"))
funnel.Opacity = 0.45
dust = Show(OutputPort(tornado, 1), view)
dust.ColorArrayName = ["POINTS", ""]
dust.DiffuseColor = [0.45, 0.33, 0.2]
dust.AmbientColor = [0.45, 0.33, 0.2]
dust.PointSize = 2
view.OrientationAxesVisibility = 1

layout = GetLayout(view)
layout.SplitHorizontal(0, 0.62)
chart = CreateView("XYChartView")
AssignViewToLayout(view=chart, layout=layout, hint=2)
chart.LeftAxisTitle = "r (m)"
chart.BottomAxisTitle = "z (m)"
profile = Show(OutputPort(tornado, 4), chart, "XYChartRepresentation")
profile.UseIndexForXAxis = 0
profile.XArrayName = "ArcLength"
profile.SeriesVisibility = ["Radius keyframe 0 (t = 0 s)", "Radius"]

scene = GetAnimationScene()
scene.UpdateAnimationUsingDataTimeSteps()
scene.AnimationTime = tornado.TimestepValues[10]
SetActiveView(view)
Render(view)
view.CameraPosition = [1500, -2700, 700]
view.CameraFocalPoint = [60, 20, 480]
view.CameraViewUp = [0, 0, 1]
Render(view)
Render(chart)
SetActiveSource(tornado)
