#!/usr/bin/python3
"""Generates the terrain files of the examples and of the tests (run by hand; the outputs are
committed). Needs /usr/bin/python3 with ParaView's VTK (python3-paraview).

  Data/terrains/rough_terrain.vti   the rough terrain of Data/scenes/rough_terrain.json (the
                                    paper's Fig. 12): 201 x 161 samples every 5 m over
                                    x in [-300, 700], y in [-400, 400], point array
                                    "elevation" (float32); rolling hills (about 30 m) with
                                    ridges and bumps, h(0, 0) = 0 where the core stands
  Testing/Data/terrains/*           small bad terrains for the error tests: a NaN elevation,
                                    a 1 x 5 image, a polydata without points, an image whose
                                    array is named "height"

    /usr/bin/python3 scripts/make_terrains.py
"""
import math
import os

from vtkmodules.vtkCommonCore import vtkFloatArray, vtkPoints
from vtkmodules.vtkCommonDataModel import vtkImageData, vtkPolyData
from vtkmodules.vtkIOXML import vtkXMLImageDataWriter, vtkXMLPolyDataWriter

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def rough(x, y):
    """Rolling hills, a ridge across the track and small bumps (metres)."""
    hills = 18.0 * math.sin(2 * math.pi * x / 520.0 + 0.7) * math.cos(2 * math.pi * y / 610.0)
    ridge = 14.0 * math.exp(-((x - 0.45 * y - 70.0) / 45.0) ** 2)
    bumps = (4.0 * math.sin(2 * math.pi * (x + 0.8 * y) / 97.0) *
             math.cos(2 * math.pi * (0.6 * x - y) / 131.0) +
             1.5 * math.sin(2 * math.pi * x / 37.0) * math.sin(2 * math.pi * y / 43.0))
    return hills + ridge + bumps


def image(nx, ny, origin, spacing, name, values):
    img = vtkImageData()
    img.SetDimensions(nx, ny, 1)
    img.SetOrigin(origin[0], origin[1], 0.0)
    img.SetSpacing(spacing[0], spacing[1], 1.0)
    a = vtkFloatArray()
    a.SetName(name)
    a.SetNumberOfTuples(nx * ny)
    for k, v in enumerate(values):
        a.SetValue(k, v)
    img.GetPointData().AddArray(a)
    return img


def write_image(img, path):
    w = vtkXMLImageDataWriter()
    w.SetFileName(path)
    w.SetInputData(img)
    w.SetDataModeToAppended()
    w.SetCompressorTypeToZLib()
    w.EncodeAppendedDataOff()
    assert w.Write() == 1, path
    print("wrote %s (%d bytes)" % (os.path.relpath(path, ROOT), os.path.getsize(path)))


def main():
    nx, ny, x0, y0, h = 201, 161, -300.0, -400.0, 5.0
    base = rough(0.0, 0.0)
    values = [rough(x0 + i * h, y0 + j * h) - base for j in range(ny) for i in range(nx)]
    os.makedirs(os.path.join(ROOT, "Data", "terrains"), exist_ok=True)
    write_image(image(nx, ny, (x0, y0), (h, h), "elevation", values),
                os.path.join(ROOT, "Data", "terrains", "rough_terrain.vti"))
    print("relief: %.1f .. %.1f m" % (min(values), max(values)))

    bad = os.path.join(ROOT, "Testing", "Data", "terrains")
    os.makedirs(bad, exist_ok=True)
    flat = [0.0] * 25
    nan = list(flat)
    nan[12] = float("nan")
    write_image(image(5, 5, (-100, -100), (50, 50), "elevation", nan),
                os.path.join(bad, "nan_elevation.vti"))
    write_image(image(1, 5, (-100, -100), (50, 50), "elevation", [0.0] * 5),
                os.path.join(bad, "one_by_five.vti"))
    write_image(image(5, 5, (-100, -100), (50, 50), "height", flat),
                os.path.join(bad, "height_array.vti"))
    hill = [40.0 * math.exp(-((i - 2) ** 2 + (j - 2) ** 2) / 2.0) for j in range(5) for i in range(5)]
    write_image(image(5, 5, (-100, -100), (50, 50), "elevation", hill),
                os.path.join(bad, "hill.vti"))
    empty = vtkPolyData()
    empty.SetPoints(vtkPoints())
    w = vtkXMLPolyDataWriter()
    w.SetFileName(os.path.join(bad, "no_points.vtp"))
    w.SetInputData(empty)
    assert w.Write() == 1
    print("wrote Testing/Data/terrains/no_points.vtp")


if __name__ == "__main__":
    main()
