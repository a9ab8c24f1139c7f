"""Shows the Tornado's Profile output (the funnel profiles r = f(z): one column per keyframe
and the current blend) in a Line Chart View and saves a picture of it.

    pvpython Data/examples/profile_chart.py [SCENE.json] [--time T] [--out profile.png]

In the GUI: select the Tornado's Profile output in the Pipeline Browser, split the view, choose
Line Chart View, and click the eye of Profile; in its display properties set X Array Name to
ArcLength and tick the Radius columns (Series Parameters). The chart follows the time slider.
"""
import argparse
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import twisterforge_paths  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("scene", nargs="?",
                    default=os.path.join(twisterforge_paths.SCENES, "life_cycle.json"))
parser.add_argument("--time", type=float, default=3.0, help="the time shown (s)")
parser.add_argument("--out", default="profile.png")
parser.add_argument("--plugin", default=twisterforge_paths.plugin())
args = parser.parse_args()

from paraview.simple import *  # noqa: E402,F401,F403
LoadPlugin(args.plugin, remote=False, ns=globals())

tornado = Tornado(SceneFile=args.scene, ParticlesPerStep=0)
tornado.UpdatePipeline(args.time)
table = servermanager.Fetch(tornado, idx=4)
columns = [table.GetColumnName(i) for i in range(table.GetNumberOfColumns())]
series = [c for c in columns if c.startswith("Radius")]

chart = CreateView("XYChartView")
chart.ViewSize = [900, 600]
chart.ViewTime = args.time
chart.ChartTitle = "Funnel profiles r = f(z), t = %g s" % args.time
chart.LeftAxisTitle = "r (m)"
chart.BottomAxisTitle = "z (m along the core)"
display = Show(OutputPort(tornado, 4), chart, "XYChartRepresentation")
display.UseIndexForXAxis = 0
display.XArrayName = "ArcLength"
display.SeriesVisibility = series
# The current profile thick and black, the keyframes thin.
thickness = []
for name in series:
    thickness += [name, "4" if name == "Radius" else "2"]
display.SeriesLineThickness = thickness
display.SeriesColor = ["Radius", "0", "0", "0"]
Render(chart)
SaveScreenshot(args.out, chart, ImageResolution=[900, 600])
print("columns:", ", ".join(columns))
print("wrote", os.path.abspath(args.out))
