"""Renders PNG frames of a TwisterForge run, for the demo (scripts/demo.sh).

  xvfb-run -a /usr/bin/pvbatch scripts/demo_render.py --pvd OUT/tornado.pvd --out OUT \
      [--scene SCENE.json] [--every K] [--size 1280x720]

Reads the time series the command line wrote (tornado.pvd: core_NNNN.vtp with field data
Time) and writes OUT/frame_NNNN.png, NNNN being the simulation frame of core_NNNN.vtp; with
--every K only every K-th frame (and always the last one) is rendered.

What a frame shows: the vortex core as a tube coloured by speed (|Velocity|, one colour scale
for the whole run), the ground with a 100 m grid, the core's shadow on it, the track of the
tornado's base so far, the cloud deck the core hangs from (ground and deck fade into the haze
of the horizon), a title (the scene's name), the time and the colour bar. The camera is fixed
for the whole run, looks across the wind from just above the ground, and frames everything
the core sweeps through. A plane ground is drawn horizontal at the height of terrain.point (a
tilted terrain plane is drawn horizontal too). A heightfield terrain (terrain.type
"heightfield") is drawn from OUT/terrain.vtp, the surface the command line wrote, shaded and
coloured by elevation, with the far ground (haze) just below its lowest point; the camera then
looks down a little more steeply, and the grid and the core's shadow are left out (they would
cut through the hills).

The script reads the .pvd rather than re-running the simulation through the plug-in: the
frames then show exactly the files the demo leaves behind (the run of record), the
simulation runs once at full speed in the command line, and the PNGs can be re-rendered
(other size, other --every) without simulating again. It needs only Debian's ParaView, run by
pvbatch (whose Python is /usr/bin/python3), not the plug-in.
"""
import argparse
import json
import math
import os
import sys
import time as clock
import xml.etree.ElementTree as ElementTree

from paraview.simple import (Calculator, ColorBy, CreateView, Disk,
                             GetColorTransferFunction, GetScalarBar, Plane, PolyLineSource,
                             SaveScreenshot, Show, Text, Tube, XMLPolyDataReader)
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

# Colours (RGB in [0, 1]).
GROUND = [0.33, 0.36, 0.22]        # late-summer grass
GRID = [0.29, 0.32, 0.19]          # opaque lines, a shade darker than the grass
CLOUD = [0.24, 0.26, 0.30]
TRACK = [0.55, 0.40, 0.24]         # churned earth
TEXT = [0.97, 0.97, 0.97]
FUNNEL = [0.78, 0.80, 0.82]        # condensation: a pale grey skin
DUST_NEW = [0.36, 0.27, 0.18]      # fresh dust: dark earth
DUST_OLD = [0.80, 0.76, 0.70]      # old dust, high up: pale
DEBRIS = [0.20, 0.15, 0.10]        # debris: dark wood and earth
WOOD = [0.72, 0.55, 0.33]          # planks
HAZE = [0.58, 0.62, 0.66]          # the bright haze at the horizon, under the cloud base


def parse_arguments(argv):
    parser = argparse.ArgumentParser(description="Render PNG frames of a TwisterForge run.")
    parser.add_argument("--pvd", required=True, help="tornado.pvd written by twisterforge run")
    parser.add_argument("--out", required=True, help="folder for frame_NNNN.png")
    parser.add_argument("--scene", help="the scene file (for its name and ground plane)")
    parser.add_argument("--every", type=int, default=1, help="render every K-th frame (default 1)")
    parser.add_argument("--size", default="1280x720", help="image size WxH (default 1280x720)")
    parser.add_argument("--title", help="title (default: the scene's name)")
    args = parser.parse_args(argv)
    if args.every < 1:
        parser.error("--every must be >= 1")
    try:
        w, h = (int(v) for v in args.size.lower().split("x"))
    except ValueError:
        w = h = 0
    if w < 64 or h < 64:
        parser.error("--size must be WxH, at least 64x64, got %r" % args.size)
    args.resolution = [w, h]
    return args


def read_series(pvd):
    """(time, file) of the core of every frame of the collection, in time order. The
    collection may hold other parts per frame (particles_NNNN.vtp, funnel_NNNN.vtp): the core
    is core_NNNN.vtp, part 0."""
    root = ElementTree.parse(pvd).getroot()
    folder = os.path.dirname(os.path.abspath(pvd))
    sets = list(root.iter("DataSet"))
    cores = [d for d in sets if os.path.basename(d.get("file", "")).startswith("core_")]
    if not cores:
        cores = [d for d in sets if d.get("part", "0") == "0"]
    items = [(float(d.get("timestep")), os.path.join(folder, d.get("file"))) for d in cores]
    if not items:
        sys.exit("demo_render: %s lists no core_NNNN.vtp" % pvd)
    return sorted(items)


def read_part(pvd, prefix):
    """(time, file) of the files named prefix_NNNN.vtp in the collection, in time order (the
    particles and the funnel: parts 1 and 2); empty when the run wrote none."""
    root = ElementTree.parse(pvd).getroot()
    folder = os.path.dirname(os.path.abspath(pvd))
    return sorted((float(d.get("timestep")), os.path.join(folder, d.get("file")))
                  for d in root.iter("DataSet")
                  if os.path.basename(d.get("file", "")).startswith(prefix + "_"))


def survey(series):
    """Bounds of the core over the whole run, the top of its colour scale, and the base of
    each frame. The scale tops at the 98th percentile of every vertex speed of the run, not at
    its maximum: the first frames carry a short transient at the base (a kink at the ground
    between the core and its image) several times faster than the rest, which would otherwise
    leave the whole run in the bottom colours."""
    bounds = [math.inf, -math.inf] * 3
    speeds = []
    bases = []
    reader = vtkXMLPolyDataReader()
    for _, path in series:
        reader.SetFileName(path)
        reader.Update()
        core = reader.GetOutput()
        if core.GetNumberOfPoints() == 0:
            sys.exit("demo_render: %s holds no core" % path)
        b = core.GetBounds()
        for i in range(3):
            bounds[2 * i] = min(bounds[2 * i], b[2 * i])
            bounds[2 * i + 1] = max(bounds[2 * i + 1], b[2 * i + 1])
        velocity = core.GetPointData().GetArray("Velocity")
        if velocity is not None:
            speeds.extend(math.sqrt(sum(c * c for c in velocity.GetTuple3(i)))
                          for i in range(velocity.GetNumberOfTuples()))
        bases.append(core.GetPoint(0))
    speeds.sort()
    top = speeds[min(len(speeds) - 1, int(0.98 * len(speeds)))] if speeds else 1.0
    step = 10.0 if top > 20 else 1.0
    return bounds, max(step, math.ceil(top / step) * step), bases


def fit_camera(camera_dir, up, bounds, view_angle, aspect, margin):
    """Distance along camera_dir (unit, focal point → camera) at which the box fits the view."""
    def sub(a, b): return [a[i] - b[i] for i in range(3)]
    def dot(a, b): return sum(a[i] * b[i] for i in range(3))
    def cross(a, b): return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                             a[0] * b[1] - a[1] * b[0]]
    right = cross([-c for c in camera_dir], up)
    n = math.sqrt(dot(right, right))
    right = [c / n for c in right]
    true_up = cross(right, [-c for c in camera_dir])
    center = [(bounds[2 * i] + bounds[2 * i + 1]) / 2 for i in range(3)]
    tan_v = math.tan(math.radians(view_angle) / 2) / margin
    tan_h = tan_v * aspect
    distance = 0.0
    for corner in range(8):
        p = [bounds[2 * i + ((corner >> i) & 1)] for i in range(3)]
        d = sub(p, center)
        toward = dot(d, camera_dir)  # how much closer to the camera than the centre
        distance = max(distance, toward + abs(dot(d, true_up)) / tan_v,
                       toward + abs(dot(d, right)) / tan_h)
    return center, distance


def main(argv):
    args = parse_arguments(argv)
    started = clock.time()
    series = read_series(args.pvd)
    bounds, speed_scale, bases = survey(series)
    scene = {}
    if args.scene:
        with open(args.scene) as f:
            scene = json.load(f)
    title = args.title or scene.get("name") or "TwisterForge tornado"
    ground_z = float(scene.get("terrain", {}).get("point", [0, 0, 0])[2])
    terrain_file = os.path.join(os.path.dirname(os.path.abspath(args.pvd)), "terrain.vtp")
    heightfield = (scene.get("terrain", {}).get("type") == "heightfield" and
                   os.path.isfile(terrain_file))
    if heightfield:
        r = vtkXMLPolyDataReader()
        r.SetFileName(terrain_file)
        r.Update()
        tb = r.GetOutput().GetBounds()
        ground_z = tb[4] - 1.0
        terrain_range = (tb[4], tb[5])
    wind = scene.get("core", {}).get("wind", [0.0, 0.0, 0.0])

    def font(points):
        """Font sizes are for 720 lines: scaled with the image height."""
        return max(8, int(round(points * args.resolution[1] / 720.0)))

    x0, x1, y0, y1, z0, z1 = bounds
    height = max(z1 - ground_z, 1.0)
    reach = max(x1 - x0, y1 - y0, 0.6 * height)
    radius = max(0.016 * height, 1.0)      # the tube: a rope tornado's visible core
    cloud_z = z1 + 0.01 * height           # the cloud base the core hangs from
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2

    # A fixed camera, looking across the wind (the tornado travels across the picture) from
    # a little above the ground, framing the core over the whole run.
    wh = math.hypot(wind[0], wind[1])
    across = [-wind[1] / wh, wind[0] / wh] if wh > 1e-9 else [0.0, -1.0]
    elevation = math.radians(12.0 if heightfield else 4.0)
    camera_dir = [-across[0] * math.cos(elevation), -across[1] * math.cos(elevation),
                  math.sin(elevation)]
    frame_box = [x0 - radius, x1 + radius, y0 - radius, y1 + radius, ground_z, cloud_z]
    aspect = args.resolution[0] / args.resolution[1]
    center, distance = fit_camera(camera_dir, [0, 0, 1], frame_box, 30.0, aspect, margin=1.15)
    camera = [center[i] + distance * camera_dir[i] for i in range(3)]

    view = CreateView("RenderView")
    view.ViewSize = args.resolution
    view.OrientationAxesVisibility = 0
    view.UseColorPaletteForBackground = 0
    # The ground and the cloud deck fill the view but for a thin line at the horizon: the
    # bright haze under the cloud base.
    view.BackgroundColorMode = "Single Color"
    view.Background = HAZE
    view.UseFXAA = 1
    view.EnableRenderOnInteraction = 0
    view.CameraViewAngle = 30.0
    view.CameraFocalPoint = center
    view.CameraPosition = camera
    view.CameraViewUp = [0.0, 0.0, 1.0]

    # The ground and the cloud deck reach far enough for their edges to lie at the horizon,
    # and fade into the haze of the horizon with their distance from the camera (aerial
    # perspective: a vertex colour by distance, as VTK has no fog). The grid covers the near
    # field only.
    far = 200.0 * max(reach, height)
    near = distance

    def hazy(name, source, colour):
        """Shows `source` coloured from `colour` (near) to HAZE (far) by distance."""
        haze = Calculator(Input=source, ResultArrayName=name,
                          Function="sqrt((coordsX - %r)^2 + (coordsY - %r)^2)"
                                   % (camera[0], camera[1]))
        d = Show(haze, view)
        ColorBy(d, ("POINTS", name))
        lut = GetColorTransferFunction(name)
        lut.AutomaticRescaleRangeMode = "Never"
        lut.ColorSpace = "RGB"
        # Farther than 6 × near, the colour clamps to HAZE; no discretization (banding).
        lut.RGBPoints = [0.0] + colour + [near] + colour + [6.0 * near] + HAZE
        lut.Discretize = 0
        # Unlit: a flat plane gains nothing from shading, and its far colour must be HAZE
        # exactly, the background's colour at the horizon.
        d.Ambient, d.Diffuse, d.Specular = 1.0, 0.0, 0.0
        d.SetScalarBarVisibility(view, False)
        return d

    def horizontal_disk(z):
        """A disk around the camera out to `far`, its rings spaced geometrically (fine near the
        camera, coarse far away) so that the haze ramp is smooth everywhere."""
        disk = Disk(InnerRadius=1e-4, OuterRadius=1.0, RadialResolution=240,
                    CircumferentialResolution=360)
        r0 = 1.0
        rate = math.log(far / r0)
        return Calculator(Input=disk, CoordinateResults=1, ResultArrayName="Placed",
                          Function="(%r + coordsX*%r*exp(%r*mag(coords))/mag(coords))*iHat + "
                                   "(%r + coordsY*%r*exp(%r*mag(coords))/mag(coords))*jHat + "
                                   "%r*kHat" % (camera[0], r0, rate, camera[1], r0, rate, z))

    hazy("GroundHaze", horizontal_disk(ground_z), GROUND)
    if heightfield:
        # The terrain itself: lit (its relief shows by its shading), coloured by elevation from
        # dark valley grass to pale, dry hilltops.
        terrain = XMLPolyDataReader(FileName=[terrain_file])
        d = Show(terrain, view)
        ColorBy(d, ("POINTS", "Elevation"))
        tlut = GetColorTransferFunction("Elevation")
        tlut.ColorSpace = "RGB"
        tlut.AutomaticRescaleRangeMode = "Never"
        lo, hi = terrain_range
        tlut.RGBPoints = [lo] + [0.22, 0.27, 0.14] + [0.5 * (lo + hi)] + GROUND + \
                         [hi] + [0.62, 0.58, 0.42]
        d.Ambient, d.Diffuse, d.Specular = 0.25, 0.85, 0.0
        d.Interpolation = "Gouraud"
        d.SetScalarBarVisibility(view, False)
    grid = 100.0
    half = 2.5 * near
    gx0, gy0 = math.floor((cx - half) / grid) * grid, math.floor((cy - half) / grid) * grid
    cells = int(math.ceil(2 * half / grid))
    lift = ground_z + 0.005 * height
    lines = Plane(Origin=[gx0, gy0, lift], Point1=[gx0 + cells * grid, gy0, lift],
                  Point2=[gx0, gy0 + cells * grid, lift], XResolution=cells, YResolution=cells)
    if not heightfield:
        d = hazy("GridHaze", lines, GRID)
        d.SetRepresentationType("Wireframe")
    hazy("CloudHaze", horizontal_disk(cloud_z), CLOUD)

    # The core, read from the series the command line wrote.
    # A file series of the core's files only: ParaView numbers its steps 0, 1, ... (the
    # frames); the time in seconds comes from the collection.
    reader = XMLPolyDataReader(FileName=[path for _, path in series])
    tube = Tube(Input=reader, Radius=radius, NumberofSides=32, Capping=1)
    speed = Calculator(Input=tube, ResultArrayName="Speed", Function="mag(Velocity)")
    d = Show(speed, view)
    ColorBy(d, ("POINTS", "Speed"))
    lut = GetColorTransferFunction("Speed")
    lut.ApplyPreset("Turbo", True)
    lut.RescaleTransferFunction(0.0, speed_scale)
    lut.AutomaticRescaleRangeMode = "Never"
    d.Specular = 0.35
    d.SpecularPower = 40.0
    d.Ambient = 0.15
    d.Diffuse = 0.9
    bar = GetScalarBar(lut, view)
    bar.Title = "Speed of the vortex core (m/s)"
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = TEXT
    bar.TitleFontSize = font(16)
    bar.LabelFontSize = font(14)
    bar.WindowLocation = "Any Location"
    bar.Position = [0.90, 0.20]
    bar.ScalarBarLength = 0.5
    bar.RangeLabelFormat = "%.0f"
    bar.LabelFormat = "%.0f"
    d.SetScalarBarVisibility(view, True)

    # The funnel (the profile swept around the curved core) as a faint translucent skin, and
    # the dust: the particles swept up through it, as small points coloured by their age.
    funnels = read_part(args.pvd, "funnel")
    if len(funnels) == len(series):
        funnel = XMLPolyDataReader(FileName=[path for _, path in funnels])
        d = Show(funnel, view)
        d.ColorArrayName = ["POINTS", ""]
        d.AmbientColor = d.DiffuseColor = FUNNEL
        d.Opacity = 0.18
        d.Specular = 0.0
    dusts = read_part(args.pvd, "particles")
    if len(dusts) == len(series):
        dust = XMLPolyDataReader(FileName=[path for _, path in dusts])
        d = Show(dust, view)
        d.SetRepresentationType("Points")
        d.PointSize = max(1.0, 2.0 * args.resolution[1] / 720.0)
        ColorBy(d, ("POINTS", "Age"))
        dust_lut = GetColorTransferFunction("Age")
        dust_lut.ColorSpace = "RGB"
        dust_lut.AutomaticRescaleRangeMode = "Never"
        # Fresh dust is dark earth, older dust high in the funnel pales into the cloud.
        dust_lut.RGBPoints = [0.0] + DUST_NEW + [6.0] + DUST_OLD
        d.SetScalarBarVisibility(view, False)
        d.Ambient, d.Diffuse, d.Specular = 0.6, 0.4, 0.0

    # Debris: the pieces the tornado picked up, as dark points; solids: the planks,
    # wood-coloured, those of pieces whose joints snapped a shade darker.
    debris = read_part(args.pvd, "debris")
    if len(debris) == len(series):
        pieces = XMLPolyDataReader(FileName=[path for _, path in debris])
        d = Show(pieces, view)
        d.SetRepresentationType("Points")
        d.PointSize = max(2.0, 3.0 * args.resolution[1] / 720.0)
        d.ColorArrayName = ["POINTS", ""]
        d.AmbientColor = d.DiffuseColor = DEBRIS
        d.Ambient, d.Diffuse, d.Specular = 0.5, 0.5, 0.0
    solids = read_part(args.pvd, "solids")
    if len(solids) == len(series):
        planks = XMLPolyDataReader(FileName=[path for _, path in solids])
        d = Show(planks, view)
        ColorBy(d, ("CELLS", "Broken"))
        wood = GetColorTransferFunction("Broken")
        wood.ColorSpace = "RGB"
        wood.AutomaticRescaleRangeMode = "Never"
        wood.RGBPoints = [0.0] + WOOD + [1.0] + [0.7 * c for c in WOOD]
        d.SetScalarBarVisibility(view, False)
        d.Specular = 0.1

    # Its shadow: the tube projected onto the ground along the sunlight (high up, behind the
    # viewer's left shoulder), a soft dark shape that tells where the core stands.
    right = [-camera_dir[1], camera_dir[0]]           # screen right, on the ground
    away = [-camera_dir[0], -camera_dir[1]]           # away from the viewer, on the ground
    norm = math.hypot(*right)
    sun = [(0.45 * right[i] + 0.2 * away[i]) / norm for i in range(2)]
    shadow = Calculator(Input=tube, CoordinateResults=1, ResultArrayName="Shadow",
                        Function="(coordsX + %r*(coordsZ - %r))*iHat + "
                                 "(coordsY + %r*(coordsZ - %r))*jHat + %r*kHat"
                                 % (sun[0], ground_z, sun[1], ground_z, 2 * lift))
    if not heightfield:
        d = Show(shadow, view)
        d.ColorArrayName = ["POINTS", ""]
        # Opaque, the ground's colour darkened: no translucency, so no depth peeling (several
        # times faster with Mesa's software renderer).
        d.AmbientColor = d.DiffuseColor = [0.62 * c for c in GROUND]
        d.Ambient, d.Diffuse, d.Specular = 1.0, 0.0, 0.0

    # The track of the base so far.
    track = PolyLineSource(Points=list(bases[0]) * 2)
    track_tube = Tube(Input=track, Radius=0.5 * radius, NumberofSides=12)
    d = Show(track_tube, view)
    d.ColorArrayName = ["POINTS", ""]
    d.AmbientColor = d.DiffuseColor = TRACK
    d.Specular = 0.0

    # Title and time.
    label = Text(Text=title)
    d = Show(label, view)
    d.WindowLocation = "Upper Left Corner"
    d.FontSize = font(30)
    d.Color = TEXT
    d.Bold = 1
    d.Shadow = 1
    sub = Text(Text="TwisterForge: the vortex core coloured by its speed, the funnel, the dust "
                    "swept up through it  ·  brown: the path of the base  ·  " +
                    ("terrain coloured by elevation" if heightfield else "ground grid %g m" % grid))
    d = Show(sub, view)
    d.WindowLocation = "Lower Left Corner"
    d.FontSize = font(16)
    d.Color = TEXT
    d.Shadow = 1
    clock_text = Text(Text="t = 0.00 s")
    d = Show(clock_text, view)
    d.WindowLocation = "Upper Right Corner"
    d.FontSize = font(30)
    d.Color = TEXT
    d.Bold = 1
    d.Shadow = 1

    os.makedirs(args.out, exist_ok=True)
    chosen = list(range(0, len(series), args.every))
    if chosen[-1] != len(series) - 1:
        chosen.append(len(series) - 1)
    digits = max(4, len(str(len(series) - 1)))
    for k in chosen:
        t, _ = series[k]
        view.ViewTime = k
        clock_text.Text = "t = %5.2f s" % t
        points = [c for b in bases[:k + 1] for c in (b[0], b[1], b[2] + 0.3 * radius)]
        if k == 0:
            points = points * 2
        track.Points = points
        path = os.path.join(args.out, "frame_%0*d.png" % (digits, k))
        SaveScreenshot(path, view, ImageResolution=args.resolution)
    print("demo_render: %d PNG frames (%dx%d) in %s in %.1f s"
          % (len(chosen), args.resolution[0], args.resolution[1], args.out,
             clock.time() - started), flush=True)


main(sys.argv[1:])
