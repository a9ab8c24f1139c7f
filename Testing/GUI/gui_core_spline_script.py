"""Run inside the ParaView GUI started as the README says (scripts/paraview.sh --script=THIS,
by RunGuiCoreSpline.py): Sources > TwisterForge > Tornado and Apply, Show Spline ticked, then
checks that the curve the Core Points widget draws with its handles is the core the engine
simulates:

1. the drawn curve of the default points is the Tornado's Core output at t = 0 s (the
   simulated initial core: the base on the ground, so anchoring it moves nothing), to 1e-9
   relative, Core Segments + 1 points from the first control point to the last;
2. a drag of the top handle (its representation moved step by step with the widget's
   interaction events, as the mouse moves it: tfcore.move_handle): half way and at the end,
   before the drag ends, the drawn curve ends at the moved handle and the applied CorePoints
   are unchanged;
   the picture of the screen then (gui_core_spline.png) shows the curve with the handles;
   after Apply the Core output at t = 0 s is the curve drawn before Apply, to 1e-9;
3. Core Interpolation polyline (before Apply): the drawn curve is the control polygon cut
   into equal arc lengths, computed here in closed form, to 1e-9; Core Segments 20 typed:
   21 points, the same closed form; after Apply the Core output is that curve;
4. two coincident points typed into the table's property: no curve, the engine's message
   under the table; the points back, the curve back; Show Spline unticked hides the curve.
Writes the pixels of the drawn curve in the picture to the log (for RunGuiCoreSpline.py).
When all held it quits by File > Exit (the GUI's own shutdown, the widget's destruction in
it); otherwise with os._exit(1).
"""
import math
import os
import traceback

from tfgui import note, loaded_plugin, new_tornado_applied, activate, type_into
import tfprofile as ed
import tfcore

out = os.environ["TWISTERFORGE_OUTPUT_DIR"]
failures = []


def expect(ok, what):
    note(("ok: " if ok else "FAIL: ") + what)
    if not ok:
        failures.append(what)
    return ok


def same(a, b, tol=1e-9):
    """Point lists equal to tol relative (to 1 m at least)."""
    if len(a) != len(b):
        return False
    return all(abs(x - y) <= tol * max(1.0, abs(y)) for p, q in zip(a, b) for x, y in zip(p, q))


def worst(a, b):
    return max((abs(x - y) for p, q in zip(a, b) for x, y in zip(p, q)), default=float("nan"))


def triples(flat):
    flat = list(flat)
    return [tuple(flat[i:i + 3]) for i in range(0, len(flat) - 2, 3)]


def simulated_core(tornado):
    """The Tornado's Core output (port 0) at t = 0 s: the engine's initial core, as simulated."""
    tornado.UpdatePipeline(0.0)
    data = tornado.GetClientSideObject().GetOutputDataObject(0)
    points = data.GetPoints()
    return [points.GetPoint(i) for i in range(points.GetNumberOfPoints())]


def polyline_resampled(points, segments):
    """The polygon through points cut into `segments` equal arc lengths (closed form)."""
    lengths = [math.dist(points[k], points[k + 1]) for k in range(len(points) - 1)]
    total = sum(lengths)
    result = []
    for i in range(segments + 1):
        s = total * i / segments
        k, start = 0, 0.0
        while k < len(lengths) - 1 and start + lengths[k] < s:
            start += lengths[k]
            k += 1
        w = min(1.0, max(0.0, (s - start) / lengths[k]))
        result.append(tuple(a + w * (b - a) for a, b in zip(points[k], points[k + 1])))
    result[0], result[-1] = tuple(points[0]), tuple(points[-1])
    return result


status = 1
try:
    if loaded_plugin():
        note("plug-in loaded")
    tornado = new_tornado_applied()
    from paraview import simple
    view = next(v for v in simple.GetViews() if v.GetXMLName() == "RenderView")
    simple.SetActiveView(view)
    simple.SetActiveSource(tornado)
    ed.resize("", 1280, 1000)
    ed.set_value("show3DWidget", 1)  # Show Spline
    ed.wait(800)
    expect(tfcore.shown(), "Show Spline: the engine's curve is shown in the render view")

    # 1. The default points: the drawn curve is the simulated initial core.
    applied = triples(tornado.CorePoints)
    segments = int(tornado.CoreSegments[0]) if hasattr(tornado.CoreSegments, "__len__") \
        else int(tornado.CoreSegments)
    drawn = tfcore.curve()
    expect(same(tfcore.control_points(), applied), "the widget's points are CorePoints %s"
           % applied)
    expect(len(drawn) == segments + 1, "%d drawn points for %d segments" % (len(drawn), segments))
    expect(drawn and drawn[0] == applied[0] and drawn[-1] == applied[-1],
           "the drawn curve runs from the first control point to the last")
    core = simulated_core(tornado)
    expect(same(drawn, core), "the drawn curve is the simulated core at t = 0 s (worst %.3g m)"
           % worst(drawn, core))
    chords = [math.dist(drawn[i], drawn[i + 1]) for i in range(len(drawn) - 1)]
    expect(max(chords) / min(chords) < 1.01, "equal segments along the spline (chords %.4g to "
           "%.4g m)" % (min(chords), max(chords)))
    note("message: " + tfcore.message())
    expect("spline" in tfcore.message() and str(segments) in tfcore.message(),
           "the line under the table names the spline and the segment count")

    # 2. A drag of the top handle: the curve follows before the drag ends and before Apply.
    top = len(applied) - 1
    target = (applied[-1][0] + 150.0, applied[-1][1] - 60.0, applied[-1][2] - 40.0)
    tfcore.move_handle(top, applied[-1], 0)
    for k in range(1, 11):
        w = k / 10.0
        tfcore.move_handle(top, [a + w * (b - a) for a, b in zip(applied[-1], target)], 1)
        if k == 5:
            half = tfcore.control_points()
            expect(same([half[-1]], [tuple(0.5 * (a + b) for a, b in zip(applied[-1], target))])
                   and tfcore.curve()[-1] == half[-1],
                   "half way through the drag the drawn curve ends at the handle")
    ed.wait(300)
    moved = tfcore.control_points()
    during = tfcore.curve()
    expect(same([moved[-1]], [target]) and same(moved[:-1], applied[:-1]),
           "the drag moved the top point to %s, the others stay" % (moved[-1],))
    expect(during and during[-1] == moved[-1] and not same(during, drawn),
           "while dragging, the drawn curve ends at the dragged point")
    expect(same(triples(tornado.CorePoints), applied),
           "before Apply the applied CorePoints are unchanged")
    ed.screenshot(os.path.join(out, "gui_core_spline.png"))
    for i in range(0, len(during), 4):
        _, (sx, sy) = tfcore.pixel(during[i])
        note("curve pixel %d: %d %d" % (i, sx, sy))
    tfcore.move_handle(top, target, 2)
    ed.wait(300)
    after_drag = tfcore.curve()
    expect(same(after_drag, during), "after the release the curve is the one drawn while dragging")
    activate("Accept")
    expect(same(triples(tornado.CorePoints), tfcore.control_points()),
           "Apply: CorePoints are the dragged points")
    core = simulated_core(tornado)
    expect(same(after_drag, core), "Apply: the simulated core at t = 0 s is the curve drawn "
           "before Apply (worst %.3g m)" % worst(after_drag, core))

    # 3. Core Interpolation polyline, then Core Segments 20: the closed form, before Apply.
    points = tfcore.control_points()
    ed.set_value("CoreInterpolation", 1)
    ed.wait(200)
    expected = polyline_resampled(points, segments)
    expect(same(tfcore.curve(), expected), "polyline: the drawn curve is the polygon cut into "
           "%d equal lengths (worst %.3g m)" % (segments, worst(tfcore.curve(), expected)))
    type_into("CoreSegments", "20")
    ed.wait(200)
    expected = polyline_resampled(points, 20)
    expect(same(tfcore.curve(), expected), "polyline, 20 segments: the closed form (worst %.3g m)"
           % worst(tfcore.curve(), expected))
    expect("polyline" in tfcore.message() and "20" in tfcore.message(),
           "the line under the table says polyline, 20 segments: " + tfcore.message())
    activate("Accept")
    core = simulated_core(tornado)
    expect(same(core, expected), "Apply: the simulated core is the polyline drawn (worst %.3g m)"
           % worst(core, expected))

    # 4. Two coincident points: no curve, the engine's message; Show Spline off hides it.
    prop = tornado.GetProperty("CorePoints").SMProperty
    flat = [c for p in points for c in p]
    flat[3:6] = flat[0:3]
    for i, v in enumerate(flat):
        prop.SetUncheckedElement(i, v)
    ed.wait(200)
    note("message: " + tfcore.message())
    expect(not tfcore.curve() and "coincides" in tfcore.message(),
           "coincident points: no curve, and the engine says why")
    for i, v in enumerate(c for p in points for c in p):
        prop.SetUncheckedElement(i, v)
    ed.wait(200)
    expect(same(tfcore.curve(), expected), "the points back: the applied curve again")
    ed.set_value("show3DWidget", 0)
    ed.wait(200)
    expect(not tfcore.shown(), "Show Spline unticked: the curve is hidden with the handles")
    if not failures:
        status = 0
        note("PASS")
    else:
        note("FAILED: %d checks" % len(failures))
except Exception:
    note("FAILED:\n" + traceback.format_exc())
if status == 0:
    # File > Exit, as a user quits: the widget's destruction with the GUI's (a crash there
    # makes the exit status nonzero or the GUI hang until the test's timeout).
    activate("actionFileExit")
    note("quitting")
else:
    os._exit(status)
