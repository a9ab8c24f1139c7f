"""pvpython test of the Tornado source on terrain (theory.md §5).

  1. Data/scenes/rough_terrain.json (a shortened copy): at every checked frame the core's base
     lies on the Terrain output's surface (within 1e-6 m, probed with a vertical line through
     a cell locator: a check independent of the engine's own queries), every particle is on or
     above it, and the Terrain output carries Elevation and unit Normals pointing up.
  2. The Terrain input: the same height field given as an image (XMLImageDataReader, Terrain
     Type heightfield) and as a point set (Image Data To Point Set + Warp By Scalar) gives
     the same TIN and the same core.
  3. Bad terrains through the input and through scene files: NaN elevations, a 1 x 5 image, a
     point set without points, a missing elevation array, a core starting below the terrain,
     a missing file — each an error naming the problem, an empty Core, and the source works
     again once fixed.
  4. Data/scenes/waterspout_sea.json (a shortened copy), a ground that moves (theory.md
     §5.10): the Terrain output at two frames keeps its nodes' (x, y) and moves their heights
     as the closed form h(x, y, t) = sum a cos(k (d . x - c t) + phi) written out here says
     (within 1e-9 m), Elevation is z, and the core's base lies on the water at both times.
  5. Data/terrains/rising_mound.vti.series by the Terrain File property (a height field that
     moves, theory.md §5.11): the Terrain output at t = 3 s is, at its vertices, the linear
     interpolation of the frames at 2 s and 4 s (read here with VTK, within 1e-9 m); the base
     and every particle are on or above it (the cell locator). The same series connected to
     the Terrain input is taken at its first time step: a flat terrain at t = 3 s, no error.
"""
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from paraview import servermanager  # noqa: E402
from paraview.simple import *  # noqa: E402,F401,F403
from vtkmodules.vtkCommonDataModel import vtkCellLocator  # noqa: E402
from vtkmodules.vtkCommonCore import mutable  # noqa: E402

import tftest  # noqa: E402
from tftest import check  # noqa: E402

tftest.load_plugin(globals())

SEA_SCENE = os.path.join(tftest.SOURCE_DIR, "Data", "scenes", "waterspout_sea.json")
ROUGH_SCENE = os.path.join(tftest.SOURCE_DIR, "Data", "scenes", "rough_terrain.json")
ROUGH_VTI = os.path.join(tftest.SOURCE_DIR, "Data", "terrains", "rough_terrain.vti")
BAD_TERRAINS = os.path.join(tftest.SOURCE_DIR, "Testing", "Data", "terrains")


def short_rough_scene(frames):
    scene = tftest.load_scene(ROUGH_SCENE)
    scene["time"]["frames"] = frames
    scene["terrain"]["file"] = ROUGH_VTI
    os.makedirs(tftest.OUTPUT_DIR, exist_ok=True)
    path = os.path.join(tftest.OUTPUT_DIR, "rough_short.json")
    with open(path, "w") as f:
        json.dump(scene, f, indent=1)
    return path


class Surface:
    """Heights of a terrain polydata by vertical lines through a cell locator."""

    def __init__(self, polydata):
        self.data = polydata
        self.locator = vtkCellLocator()
        self.locator.SetDataSet(polydata)
        self.locator.BuildLocator()

    def height(self, x, y):
        t, pos, pcoords, sub = mutable(0.0), [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], mutable(0)
        if not self.locator.IntersectWithLine([x, y, 1e5], [x, y, -1e5], 1e-9, t, pos, pcoords, sub):
            return None
        return pos[2]


def rough_scene_part():
    t = Tornado(SceneFile=short_rough_scene(16))
    errors = tftest.ErrorCapture(t)
    steps = list(t.TimestepValues)
    t.UpdatePipeline(steps[0])
    terrain = servermanager.Fetch(t, idx=5)
    n = terrain.GetNumberOfPoints()
    check(n > 1000 and terrain.GetNumberOfCells() > 1000,
          "Terrain output: %d points, %d cells" % (n, terrain.GetNumberOfCells()))
    elevation = tftest.array_of(terrain.GetPointData(), "Elevation")
    normals = tftest.array_of(terrain.GetPointData(), "Normals")
    if check(elevation is not None and normals is not None, "Terrain output: no Elevation/Normals"):
        pts = tftest.points_of(terrain)
        check(abs(elevation - pts[:, 2]).max() == 0.0, "Elevation is not the points' z")
        lengths = (normals ** 2).sum(axis=1) ** 0.5
        check(abs(lengths - 1).max() < 1e-12 and normals[:, 2].min() > 0.0,
              "Normals are not unit vectors pointing up")
    surface = Surface(terrain)
    worst_base = worst_particle = 0.0
    checked = 0
    for frame in (0, 5, 10, 15):
        t.UpdatePipeline(steps[frame])
        core = servermanager.Fetch(t, idx=0)
        base = core.GetPoint(0)
        h = surface.height(base[0], base[1])
        if check(h is not None, "frame %d: the base is off the terrain" % frame):
            worst_base = max(worst_base, abs(base[2] - h))
        particles = servermanager.Fetch(t, idx=1)
        m = particles.GetNumberOfPoints()
        for i in range(0, m, max(1, m // 400)):
            p = particles.GetPoint(i)
            hp = surface.height(p[0], p[1])
            check(hp is not None, "frame %d: particle %d off the terrain" % (frame, i))
            if hp is not None:
                worst_particle = max(worst_particle, hp - p[2])
                checked += 1
    print("rough terrain: base within %.3g m of the surface, %d particles checked, the lowest "
          "%.3g m under it" % (worst_base, checked, max(worst_particle, 0.0)), flush=True)
    check(worst_base <= 1e-6, "the base is %.3g m off the surface" % worst_base)
    check(worst_particle <= 1e-6, "a particle is %.3g m below the surface" % worst_particle)
    check(checked > 50, "only %d particles to check" % checked)
    check(not errors.errors, "errors on the rough-terrain scene:\n" + errors.text())
    Delete(t)


def input_part():
    image = XMLImageDataReader(FileName=[ROUGH_VTI])
    a = Tornado(Terrain=image, TerrainType=1, TimeFrames=4, ParticlesPerStep=2)
    a.TerrainArray = "elevation"
    errors = tftest.ErrorCapture(a)
    steps = list(a.TimestepValues)
    a.UpdatePipeline(steps[3])
    check(not errors.errors, "image input: errors\n" + errors.text())
    tin = servermanager.Fetch(a, idx=5)
    check(tin.GetNumberOfPoints() == 201 * 161,
          "image input: the TIN has %d points, the image %d" % (tin.GetNumberOfPoints(), 201 * 161))
    core_a = tftest.points_of(servermanager.Fetch(a, idx=0))

    warped = WarpByScalar(Input=ImageDatatoPointSet(Input=image), Scalars=["POINTS", "elevation"])
    b = Tornado(Terrain=warped, TerrainType=1, TimeFrames=4, ParticlesPerStep=2)
    errors_b = tftest.ErrorCapture(b)
    b.UpdatePipeline(steps[3])
    check(not errors_b.errors, "point-set input: errors\n" + errors_b.text())
    core_b = tftest.points_of(servermanager.Fetch(b, idx=0))
    check(core_a.shape == core_b.shape and abs(core_a - core_b).max() < 1e-6,
          "the image and the point set of the same samples give different cores")
    # A plane terrain ignores the input (pvpython connects the active source by default).
    b.TerrainType = 0
    b.UpdatePipeline(steps[3])
    check(servermanager.Fetch(b, idx=5).GetNumberOfPoints() == 4,
          "Terrain Type plane: the Terrain output is not the plane's square")
    check(not errors_b.errors, "plane with an input: errors\n" + errors_b.text())
    Delete(b)
    Delete(warped)
    Delete(a)
    return image


def expect_error(t, errors, label, needles):
    errors.clear()
    core = tftest.fetch(t, 0.04)
    check(core.GetNumberOfPoints() == 0, "%s: the Core has %d points" % (label, core.GetNumberOfPoints()))
    text = errors.text()
    if check(errors.errors, "%s: no error reported" % label):
        print("%s -> %s" % (label, errors.errors[0].strip().splitlines()[-1]), flush=True)
    for needle in needles:
        check(needle in text, "%s: the error does not name %r:\n%s" % (label, needle, text))


def expect_working(t, errors, label):
    errors.clear()
    core = tftest.fetch(t, 0.04)
    check(core.GetNumberOfPoints() >= 2, "%s: after the fix the Core has %d points"
          % (label, core.GetNumberOfPoints()))
    check(not errors.errors, "%s: errors after the fix:\n%s" % (label, errors.text()))


def bad_input_part(good):
    t = Tornado(Terrain=good, TerrainType=1, TimeFrames=3, ParticlesPerStep=2)
    t.TerrainArray = "elevation"
    errors = tftest.ErrorCapture(t)
    expect_working(t, errors, "good terrain input")
    cases = [
        ("NaN elevation", "nan_elevation.vti", None,
         ["Terrain input", "elevation at grid sample (2, 2)", "nan", "must be finite"]),
        ("1 x 5 image", "one_by_five.vti", None, ["Terrain input", "1 x 5 grid", "at least 2 x 2"]),
        ("no points", "no_points.vtp", None, ["Terrain input", "no points"]),
        ("missing array", "height_array.vti", ["POINTS", "no_such_array"],
         ["no elevation array \"no_such_array\"", "\"height\""]),
        ("core below the terrain", "hill.vti", None, ["core.points", "starts below the terrain"]),
    ]
    for label, name, array, needles in cases:
        path = os.path.join(BAD_TERRAINS, name)
        reader = (XMLPolyDataReader if name.endswith(".vtp") else XMLImageDataReader)(FileName=[path])
        t.Terrain = reader
        t.TerrainArray = (array[1] if array else "elevation")
        expect_error(t, errors, "input: " + label, needles)
        t.Terrain = good
        t.TerrainArray = "elevation"
        expect_working(t, errors, "input: " + label + ", fixed")
        Delete(reader)
    Delete(t)

    s = Tornado(SceneFile=short_rough_scene(3))
    errors = tftest.ErrorCapture(s)
    expect_working(s, errors, "rough scene file")
    files = [
        ("bad_terrain_nan.json", ["terrain.file", "elevation at grid sample (2, 2)"]),
        ("bad_terrain_1xn.json", ["terrain.file", "1 x 5 grid"]),
        ("bad_terrain_no_points.json", ["terrain.file", "no points"]),
        ("bad_terrain_missing_array.json", ["terrain.file", "no elevation array \"elevation\""]),
        ("bad_terrain_below.json", ["core.points", "starts below the terrain"]),
        ("bad_terrain_missing_file.json", ["terrain.file", "no_such_dem.vti", "cannot open"]),
    ]
    for name, needles in files:
        s.SceneFile = os.path.join(tftest.BAD_SCENES, name)
        expect_error(s, errors, name, needles)
        s.SceneFile = short_rough_scene(3)
        expect_working(s, errors, name + ", fixed")
    Delete(s)


def sea_height(terrain, x, y, t):
    """The sea's closed form from the scene's wave keys (defaults as scene-file.md says)."""
    import math
    defaults = [(0.6, 60.0, 0.0, 0.0, 0.0), (0.3, 25.0, 35.0, 0.0, 90.0), (0.0, 12.0, -40.0, 0.0, 0.0)]
    h = 0.0 * x
    for n, (a0, l0, d0, c0, p0) in enumerate(defaults, start=1):
        get = lambda name, default: float(terrain.get("wave%d_%s" % (n, name), default))
        a, lam, d, c, phi = (get("amplitude", a0), get("wavelength", l0), get("direction", d0),
                             get("speed", c0), get("phase", p0))
        if c == 0.0:
            c = math.sqrt(9.81 * lam / (2 * math.pi))
        k = 2 * math.pi / lam
        dx, dy = math.cos(math.radians(d)), math.sin(math.radians(d))
        h = h + a * np.cos(k * (dx * x + dy * y - c * t) + math.radians(phi))
    return h


def sea_part():
    scene = tftest.load_scene(SEA_SCENE)
    scene["time"]["frames"] = 6
    scene["particles"]["per_step"] = 1
    scene["particles"]["condensation_per_step"] = 0
    os.makedirs(tftest.OUTPUT_DIR, exist_ok=True)
    path = os.path.join(tftest.OUTPUT_DIR, "sea_short.json")
    with open(path, "w") as f:
        json.dump(scene, f, indent=1)
    t = Tornado(SceneFile=path)
    errors = tftest.ErrorCapture(t)
    steps = list(t.TimestepValues)
    frames = {}
    for time in (steps[0], steps[5]):
        t.UpdatePipeline(time)
        terrain = servermanager.Fetch(t, idx=5)
        core = servermanager.Fetch(t, idx=0)
        check(not errors.errors, "sea: errors %s" % errors.text())
        pts = tftest.points_of(terrain)
        elevation = tftest.array_of(terrain.GetPointData(), "Elevation")
        check(len(pts) > 1000 and terrain.GetNumberOfCells() > 1000,
              "sea: Terrain output has %d points" % len(pts))
        if elevation is not None:
            check(abs(elevation - pts[:, 2]).max() == 0.0, "sea: Elevation is not the points' z")
        want = sea_height(scene["terrain"], pts[:, 0], pts[:, 1], time)
        err = abs(pts[:, 2] - want).max()
        check(err < 1e-9, "sea at t = %g: the Terrain points are %.3g m off the closed form" % (time, err))
        base = tftest.points_of(core)[0]
        hb = sea_height(scene["terrain"], np.array([base[0]]), np.array([base[1]]), time)[0]
        check(abs(base[2] - hb) < 1e-9, "sea at t = %g: the base is %.3g m off the water" % (time, base[2] - hb))
        frames[time] = pts
    a, b = frames[steps[0]], frames[steps[5]]
    # The same lattice near the base (the grid follows the base by whole cells), other heights.
    common = {(round(x, 6), round(y, 6)): z for x, y, z in a}
    moved = [abs(z - common[(round(x, 6), round(y, 6))]) for x, y, z in b
             if (round(x, 6), round(y, 6)) in common]
    check(len(moved) > 0.5 * len(b), "sea: the two frames share only %d of %d nodes" % (len(moved), len(b)))
    check(len(moved) > 0 and max(moved) > 0.05,
          "sea: the water did not move between t = %g and %g (%.3g m at most)"
          % (steps[0], steps[5], max(moved) if moved else 0.0))
    Delete(t)


def series_part():
    from vtkmodules.vtkIOXML import vtkXMLImageDataReader
    folder = os.path.join(tftest.SOURCE_DIR, "Data", "terrains")
    series = os.path.join(folder, "rising_mound.vti.series")
    t = Tornado(Terrain=None, TerrainType=1, TerrainFile=series, TimeFrames=8,
                TimeFrameInterval=0.5, ParticlesPerStep=2, ParticlesCondensationPerStep=0)
    errors = tftest.ErrorCapture(t)
    t.UpdatePipeline(3.0)
    check(not errors.errors, "series: errors %s" % errors.text())
    terrain = servermanager.Fetch(t, idx=5)
    pts = tftest.points_of(terrain)
    grids = []
    for name in ("rising_mound_001.vti", "rising_mound_002.vti"):  # t = 2 s and 4 s
        reader = vtkXMLImageDataReader()
        reader.SetFileName(os.path.join(folder, name))
        reader.Update()
        image = reader.GetOutput()
        grids.append(tftest.array_of(image.GetPointData(), "elevation").astype(float))
    origin, spacing, nx = image.GetOrigin(), image.GetSpacing(), image.GetDimensions()[0]
    node = (np.rint((pts[:, 1] - origin[1]) / spacing[1]).astype(int) * nx +
            np.rint((pts[:, 0] - origin[0]) / spacing[0]).astype(int))
    want = 0.5 * grids[0][node] + 0.5 * grids[1][node]
    err = abs(pts[:, 2] - want).max()
    check(len(pts) == 64 * 64 and err < 1e-9,
          "series at t = 3: %d Terrain points, %.3g m off the interpolated frames" % (len(pts), err))
    check(pts[:, 2].max() > 4.0, "series at t = 3: the mound is %.3g m high" % pts[:, 2].max())
    surface = Surface(terrain)
    base = tftest.points_of(servermanager.Fetch(t, idx=0))[0]
    hb = surface.height(base[0], base[1])
    check(hb is not None and abs(base[2] - hb) < 1e-6,
          "series at t = 3: the base (z = %g) is off the surface (%s)" % (base[2], hb))
    particles = tftest.points_of(servermanager.Fetch(t, idx=1))
    below = [p for p in particles[::7] if (surface.height(p[0], p[1]) or -1e9) > p[2] + 1e-6]
    check(len(particles) > 0 and not below,
          "series at t = 3: %d of %d particles checked below the surface" % (len(below), len(particles[::7])))
    Delete(t)
    # A series on the Terrain input: taken at its first time step (flat), whatever time.
    frames = OpenDataFile(series)
    check(list(frames.TimestepValues) == [0.0, 2.0, 4.0, 6.0, 8.0],
          "series: ParaView reads the times %r" % (list(frames.TimestepValues),))
    t = Tornado(Terrain=frames, TerrainType=1, TimeFrames=8, TimeFrameInterval=0.5,
                ParticlesPerStep=2, ParticlesCondensationPerStep=0)
    errors = tftest.ErrorCapture(t)
    t.UpdatePipeline(3.0)
    check(not errors.errors, "series input: errors %s" % errors.text())
    z = servermanager.Fetch(t, idx=5).GetBounds()[4:6]
    check(z == (0.0, 0.0), "series input at t = 3: the terrain's z range is %r, not frame 0's" % (z,))
    Delete(t)
    Delete(frames)


sea_part()
series_part()
rough_scene_part()
good = input_part()
bad_input_part(good)
tftest.finish()
