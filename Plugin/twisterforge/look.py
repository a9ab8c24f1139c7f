"""The one look of a TwisterForge tornado in a ParaView render view.

    from twisterforge.look import apply_look        # after LoadPlugin(...) of TwisterForge
    look = apply_look(tornado, view=None, title=None, caption=None)

It is what the GUI's Apply shows (the plug-in's display behaviour calls it), what the museum
kiosk and the demo (scripts/demo.sh) show:

  - the camera from the side, across the ambient wind (the tornado travels across the
    picture), z up, a little above the ground, the whole tornado in view over its whole run
    (its box at the current time and the same box carried by the wind to the last frame);
  - a storm sky (a gradient from the grey-blue overcast to the pale haze of the horizon), the
    ground (the Terrain output: grass, a heightfield coloured by elevation), the light kit
    with a warm key light (the sun);
  - the condensation funnel: the Density volume's CondensationDensity when the Tornado has
    that output, and the particles as Point Gaussian spheres — by their Kind (dust brown,
    condensation white-grey) where they carry one, otherwise the dust by its Age (fresh dust
    dark earth, old dust high up pale); a fire's particles (a Flame array: theory.md §4.7)
    by their Flame in a fire colour map (smoke grey, embers deep red, flames orange to a
    yellow-white core); the Funnel surface as a faint translucent skin; the
    core as a thin tube coloured by its speed |Velocity|; debris dark, solids wood;
    the velocity arrows (Glyphs) styled but hidden (tick their eye to see them);
  - annotations: the title (the scene's name), the time, a vertical ruler beside the tornado
    (the scale: its length in metres, a tick every graduation), the colour legend of the
    core's speed in m/s, and the peak wind with its Enhanced Fujita class (theory.md,
    "How strong the winds are": the fastest particle or velocity sample of the frame).

`tornado` is a Tornado source, or a dict {output name: proxy or output port} for series read
back from files (scripts/demo_render.py: the command line's core_NNNN.vtp, ...), with the
names of the Tornado's outputs ("Core", "Particles", "Funnel", "Glyphs", "Terrain",
"Debris", "Solids", "Density"). Missing outputs are skipped. Returns a dict of handles:
"view", "representations" (output name -> representation), "title", "caption", "time",
"wind" (the annotations' representations), "ruler", "bar" (the scalar bar), "sources"
(the helper sources the look made: remove them with simple.Delete to undo it, or with
remove_look(handles), which also hides the outputs' representations and the legend).
set_caption(handles, text) changes the caption (makes it when the look had none).
"""
import math

from paraview import simple

# Colours (RGB in [0, 1]). The one definition of the look; the plug-in's C++ fallback
# (Plugin/Behaviors/pqTwisterForgeDisplayBehavior.cxx, used where ParaView has no Python)
# follows the same representations with these colours.
SKY_TOP = [0.27, 0.31, 0.38]       # the overcast above
SKY_HORIZON = [0.72, 0.74, 0.76]   # the bright haze at the horizon
GRASS = [0.33, 0.37, 0.22]
VALLEY = [0.22, 0.27, 0.14]
HILLTOP = [0.62, 0.58, 0.42]
FUNNEL = [0.82, 0.83, 0.85]        # condensation: a pale grey skin
FUNNEL_OPACITY = 0.22
CONDENSATION = [0.90, 0.91, 0.92]
DUST = [0.45, 0.34, 0.22]
DUST_NEW = [0.36, 0.27, 0.18]      # fresh dust: dark earth
DUST_OLD = [0.80, 0.76, 0.70]      # old dust, high up: pale
SEA = [0.20, 0.27, 0.32]           # a calm sea under the overcast
TROUGH = [0.12, 0.17, 0.21]        # a moving sea's troughs, darker
CREST = [0.42, 0.49, 0.53]         # and its crests, lighter
SPRAY_NEW = [0.62, 0.66, 0.70]     # spray: grey-white
SPRAY_OLD = [0.92, 0.93, 0.94]
DEBRIS = [0.20, 0.15, 0.10]
WOOD = [0.72, 0.55, 0.33]
# A fire (theory.md §4.7), by Flame: smoke and spent gas grey, then embers to a white-hot core.
FIRE = [(0.0, [0.22, 0.21, 0.20]), (0.02, [0.50, 0.11, 0.03]), (0.12, [0.92, 0.32, 0.03]),
        (0.3, [1.00, 0.60, 0.10]), (0.6, [1.00, 0.86, 0.40]), (1.0, [1.00, 0.98, 0.80])]
TEXT = [0.97, 0.97, 0.97]
CORE_PRESET = "Turbo"

# The Enhanced Fujita scale, 3-s gust (theory.md, "How strong the winds are"): the class of a
# wind is the highest whose lower bound it exceeds (m/s).
EF_SCALE = [("EF5", 89.0), ("EF4", 74.0), ("EF3", 61.0), ("EF2", 50.0), ("EF1", 38.0),
            ("EF0", 29.0)]

VIEW_ANGLE = 30.0
EYE = 0.12         # the camera's height above the ground, in heights of the tornado
EYE_RELIEF = 0.45  # the same over hills: higher, to see them
MARGIN = 1.12      # the box fills 1 / MARGIN of the view


def ef_class(speed):
    """The Enhanced Fujita class of a wind speed in m/s ("below EF0" under 29 m/s)."""
    for name, lower in EF_SCALE:
        if speed > lower:
            return name
    return "below EF0"


def _ef_expression(array):
    """A Python Annotation expression: the peak of `array` and its EF class. Evaluated by
    paraview.detail.calculator, which splits expressions at the word 'and': it has none."""
    table = ", ".join("(%r, %r)" % (name, lower) for name, lower in EF_SCALE)
    # A composite input (a block of a series read back: the kiosk's) gives a composite array:
    # its blocks' arrays in .Arrays.
    return ("(lambda v: 'peak wind %%.0f m/s   %%s' %% (v, next((n for n, b in [%s] if v > b), "
            "'below EF0')))((lambda s: float(s.max()) if hasattr(s, 'max') else "
            "(float(sorted([float(a.max()) for a in s.Arrays if hasattr(a, 'max') if len(a)] "
            "or [0.0])[-1]) if hasattr(s, 'Arrays') else 0.0))"
            "(input.PointData['%s'] if input.GetNumberOfPoints() else 0))" % (table, array))


def outputs(tornado):
    """{output name: output port} of a Tornado source, or the dict given."""
    if isinstance(tornado, dict):
        return {k: v for k, v in tornado.items() if v is not None}
    proxy = tornado.SMProxy
    return {proxy.GetOutputPortName(i): simple.OutputPort(tornado, i)
            for i in range(proxy.GetNumberOfOutputPorts())}


def _info(port):
    return port.GetDataInformation()


def _bounds(port):
    info = _info(port)
    if info is None or info.GetNumberOfPoints() == 0:
        return None
    b = list(info.GetBounds())
    return b if b[0] <= b[1] else None


def _point_array(port, name):
    info = _info(port)
    if info is None:
        return None
    return info.GetPointDataInformation().GetArrayInformation(name)


def _has_fire(port):
    """Whether the particles carry a fire's Flame array: in the data, in a reader's arrays, or
    (a Tornado at t = 0) by its flame and smoke seeding."""
    if _point_array(port, "Flame") is not None:
        return True
    proxy = getattr(port, "Proxy", port)
    try:
        if "Flame" in list(proxy.PointArrayStatus):
            return True
    except AttributeError:
        pass
    for name in ("ParticlesFlamePerStep", "ParticlesSmokePerStep"):
        try:
            if int(proxy.GetPropertyValue(name)) > 0:
                return True
        except Exception:  # not a Tornado, or no such property
            pass
    return False


def _carries_point_array(port, name):
    """Whether the port's points carry the array `name`, also while it holds no point yet (a
    Tornado's Particles at t = 0, the first file of a series: the data information then lists
    no array): a Tornado's Particles always carry Kind, a reader lists its file's arrays."""
    if _point_array(port, name) is not None:
        return True
    proxy = getattr(port, "Proxy", port)
    if getattr(getattr(proxy, "SMProxy", None), "GetXMLName", lambda: "")() in (
            "Tornado", "TornadoScene"):
        return True
    try:
        return name in list(proxy.PointArrayStatus)
    except AttributeError:
        return False


def _union(a, b):
    if a is None:
        return list(b) if b is not None else None
    if b is None:
        return list(a)
    return [min(a[i], b[i]) if i % 2 == 0 else max(a[i], b[i]) for i in range(6)]


def _nice(value):
    """The largest of 1, 2, 5 times a power of ten at most `value`."""
    if value <= 0:
        return 1.0
    p = 10.0 ** math.floor(math.log10(value))
    for m in (5.0, 2.0, 1.0):
        if m * p <= value:
            return m * p
    return p


def _sub(a, b): return [a[i] - b[i] for i in range(3)]
def _dot(a, b): return sum(a[i] * b[i] for i in range(3))
def _cross(a, b): return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                          a[0] * b[1] - a[1] * b[0]]


def _unit(a):
    n = math.sqrt(_dot(a, a))
    return [c / n for c in a]


def camera_for(bounds, wind=(0.0, 0.0, 0.0), aspect=16.0 / 9.0, eye=EYE, ground=None,
               view_angle=VIEW_ANGLE, margin=MARGIN):
    """(position, focal point, view up) of the side view that fits `bounds` [x0, x1, y0, y1,
    z0, z1]: looking across the horizontal `wind` (along +y without one), z up, from a camera
    `eye` times the box's height above its bottom (`ground`: default the box's bottom),
    looking up at the box's centre, every corner of the box inside the view with `margin`."""
    wh = math.hypot(wind[0], wind[1])
    across = [-wind[1] / wh, wind[0] / wh] if wh > 1e-9 else [0.0, 1.0]
    ground = bounds[4] if ground is None else ground
    centre = [(bounds[2 * i] + bounds[2 * i + 1]) / 2 for i in range(3)]
    eye_z = ground + eye * (bounds[5] - ground)
    up = [0.0, 0.0, 1.0]
    tan_v = math.tan(math.radians(view_angle) / 2) / margin
    tan_h = tan_v * aspect
    e = 0.0
    for _ in range(6):
        # From the focal point toward the camera: against `across`, and down by e.
        back = [-across[0] * math.cos(e), -across[1] * math.cos(e), math.sin(e)]
        right = _unit(_cross([-c for c in back], up))
        true_up = _cross(right, [-c for c in back])
        distance = 0.0
        for corner in range(8):
            p = [bounds[2 * i + ((corner >> i) & 1)] for i in range(3)]
            d = _sub(p, centre)
            toward = _dot(d, back)
            distance = max(distance, toward + abs(_dot(d, true_up)) / tan_v,
                           toward + abs(_dot(d, right)) / tan_h)
        e = -math.atan2(centre[2] - eye_z, distance)
    position = [centre[i] + distance * back[i] for i in range(3)]
    return position, centre, up


def _font(view, points):
    """Font sizes are for a 720-line view: scaled with its height."""
    try:
        height = max(64, int(view.ViewSize[1]))
    except (AttributeError, IndexError, TypeError):
        height = 720
    return max(8, int(round(points * height / 720.0)))


def _text(view, source, location, size, bold=False):
    d = simple.Show(source, view)
    d.WindowLocation = location
    d.FontSize = size
    d.Color = TEXT
    d.Bold = 1 if bold else 0
    d.Shadow = 1
    return d


def _solid(d, rgb):
    d.ColorArrayName = ["POINTS", ""]
    d.AmbientColor = rgb
    d.DiffuseColor = rgb


def _colour_by(d, port, array):
    """Colours `d` by the point array; where the port has no such array yet (the dust at
    t = 0), names it without a rescale (ColorBy would warn that it has no range)."""
    if _point_array(port, array) is not None:
        simple.ColorBy(d, ("POINTS", array))
    else:
        d.ColorArrayName = ["POINTS", array]
        d.LookupTable = simple.GetColorTransferFunction(array)


def _lut(name, points, view=None):
    """An RGB colour map for the point array `name` from (value, colour) pairs, fixed range."""
    lut = simple.GetColorTransferFunction(name)
    lut.ColorSpace = "RGB"
    lut.AutomaticRescaleRangeMode = "Never"
    lut.RGBPoints = [c for value, rgb in points for c in [value] + list(rgb)]
    lut.Discretize = 0
    return lut


def style_view(view):
    """Sky, light, no axes."""
    if hasattr(view, "UseColorPaletteForBackground"):
        view.UseColorPaletteForBackground = 0
    try:
        view.BackgroundColorMode = "Gradient"
    except AttributeError:
        view.UseGradientBackground = 1
    view.Background = SKY_HORIZON    # the gradient's bottom
    view.Background2 = SKY_TOP       # its top
    view.OrientationAxesVisibility = 0
    view.UseFXAA = 1
    # The light kit: a warm key light high up (the sun through the overcast), a soft fill.
    view.UseLight = 1
    view.KeyLightIntensity = 0.85
    view.KeyLightElevation = 55.0
    view.KeyLightAzimuth = 20.0
    view.KeyLightWarmth = 0.62
    view.FillLightKFRatio = 2.5
    view.CameraViewAngle = VIEW_ANGLE


def apply_look(tornado, view=None, title=None, caption=None, bounds=None, wind=None,
               speed_range=None, arrows=False, ground="land", eye=None):
    """Styles the Tornado's outputs in `view` (default: the active render view, created if
    needed) and adds the annotations. `title`: default the scene's name. `caption`: a line at
    the bottom (none by default). `bounds`: the box the camera frames (default: the core's,
    the funnel's and the particles' now, and carried by the wind to the last frame). `wind`:
    the horizontal direction the camera looks across (default the Tornado's Wind).
    `speed_range`: the core's colour range in m/s (default: grows as the animation plays).
    `arrows`: show the Glyphs. `ground`: "land" (grass, the dust earth-coloured) or "sea"
    (water, the particles white spray). `eye`: the camera's height above the ground, in
    heights of the framed box. Returns the handles (module help)."""
    sea = ground == "sea"
    if view is None:
        view = simple.GetActiveViewOrCreate("RenderView")
    ports = outputs(tornado)
    source = None if isinstance(tornado, dict) else tornado
    # The helper sources below become active as they are made: the active source (the one the
    # GUI's Properties panel shows) comes back at the end.
    active = simple.GetActiveSource()
    handles = {"view": view, "representations": {}, "sources": []}
    reps = handles["representations"]

    # The box: now, and where the wind carries it by the last frame.
    box = None
    for name in ("Core", "Funnel", "Particles", "Debris", "Solids"):
        if name in ports:
            box = _union(box, _bounds(ports[name]))
    if wind is None:
        wind = list(getattr(source, "CoreWind", [0.0, 0.0, 0.0])) if source else [0.0, 0.0, 0.0]
    ground_z = 0.0
    terrain = _bounds(ports["Terrain"]) if "Terrain" in ports else None
    if terrain is not None:
        ground_z = terrain[4]
    if box is not None and "Core" in ports and "Profile" in ports:
        # The widest funnel of the run (the Profile's keyframe radii) around the core now.
        core = _bounds(ports["Core"])
        rows = _info(ports["Profile"]).GetRowDataInformation() if core else None
        widest = 0.0
        for i in range(rows.GetNumberOfArrays() if rows else 0):
            a = rows.GetArrayInformation(i)
            if a.GetName().startswith("Radius"):
                widest = max(widest, a.GetComponentRange(0)[1])
        if widest > 0:
            box = _union(box, [core[0] - widest, core[1] + widest, core[2] - widest,
                               core[3] + widest, core[4], core[5]])
    if bounds is None and box is not None:
        bounds = list(box)
        times = list(getattr(source, "TimestepValues", []) or []) if source else []
        if len(times) > 1:
            now = getattr(view, "ViewTime", times[0])
            span = max(0.0, times[-1] - max(now, times[0]))
            moved = [box[i] + span * wind[i // 2] for i in range(6)]
            bounds = _union(bounds, moved)
        bounds[4] = min(bounds[4], ground_z)
    if bounds is None:
        bounds = [-100.0, 100.0, -100.0, 100.0, ground_z, ground_z + 1000.0]
    if eye is None:
        relief = terrain is not None and terrain[5] - terrain[4] > 1e-3 * (bounds[5] - ground_z)
        eye = EYE_RELIEF if relief else EYE
    size = max(bounds[1] - bounds[0], bounds[3] - bounds[2], bounds[5] - bounds[4], 1.0)
    height = max(bounds[5] - ground_z, 1.0)

    style_view(view)

    def show(name):
        if name not in ports:
            return None
        d = simple.Show(ports[name], view)
        reps[name] = d
        return d

    # The ground.
    d = show("Terrain")
    if d is not None:
        d.SetRepresentationType("Surface")
        elevation = _point_array(ports["Terrain"], "Elevation")
        if elevation is not None:
            simple.ColorBy(d, ("POINTS", "Elevation"))
            lo, hi = elevation.GetComponentRange(0)
            if hi - lo < 1e-6 * size:
                lo, hi = lo - 100.0, lo + 100.0    # flat ground: the middle colour, grass
            _lut("Elevation", [(lo, TROUGH if sea else VALLEY),
                               (0.5 * (lo + hi), SEA if sea else GRASS),
                               (hi, CREST if sea else HILLTOP)])
            d.SetScalarBarVisibility(view, False)
        else:
            _solid(d, GRASS)
        d.Ambient, d.Diffuse, d.Specular = 0.25, 0.8, 0.0

    # The far ground out to the horizon, just under the Terrain output (a square a few km
    # wide, whose edge would otherwise cut the view).
    far = 100.0 * size
    cx, cy = 0.5 * (bounds[0] + bounds[1]), 0.5 * (bounds[2] + bounds[3])
    z = ground_z - 0.002 * height
    horizon = simple.Plane(registrationName="Horizon", Origin=[cx - far, cy - far, z],
                           Point1=[cx + far, cy - far, z], Point2=[cx - far, cy + far, z])
    handles["sources"].append(horizon)
    d = simple.Show(horizon, view)
    _solid(d, SEA if sea else (
        GRASS if terrain is None or terrain[5] - terrain[4] < 1e-6 * size else VALLEY))
    d.Ambient, d.Diffuse, d.Specular = 0.25, 0.8, 0.0
    handles["horizon"] = d

    # The core: a thin tube coloured by its speed, the legend.
    bar = None
    d = show("Core")
    if d is not None:
        d.SetRepresentationType("Surface")
        d.RenderLinesAsTubes = 1
        d.LineWidth = max(3.0, _font(view, 5))
        if _point_array(ports["Core"], "Velocity") is not None:
            simple.ColorBy(d, ("POINTS", "Velocity", "Magnitude"))
            lut = simple.GetColorTransferFunction("Velocity")
            lut.ApplyPreset(CORE_PRESET, True)
            lut.VectorMode = "Magnitude"
            if speed_range is not None:
                lut.AutomaticRescaleRangeMode = "Never"
                lut.RescaleTransferFunction(float(speed_range[0]), float(speed_range[1]))
            else:
                lut.AutomaticRescaleRangeMode = "Grow and update every timestep"
                d.RescaleTransferFunctionToDataRange(False, True)
            bar = simple.GetScalarBar(lut, view)
            bar.Title = "Core speed (m/s)"
            bar.ComponentTitle = ""
            bar.TitleColor = TEXT
            bar.LabelColor = TEXT
            bar.TitleFontSize = _font(view, 16)
            bar.LabelFontSize = _font(view, 14)
            bar.WindowLocation = "Any Location"
            bar.Position = [0.90, 0.22]
            bar.ScalarBarLength = 0.45
            bar.RangeLabelFormat = "%.0f"
            bar.LabelFormat = "%.0f"
            d.SetScalarBarVisibility(view, True)
        else:
            _solid(d, DEBRIS)
        d.Specular, d.SpecularPower, d.Ambient, d.Diffuse = 0.35, 40.0, 0.15, 0.9
    handles["bar"] = bar

    # The condensation and the dust: the density volume where there is one.
    d = show("Density")
    if d is not None:
        condensation = _point_array(ports["Density"], "CondensationDensity")
        dust = _point_array(ports["Density"], "DustDensity")
        array = "CondensationDensity" if condensation is not None else (
            "DustDensity" if dust is not None else None)
        if array is None:
            simple.Hide(ports["Density"], view)
        else:
            d.SetRepresentationType("Volume")
            simple.ColorBy(d, ("POINTS", array))
            top = max((condensation or dust).GetComponentRange(0)[1], 1e-30)
            colour = CONDENSATION if array == "CondensationDensity" else DUST
            lut = _lut(array, [(0.0, [0.5 * c for c in colour]), (top, colour)])
            opacity = simple.GetOpacityTransferFunction(array)
            opacity.Points = [0.0, 0.0, 0.5, 0.0, 0.05 * top, 0.35, 0.5, 0.0,
                              top, 0.9, 0.5, 0.0]
            d.SetScalarBarVisibility(view, False)
            lut.AutomaticRescaleRangeMode = "Grow and update every timestep"

    d = show("Particles")
    if d is not None:
        d.SetRepresentationType("Point Gaussian")
        d.ShaderPreset = "Sphere"
        d.GaussianRadius = max(0.05, 0.0025 * size)  # 0.15 m in a 60 m fire whirl, 2.5 m in a 1 km tornado
        if _has_fire(ports["Particles"]):
            _colour_by(d, ports["Particles"], "Flame")
            _lut("Flame", FIRE)
        elif _carries_point_array(ports["Particles"], "Kind"):
            _colour_by(d, ports["Particles"], "Kind")
            lut = simple.GetColorTransferFunction("Kind")
            lut.InterpretValuesAsCategories = 1
            lut.Annotations = ["0", "dust", "1", "condensation", "2", "flame", "3", "smoke"]
            lut.IndexedColors = ((SPRAY_NEW if sea else DUST) + CONDENSATION + FIRE[3][1] +
                                 FIRE[0][1])
        else:
            # The dust by its age: fresh, dark earth at the ground; pale, old, high up.
            _colour_by(d, ports["Particles"], "Age")
            _lut("Age", [(0.0, SPRAY_NEW if sea else DUST_NEW),
                         (6.0, SPRAY_OLD if sea else DUST_OLD)])
        d.SetScalarBarVisibility(view, False)
        d.Ambient, d.Diffuse, d.Specular = 0.45, 0.6, 0.0

    d = show("Funnel")
    if d is not None:
        d.SetRepresentationType("Surface")
        _solid(d, FUNNEL)
        d.Opacity = FUNNEL_OPACITY
        d.Specular = 0.0

    d = show("Glyphs")
    if d is not None:
        d.SetRepresentationType("3D Glyphs")
        d.Orient = 1
        d.SelectOrientationVectors = "Velocity"
        speed = _point_array(ports["Glyphs"], "Speed")
        if speed is not None:
            simple.ColorBy(d, ("POINTS", "Speed"))
            top = speed.GetComponentRange(0)[1]
            if top > 0:
                d.Scaling = 1
                d.ScaleMode = "Magnitude"
                d.SelectScaleArray = "Speed"
                d.ScaleFactor = 0.04 * size / top
            d.SetScalarBarVisibility(view, False)
        d.Visibility = 1 if arrows else 0

    d = show("Debris")
    if d is not None:
        d.SetRepresentationType("Points")
        d.RenderPointsAsSpheres = 1
        d.PointSize = max(2.0, _font(view, 4))
        _solid(d, DEBRIS)

    d = show("Solids")
    if d is not None:
        d.SetRepresentationType("Surface")
        _solid(d, WOOD)
        d.Specular = 0.1

    if "Profile" in ports and source is not None:
        # A table: not in the render view (the GUI shows it in a Line Chart View).
        simple.Hide(ports["Profile"], view)

    # The camera.
    try:
        aspect = float(view.ViewSize[0]) / float(view.ViewSize[1])
    except (AttributeError, IndexError, TypeError, ZeroDivisionError):
        aspect = 16.0 / 9.0
    aspect = aspect if aspect > 0 else 16.0 / 9.0
    # The ruler stands beside the tornado, left of it in the picture: the box widens to it.
    position, focal, up = camera_for(bounds, wind, aspect, eye, ground=ground_z)
    back = _unit(_sub(position, focal))
    right = _unit(_cross([-c for c in back], up))
    left_edge = min(_dot([x - focal[0], y - focal[1], 0.0], right)
                    for x in bounds[0:2] for y in bounds[2:4])
    offset = left_edge - 0.08 * size
    foot = [focal[0] + offset * right[0], focal[1] + offset * right[1], ground_z]
    length = _nice(0.5 * height)
    ruler = simple.Ruler(registrationName="Scale", Point1=foot,
                         Point2=[foot[0], foot[1], ground_z + length])
    handles["sources"].append(ruler)
    framed = _union(bounds, [foot[0], foot[0], foot[1], foot[1], ground_z, ground_z + length])
    position, focal, up = camera_for(framed, wind, aspect, eye, ground=ground_z)
    view.CameraPosition = position
    view.CameraFocalPoint = focal
    view.CameraViewUp = up
    view.CenterOfRotation = focal
    view.CameraViewAngle = VIEW_ANGLE
    try:
        # paraview.simple.Render resets the camera on its first call: this camera stays.
        simple._funcs_internals.first_render = False
    except AttributeError:
        pass
    r = simple.Show(ruler, view)
    r.LabelFormat = "%.0f m"
    r.RulerMode = 1
    r.Graduation = _nice(length / 4.0)
    r.AxisColor = TEXT
    r.Color = TEXT
    r.AxisLineWidth = 2.0
    r.FontSize = _font(view, 14)
    r.Bold = 1
    r.Shadow = 1
    handles["ruler"] = r

    # The annotations.
    if title is None:
        title = (getattr(source, "SceneName", "") if source is not None else "") or \
            "TwisterForge tornado"
    label = simple.Text(registrationName="Title", Text=title)
    handles["sources"].append(label)
    handles["title"] = _text(view, label, "Upper Left Corner", _font(view, 28), bold=True)
    handles["caption"] = None
    if caption:
        line = simple.Text(registrationName="Caption", Text=caption)
        handles["sources"].append(line)
        handles["caption"] = _text(view, line, "Lower Left Corner", _font(view, 15))
    handles["time"] = None
    if "Core" in ports:
        clock = simple.PythonAnnotation(registrationName="Time", Input=ports["Core"],
                                        ArrayAssociation="Field Data",
                                        Expression="'t = %.2f s' % (Time[0] if len(Time) "
                                                   "else t_value)")
        handles["sources"].append(clock)
        handles["time"] = _text(view, clock, "Upper Right Corner", _font(view, 28), bold=True)
    handles["wind"] = None
    speeds = [ports[n] for n in ("Particles", "Glyphs") if n in ports]
    if speeds:
        peak_input = speeds[0]
        if len(speeds) > 1:
            peak_input = simple.AppendDatasets(registrationName="Winds", Input=speeds)
            handles["sources"].append(peak_input)
        peak = simple.PythonAnnotation(registrationName="Peak wind", Input=peak_input,
                                       ArrayAssociation="Point Data",
                                       Expression=_ef_expression("Speed"))
        handles["sources"].append(peak)
        handles["wind"] = _text(view, peak, "Lower Right Corner", _font(view, 18), bold=True)
    if active is not None:
        simple.SetActiveSource(active)
    return handles


def set_caption(handles, text):
    """Changes the caption of a look (apply_look's handles) to `text`; makes the caption, as
    apply_look would have, when the look has none yet."""
    d = handles.get("caption")
    if d is not None:
        d.Input.Text = text
        return d
    view = handles["view"]
    active = simple.GetActiveSource()
    line = simple.Text(registrationName="Caption", Text=text)
    handles["sources"].append(line)
    handles["caption"] = _text(view, line, "Lower Left Corner", _font(view, 15))
    if active is not None:
        simple.SetActiveSource(active)
    return handles["caption"]


def remove_look(handles):
    """Undoes apply_look in its view: hides the outputs' representations and the legend,
    deletes the helper sources (the horizon, the ruler, the annotations) with their
    representations. The outputs themselves stay (they are the caller's)."""
    view = handles["view"]
    for d in handles["representations"].values():
        d.Visibility = 0
    if handles.get("bar") is not None:
        handles["bar"].Visibility = 0
    for source in reversed(handles["sources"]):
        simple.Delete(source)
    handles["sources"] = []
    for key in ("horizon", "ruler", "title", "caption", "time", "wind"):
        if key in handles:
            handles[key] = None
    handles["representations"] = {}
    return view
