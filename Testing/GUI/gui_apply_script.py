"""Run inside the ParaView GUI started as the README says (scripts/paraview.sh --script=THIS,
by RunGui.py): Sources > TwisterForge > Tornado and Apply, as a user does (the menu's action
and the Apply button, found by their object names), and nothing else. Then reads back what
Apply gave:
  - Core: Surface with Render Lines As Tubes, coloured by Velocity's magnitude (the speed);
  - Particles: Point Gaussian coloured by Kind (dust, condensation) or, without it, by Age;
  - Funnel: translucent (opacity below 1), not coloured by an array;
  - Glyphs: 3D Glyphs along Velocity coloured by Speed;
  - Profile: in a Line Chart View (XYChartView), x axis ArcLength (not the row index);
  - Terrain: coloured by Elevation;  Debris: Points;  Solids: Surface;
  - the camera: view up z (within 1 degree), looking from the side (the view direction
    within 30 degrees of horizontal), and the tornado in view: the 8 corners of the core's
    and the funnel's bounding box project inside the render view (normalized device
    coordinates in [-1, 1]) and in front of the camera;
  - the one look's annotations (twisterforge.look, run by Apply): the title, the time and the
    peak wind shown in the render view, the core's colour legend visible.
With TWISTERFORGE_LOOK=cxx (GUI.ApplyLookCxx) the plug-in's C++ styling, used where ParaView
has no Python, makes the same representations: the checks above then hold too, the particles
by Kind as categories (dust, condensation, flame, smoke), and the look's annotations (Python
only) are not expected.
Writes each finding and PASS (every check held) to the log; quits with os._exit (0 then).
With TWISTERFORGE_GUI_STAY=1 it returns instead (the GUI stays open: the user guide's
screenshot of what Apply gives).
"""
import math
import os
import traceback

from tfgui import note, loaded_plugin, new_tornado_applied, representation

status = 1
failures = []
cxx = os.environ.get("TWISTERFORGE_LOOK") == "cxx"


def expect(condition, text):
    note(("ok: " if condition else "FAIL: ") + text)
    if not condition:
        failures.append(text)


try:
    from paraview import simple
    if loaded_plugin():
        note("plug-in loaded")
    tornado = new_tornado_applied()
    note("Tornado created and applied")
    views = simple.GetViews() if hasattr(simple, "GetViews") else []
    if not views:
        from paraview import servermanager
        views = [v for v in servermanager.ProxyManager().GetProxiesInGroup("views").values()]
    render = [v for v in views if v.GetXMLName() == "RenderView"]
    charts = [v for v in views if v.GetXMLName() == "XYChartView"]
    note("views: %s" % [v.GetXMLName() for v in views])
    expect(len(render) == 1, "one render view")
    expect(len(charts) == 1, "a Line Chart View for Profile")
    view = render[0]

    def rep(port):
        r = representation(tornado, port, view)
        expect(r is not None, "port %d shown in the render view" % port)
        return r

    core = rep(0)
    note("Core: %s, tubes %s, width %s, colour %s, %s" % (
        core.Representation, core.RenderLinesAsTubes, core.LineWidth,
        list(core.ColorArrayName), core.LookupTable.VectorMode if core.LookupTable else None))
    expect(core.Representation == "Surface" and core.RenderLinesAsTubes == 1,
           "Core: Surface with Render Lines As Tubes")
    expect(list(core.ColorArrayName) == ["POINTS", "Velocity"] and core.LookupTable is not None
           and core.LookupTable.VectorMode == "Magnitude", "Core coloured by |Velocity|")
    particles = rep(1)
    note("Particles: %s, %s" % (particles.Representation, list(particles.ColorArrayName)))
    expect(particles.Representation == "Point Gaussian", "Particles: Point Gaussian")
    expect(list(particles.ColorArrayName) in (["POINTS", "Kind"], ["POINTS", "Age"]),
           "Particles coloured by Kind or Age")
    lut = particles.LookupTable
    if lut is not None:
        note("Kind map: categories %s, annotations %s" % (lut.InterpretValuesAsCategories,
                                                             list(lut.Annotations)))
    if cxx:
        expect(list(particles.ColorArrayName) == ["POINTS", "Kind"] and lut is not None
               and lut.InterpretValuesAsCategories == 1
               and list(lut.Annotations)[1::2] == ["dust", "condensation", "flame", "smoke"],
               "C++ styling: Particles by Kind, as categories")
    funnel = rep(2)
    note("Funnel: %s, opacity %s, colour %s" % (funnel.Representation, funnel.Opacity,
                                               list(funnel.ColorArrayName)))
    expect(0.0 < funnel.Opacity < 1.0, "Funnel translucent")
    expect(not funnel.ColorArrayName[1], "Funnel in one colour")
    glyphs = rep(3)
    note("Glyphs: %s, orient %s, colour %s" % (glyphs.Representation,
                                              glyphs.SelectOrientationVectors,
                                              list(glyphs.ColorArrayName)))
    expect(glyphs.Representation == "3D Glyphs" and glyphs.SelectOrientationVectors == "Velocity",
           "Glyphs: arrows along Velocity")
    expect(list(glyphs.ColorArrayName) == ["POINTS", "Speed"], "Glyphs coloured by Speed")
    terrain = rep(5)
    note("Terrain: %s, %s" % (terrain.Representation, list(terrain.ColorArrayName)))
    expect(list(terrain.ColorArrayName) == ["POINTS", "Elevation"], "Terrain coloured by Elevation")
    debris = rep(6)
    expect(debris.Representation == "Points", "Debris: Points (%s)" % debris.Representation)
    solids = rep(7)
    expect(solids.Representation == "Surface", "Solids: Surface (%s)" % solids.Representation)
    if charts:
        profile = representation(tornado, 4, charts[0])
        expect(profile is not None, "Profile shown in the Line Chart View")
        if profile is not None:
            note("Profile: x %s, index for x %s" % (profile.XArrayName, profile.UseIndexForXAxis))
            expect(profile.XArrayName == "ArcLength" and profile.UseIndexForXAxis == 0,
                   "Profile's x axis ArcLength")

    # The camera.
    position, focal, up = (list(view.CameraPosition), list(view.CameraFocalPoint),
                           list(view.CameraViewUp))
    note("camera: position %s, focal point %s, view up %s, view angle %s" % (
        position, focal, up, view.CameraViewAngle))
    d = [f - p for f, p in zip(focal, position)]
    dn = math.sqrt(sum(c * c for c in d))
    un = math.sqrt(sum(c * c for c in up))
    expect(up[2] / un > math.cos(math.radians(1.0)), "view up is z")
    expect(abs(d[2]) / dn < math.sin(math.radians(30.0)), "the camera looks from the side")
    camera = view.GetActiveCamera()
    size = view.ViewSize
    aspect = float(size[0]) / float(size[1])
    matrix = camera.GetCompositeProjectionTransformMatrix(aspect, -1.0, 1.0)
    inside = True
    for port in (0, 2):
        b = tornado.GetDataInformation(port).GetBounds()
        for x in b[0:2]:
            for y in b[2:4]:
                for z in b[4:6]:
                    h = matrix.MultiplyPoint((x, y, z, 1.0))
                    ndc = (h[0] / h[3], h[1] / h[3])
                    if h[3] <= 0 or abs(ndc[0]) > 1.0 or abs(ndc[1]) > 1.0:
                        inside = False
                        note("corner (%g, %g, %g) of port %d at %s" % (x, y, z, port, ndc))
    expect(inside, "the core and the funnel in view (view size %s)" % list(size))
    # The annotations of the one look (Python only).
    for name in (() if cxx else ("Title", "Time", "Peak wind", "Scale")):
        annotation = simple.FindSource(name)
        shown = annotation is not None and simple.GetDisplayProperties(annotation, view).Visibility
        expect(bool(shown), "the look's %s shown" % name)
    bar = simple.GetScalarBar(core.LookupTable, view)
    note("legend: %r, visible %s" % (bar.Title, bar.Visibility))
    if not cxx:
        expect(bar.Visibility == 1 and "m/s" in bar.Title, "the core's speed legend, in m/s")
    if failures:
        note("FAIL: %d check(s)" % len(failures))
    else:
        status = 0
        note("PASS")
except Exception:
    note("FAILED:\n" + traceback.format_exc())
if os.environ.get("TWISTERFORGE_GUI_STAY") != "1":
    os._exit(status)
