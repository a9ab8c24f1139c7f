"""Render test (run under xvfb-run): a screenshot of the Tornado's core must not be blank.

Renders the default scene's core through the plug-in at a late frame — the core as a Tube coloured
by ArcLength with "Cool to Warm" (blue at the base, red at the top), over a neutral grey
ground plane, on a neutral dark background — saves it with SaveScreenshot into the test's
output folder, and checks it with vtkPNGReader + numpy: the size asked for; a good fraction
of the pixels differ from the background; both ends of the colour map are present (bluish
and reddish pixels: the ground and background are grey, so only the tube gives colour); and,
with the tube hidden, those coloured pixels are gone (they came from the tube).
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
from paraview.simple import *  # noqa: E402,F401,F403
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402
from vtkmodules.vtkIOImage import vtkPNGReader  # noqa: E402

import tftest  # noqa: E402
from tftest import check  # noqa: E402

tftest.load_plugin(globals())

WIDTH, HEIGHT = 800, 600
BACKGROUND = [0.12, 0.12, 0.12]
GROUND = [0.55, 0.55, 0.55]


def read_png(path):
    reader = vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    nx, ny, _ = image.GetDimensions()
    pixels = vtk_to_numpy(image.GetPointData().GetScalars()).astype(float) / 255.0
    return nx, ny, pixels[:, :3]


def analyse(path, label):
    check(os.path.isfile(path), "%s: no screenshot at %s" % (label, path))
    nx, ny, rgb = read_png(path)
    check((nx, ny) == (WIDTH, HEIGHT), "%s: image is %dx%d, asked for %dx%d"
          % (label, nx, ny, WIDTH, HEIGHT))
    differs = np.abs(rgb - np.array(BACKGROUND)).max(axis=1) > 0.06
    bluish = (rgb[:, 2] - rgb[:, 0] > 0.15)
    reddish = (rgb[:, 0] - rgb[:, 2] > 0.15)
    stats = (differs.mean(), bluish.mean(), reddish.mean())
    print("%s: %.1f %% of the pixels differ from the background, %.2f %% bluish, %.2f %% reddish"
          % (label, 100 * stats[0], 100 * stats[1], 100 * stats[2]), flush=True)
    return stats


def main():
    scene = tftest.load_scene(tftest.DEFAULT_SCENE)
    os.makedirs(tftest.OUTPUT_DIR, exist_ok=True)

    # The default scene without particles: the same core (Python.TornadoSource checks it),
    # without the cost of the particles at a late frame.
    tornado = Tornado(SceneFile=tftest.derived_scene("default_no_particles.json",
                                                     {"particles.per_step": 0}))
    steps = list(tornado.TimestepValues)
    check(len(steps) == scene["time"]["frames"], "%d time steps" % len(steps))
    late = steps[(3 * len(steps)) // 4]
    tornado.UpdatePipeline(late)
    info = tornado.GetDataInformation()
    check(info.GetNumberOfPoints() > 0, "the Core is empty at t = %g" % late)
    length = info.GetPointDataInformation().GetArrayInformation("ArcLength").GetComponentRange(0)[1]
    bounds = info.GetBounds()

    view = CreateView("RenderView")
    view.ViewSize = [WIDTH, HEIGHT]
    view.OrientationAxesVisibility = 0
    view.UseColorPaletteForBackground = 0
    view.BackgroundColorMode = "Single Color"
    view.Background = BACKGROUND
    view.ViewTime = late

    tube = Tube(Input=tornado, Radius=0.015 * length, NumberofSides=24, Capping=1)
    tube_display = Show(tube, view)
    ColorBy(tube_display, ("POINTS", "ArcLength"))
    lut = GetColorTransferFunction("ArcLength")
    lut.ApplyPreset("Cool to Warm", True)
    lut.RescaleTransferFunction(0.0, length)
    tube_display.Specular = 0.0
    # Frame the core (not the ground) from the side, a little from above.
    cx, cy = (bounds[0] + bounds[1]) / 2, (bounds[2] + bounds[3]) / 2
    zc = (bounds[4] + bounds[5]) / 2
    view.CameraFocalPoint = [cx, cy, zc]
    view.CameraPosition = [cx + 0.3 * length, cy - 3.0 * length, zc + 0.5 * length]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.ResetCamera(False)

    # A ground plane (z = 0) around the core's footprint.
    size = 0.6 * (bounds[5] - bounds[4])
    ground = Plane(Origin=[cx - size, cy - size, 0.0], Point1=[cx + size, cy - size, 0.0],
                   Point2=[cx - size, cy + size, 0.0])
    ground_display = Show(ground, view)
    ground_display.ColorArrayName = ["POINTS", ""]
    ground_display.AmbientColor = ground_display.DiffuseColor = GROUND
    ground_display.Specular = 0.0


    shot = os.path.join(tftest.OUTPUT_DIR, "TestTornadoRender.png")
    if os.path.exists(shot):
        os.remove(shot)
    SaveScreenshot(shot, view, ImageResolution=[WIDTH, HEIGHT])
    print("screenshot: " + shot, flush=True)
    differs, bluish, reddish = analyse(shot, "tornado")
    check(differs > 0.10, "only %.1f %% of the pixels differ from the background: blank image?"
          % (100 * differs))
    check(bluish > 0.002, "the low end of the colour map (the base, blue) is missing")
    check(reddish > 0.002, "the high end of the colour map (the top, red) is missing")

    # Without the tube, the coloured pixels are gone: they were the core's.
    Hide(tube, view)
    bare = os.path.join(tftest.OUTPUT_DIR, "TestTornadoRender-ground-only.png")
    SaveScreenshot(bare, view, ImageResolution=[WIDTH, HEIGHT])
    _, bluish_bare, reddish_bare = analyse(bare, "ground only")
    check(bluish_bare < 0.1 * bluish and reddish_bare < 0.1 * reddish,
          "the coloured pixels do not come from the tube")

    # pvpython 5.11 crashes in its teardown (GLXBadContext, or a segfault) when the script
    # exits with a render view still alive: delete it first.
    Delete(view)
    del view


main()
tftest.finish()
