"""The Density port under pvbatch (run under xvfb-run): volume rendering works.

A short run of the default scene with a 64³ density grid: the port is a vtkImageData with
CondensationDensity and DustDensity (particles per m³), whose integral over the grid is the
particle count of each kind (within 1 %, theory.md §4.5); then the port is shown with the
Volume representation, coloured by CondensationDensity with the shipped preset "TwisterForge
Condensation" (Data/TwisterForgePresets.json, both its colours and its opacity) and the
DustDensity with "TwisterForge Dust", saved with SaveScreenshot and checked: a good fraction of
the pixels differ from the black background (more than 1 % for the condensation, which fills
the funnel; more than 0.03 % for the young dust cloud at the base), and none do with the
volume hidden (they came from the volume).
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
from paraview.simple import *  # noqa: E402,F401,F403
from paraview import servermanager  # noqa: E402
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402
from vtkmodules.vtkIOImage import vtkPNGReader  # noqa: E402

import tftest  # noqa: E402
from tftest import check  # noqa: E402

tftest.load_plugin(globals())

WIDTH, HEIGHT = 480, 360
PRESETS = os.path.join(tftest.SOURCE_DIR, "Data", "TwisterForgePresets.json")


def covered(path):
    reader = vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    rgb = vtk_to_numpy(reader.GetOutput().GetPointData().GetScalars()).astype(float)[:, :3]
    return float((rgb.max(axis=1) > 12.0).mean())


def main():
    os.makedirs(tftest.OUTPUT_DIR, exist_ok=True)
    path = tftest.derived_scene("density.json", {"time.frames": 12,
                                                 "particles.density_resolution": 64})
    tornado = Tornado(SceneFile=path)
    errors = tftest.ErrorCapture(tornado)
    last = list(tornado.TimestepValues)[-1]
    tornado.UpdatePipeline(last)

    density = servermanager.Fetch(tornado, idx=8)
    particles = servermanager.Fetch(tornado, idx=1)
    check(density.GetClassName() == "vtkImageData", "Density is a %s" % density.GetClassName())
    check(tuple(density.GetDimensions()) == (64, 64, 64),
          "Density has %s points" % (density.GetDimensions(),))
    kinds = vtk_to_numpy(particles.GetPointData().GetArray("Kind"))
    spacing = density.GetSpacing()
    volume = spacing[0] * spacing[1] * spacing[2]
    for name, kind in (("DustDensity", 0), ("CondensationDensity", 1)):
        array = density.GetPointData().GetArray(name)
        if not check(array is not None, "Density has no %s" % name):
            continue
        values = vtk_to_numpy(array).astype(float)
        count = int((kinds == kind).sum())
        check(count > 0, "no particles of kind %d" % kind)
        integral = values.sum() * volume
        print("%s: %d particles, integral %.3f" % (name, count, integral), flush=True)
        check(abs(integral - count) <= 0.01 * count,
              "%s integrates to %g, the particles are %d" % (name, integral, count))

    check(ImportPresets(PRESETS), "the presets file does not import: %s" % PRESETS)
    view = CreateView("RenderView")
    view.ViewSize = [WIDTH, HEIGHT]
    view.OrientationAxesVisibility = 0
    view.UseColorPaletteForBackground = 0
    view.Background = [0.0, 0.0, 0.0]
    view.ViewTime = last
    port = OutputPort(tornado, 8)
    shots = {}
    for name, preset in (("CondensationDensity", "TwisterForge Condensation"),
                         ("DustDensity", "TwisterForge Dust")):
        display = Show(port, view)
        display.SetRepresentationType("Volume")
        ColorBy(display, ("POINTS", name))
        lut = GetColorTransferFunction(name)
        pwf = GetOpacityTransferFunction(name)
        check(lut.ApplyPreset(preset, True), "the preset %s does not apply" % preset)
        check(pwf.ApplyPreset(preset, True), "the opacity of %s does not apply" % preset)
        display.ScalarOpacityFunction = pwf
        view.CameraPosition = [0.0, -4000.0, 600.0]
        view.CameraFocalPoint = [100.0, 100.0, 450.0]
        view.CameraViewUp = [0.0, 0.0, 1.0]
        view.ResetCamera(False)
        shot = os.path.join(tftest.OUTPUT_DIR, "density_%s.png" % name)
        SaveScreenshot(shot, view, ImageResolution=[WIDTH, HEIGHT])
        Hide(port, view)
        empty = os.path.join(tftest.OUTPUT_DIR, "density_%s_hidden.png" % name)
        SaveScreenshot(empty, view, ImageResolution=[WIDTH, HEIGHT])
        shots[name] = (covered(shot), covered(empty))
        print("%s: %.2f %% of the pixels lit, %.2f %% hidden" %
              (name, 100 * shots[name][0], 100 * shots[name][1]), flush=True)
        # The condensation fills the funnel (> 1 % of the view); the dust is a small cloud at
        # the base after 0.44 s (> 0.03 %, ~50 pixels).
        least = 0.01 if name == "CondensationDensity" else 0.0003
        check(shots[name][0] > least, "%s: the volume lights %.3f %% of the pixels, under %.2f %%"
              % (name, 100 * shots[name][0], 100 * least))
        check(shots[name][1] == 0.0, "%s: pixels lit with the volume hidden" % name)
    check(not errors.errors, "errors: %s" % errors.errors)
    # pvbatch's exit would tear the render window down after Xvfb's GL context (GLXBadContext):
    # the view goes first.
    Delete(view)
    del view
    tftest.finish()


if __name__ == "__main__":
    main()
