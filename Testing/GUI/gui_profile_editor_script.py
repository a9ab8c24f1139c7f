"""Run inside the ParaView GUI started as the README says (scripts/paraview.sh --script=THIS,
by RunGuiProfileEditor.py): Sources > TwisterForge > Tornado and Apply, then drives the profile
editor of the Funnel group with synthesized mouse and key events on its plot and strip at the
pixels of profile points (tfprofile.py), presses Apply after each step, and checks the
Keyframes property and the scene Save Scene writes against what the step must give:

1. the drawn curve of the default profile (0, 35), (150, 28), (500, 40), (1000, 90) is the
   natural cubic spline through those points (theory.md §3.1), solved here independently;
2. preset cone, height 800, base radius 50: the 9 rows r = 50 (1 + 2 z / 800),
   z = 0, 100, ..., 800, and the drawn curve is that straight line;
3. a drag of the point (400, 100) to r = 112.5 (the next point's radius): that row moves, the
   others stay; Edit > Undo brings the cone back (property and drawn curve), Redo the drag;
4. a drag of (0, 50) to r = -40 stops above r = 0, a drag of (400, 112.5) up to z = 700, past
   the next point (500, 112.5), stops below z = 500; the editor says why (the engine's words);
5. a click at (650, r(650)) adds a row there; Delete removes it; a right click on (200, 75)
   removes that row;
6. Add (keyframe): a second keyframe at t = 1 s; a drag widens its top; at t = 0.5 s the drawn
   blend is the mean of the two keyframes' curves (the uniform Catmull-Rom weights at w = 1/2
   with the ends held: -1/16, 9/16, 9/16, -1/16);
7. the keyframe dragged in the strip from t = 1 to t = 3 s; Delete (keyframe) leaves one;
8. with Auto Apply on, a drag of the top point changes the applied property and widens the
   funnel before the mouse button is released.
Saves pictures of the editor and of the whole GUI (a cone at t = 0 s, an hourglass at 4 s, the
blend at 1.5 s: Documentation/images/gui_profile_editor.png). Quits with os._exit (0 when all held).
"""
import json
import math
import os
import shutil
import subprocess
import traceback

from tfgui import note, loaded_plugin, new_tornado_applied, activate, describe
import tfprofile as ed

out = os.environ["TWISTERFORGE_OUTPUT_DIR"]
failures = []


def expect(ok, what):
    note(("ok: " if ok else "FAIL: ") + what)
    if not ok:
        failures.append(what)
    return ok


def natural_spline(points):
    """r(z) of the natural cubic spline through points [(z, r)], by the textbook tridiagonal
    system for the knot curvatures M (M_0 = M_{n-1} = 0)."""
    z = [p[0] for p in points]
    r = [p[1] for p in points]
    n = len(points)
    h = [z[i + 1] - z[i] for i in range(n - 1)]
    m = [0.0] * n
    if n > 2:
        a = [h[i - 1] for i in range(1, n - 1)]
        b = [2.0 * (h[i - 1] + h[i]) for i in range(1, n - 1)]
        c = [h[i] for i in range(1, n - 1)]
        d = [6.0 * ((r[i + 1] - r[i]) / h[i] - (r[i] - r[i - 1]) / h[i - 1])
             for i in range(1, n - 1)]
        for i in range(1, len(b)):  # Thomas algorithm
            w = a[i] / b[i - 1]
            b[i] -= w * c[i - 1]
            d[i] -= w * d[i - 1]
        x = [0.0] * len(b)
        x[-1] = d[-1] / b[-1]
        for i in range(len(b) - 2, -1, -1):
            x[i] = (d[i] - c[i] * x[i + 1]) / b[i]
        m[1:n - 1] = x

    def f(t):
        i = max(0, min(n - 2, max(k for k in range(n - 1) if z[k] <= t) if t >= z[0] else 0))
        A = (z[i + 1] - t) / h[i]
        B = (t - z[i]) / h[i]
        return (A * r[i] + B * r[i + 1]
                + ((A ** 3 - A) * m[i] + (B ** 3 - B) * m[i + 1]) * h[i] ** 2 / 6.0)
    return f


def keyframes_of(rows):
    """[(time, [(z, r), ...]), ...] from flat (time, z, r) rows, as the source groups them."""
    frames = []
    for i in range(0, len(rows) - 2, 3):
        t, z, r = rows[i:i + 3]
        if not frames or frames[-1][0] != t:
            frames.append((t, []))
        frames[-1][1].append((z, r))
    return frames


def applied_and_saved(tornado, step):
    """Apply, then the Keyframes property and the saved scene's funnel.keyframes as frames."""
    activate("Accept")
    rows = list(tornado.FunnelKeyframes)
    path = os.path.join(out, "profile_%s.json" % step)
    tornado.SaveSceneFile = path
    tornado.InvokeCommand("SaveScene")
    saved = json.load(open(path))["funnel"]["keyframes"]
    saved = [(k["time"], [tuple(p) for p in k["profile"]]) for k in saved]
    frames = keyframes_of(rows)
    expect(saved == frames, "%s: the saved scene's keyframes are the property's %s"
           % (step, frames))
    return frames


def close(a, b, tol):
    return abs(a - b) <= tol


def same_points(a, b, tol=1e-9):
    return len(a) == len(b) and all(close(p[0], q[0], tol * max(1.0, abs(q[0]))) and
                                    close(p[1], q[1], tol * max(1.0, abs(q[1])))
                                    for p, q in zip(a, b))


status = 1
try:
    if loaded_plugin():
        note("plug-in loaded")
    tornado = new_tornado_applied()
    from paraview import simple, servermanager
    note("profile editor: picked keyframe %d" % ed.picked())
    ed.resize("", 1280, 1024)
    ed.resize_dock("propertiesDock", 470)
    ed.show("FunnelKeyframes")
    (x, y, w, h), shown = ed.geometry(ed.PLOT)
    expect(shown and w > 100 and h > 100,
           "the editor's plot is shown in the panel (%dx%d)" % (w, h))
    # Metres per pixel along r and z: the tolerance of a point placed with the mouse.
    x0, y0 = ed.pixel(0.0, 0.0)
    x1, y1 = ed.pixel(100.0, 100.0)
    dr, dz = 100.0 / abs(x1 - x0), 100.0 / abs(y1 - y0)
    note("pixel: %.3g m along r, %.3g m along z" % (dr, dz))

    # The table of the same property: hidden in the default view, shown by Table.
    hidden = ed.geometry("TwisterForgeProfileTable")[1]
    activate("TwisterForgeProfileTableButton")
    shown = ed.geometry("TwisterForgeProfileTable")[1]
    activate("TwisterForgeProfileTableButton")
    expect(not hidden and shown and not ed.geometry("TwisterForgeProfileTable")[1],
           "the (time, z, r) table: hidden, shown by Table, hidden again")

    # 1. The default profile's curve is the natural spline through its points.
    frames = keyframes_of(list(tornado.FunnelKeyframes))
    expect(len(frames) == 1, "one default keyframe")
    f = natural_spline(frames[0][1])
    drawn = [(z, r) for z, r in ed.curve(0) if frames[0][1][0][0] <= z <= frames[0][1][-1][0]]
    worst = max(abs(r - f(z)) for z, r in drawn)
    expect(len(drawn) > 100 and worst < 1e-9 * 90,
           "1. the drawn curve is the natural spline (%d samples, worst %.3g m)"
           % (len(drawn), worst))

    # 2. A preset.
    ed.set_value("TwisterForgeProfilePreset", 0)  # cone
    ed.set_value("TwisterForgeProfilePresetHeight", 800)
    ed.set_value("TwisterForgeProfilePresetBaseRadius", 50)
    activate("TwisterForgeProfileApplyPreset")
    frames = applied_and_saved(tornado, "preset")
    cone = [(100.0 * k, 50.0 * (1.0 + 2.0 * k / 8.0)) for k in range(9)]
    expect(len(frames) == 1 and frames[0][0] == 0.0 and same_points(frames[0][1], cone),
           "2. preset cone: %s" % frames)
    cone = frames[0][1]
    drawn = [(z, r) for z, r in ed.curve(0) if 0.0 <= z <= 800.0]
    worst = max(abs(r - 50.0 * (1.0 + 2.0 * z / 800.0)) for z, r in drawn)
    expect(worst < 1e-9, "2. the drawn cone is r = 50 (1 + 2 z / 800) (worst %.3g m)" % worst)
    ed.grab("FunnelKeyframes", os.path.join(out, "editor_cone.png"))

    # 3. Drag (400, 100) to r = 112.5.
    ed.drag(ed.PLOT, ed.pixel(400.0, 100.0), ed.pixel(400.0, 112.5))
    frames = applied_and_saved(tornado, "drag")
    p = frames[0][1]
    expect(len(p) == 9 and close(p[4][0], 400.0, 1.5 * dz) and close(p[4][1], 112.5, 1.5 * dr)
           and all(p[k] == cone[k] for k in range(9) if k != 4),
           "3. the dragged row is (%g, %g), the others stay" % p[4])
    # ParaView's undo stack holds the Apply (after it, the script's own setting of Save Scene
    # File): Edit > Undo back to before the Apply brings the cone back in the property and in
    # the editor's curve, Edit > Redo as often the drag.
    undos = 0
    while undos < 3:
        text = describe("actionEditUndo")[0]
        activate("actionEditUndo")
        undos += 1
        if "Apply" in text:
            break
    undone = keyframes_of(list(tornado.FunnelKeyframes))
    note("after %d Undo: the property %s, the editor %s" % (undos, undone, keyframes_of(ed.rows())))
    drawn = [(z, r) for z, r in ed.curve(0) if 0.0 <= z <= 800.0]
    worst = max(abs(r - 50.0 * (1.0 + 2.0 * z / 800.0)) for z, r in drawn)
    expect(undone == [(0.0, cone)] and keyframes_of(ed.rows()) == undone and worst < 1e-9,
           "3. Undo: the cone is back in the property and the editor (worst %.3g m)" % worst)
    for _ in range(undos):
        activate("actionEditRedo")
    expect(keyframes_of(list(tornado.FunnelKeyframes)) == [(0.0, p)] and
           ed.curve(0) != [] and abs(natural_spline(p)(400.0) - 112.5) < 1.5 * dr,
           "3. Redo: the drag is back")

    # 4. A drag of (0, 50) to r = -40 stops above r = 0, and says why.
    ed.drag(ed.PLOT, ed.pixel(*p[0]), ed.pixel(0.0, -40.0))
    said = ed.message()
    frames = applied_and_saved(tornado, "limit_r")
    q = frames[0][1]
    expect(len(q) == 9 and abs(q[0][0]) < 1e-9 and 0.0 < q[0][1] < 2.0 * dr and
           all(q[k] == p[k] for k in range(1, 9)),
           "4. the drag stopped at r = %g, above 0" % q[0][1])
    expect("Stopped at the limit" in said and "profile[0].r" in said,
           "4. the editor says why: %r" % said)

    # A drag of (400, 112.5) up past the next point (500, 112.5) stops below it: z must increase.
    p = q
    ed.drag(ed.PLOT, ed.pixel(*p[4]), ed.pixel(700.0, p[4][1]))
    said = ed.message()
    frames = applied_and_saved(tornado, "limit_z")
    q = frames[0][1]
    expect(len(q) == 9 and 500.0 - 2.0 * dz < q[4][0] < 500.0 and close(q[4][1], p[4][1], 1e-9) and
           all(q[k] == p[k] for k in range(9) if k != 4),
           "4. the drag stopped at z = %.9g, below the next point's 500" % q[4][0])
    expect("Stopped at the limit" in said and "strictly increasing" in said,
           "4. the editor says why: %r" % said)

    # 5. Add a point by a click, delete it (Delete), delete another (right click).
    g = natural_spline(q)
    ed.click(ed.PLOT, ed.pixel(650.0, g(650.0)))
    frames = applied_and_saved(tornado, "add_point")
    a = frames[0][1]
    added = [z for z, r in a if close(z, 650.0, 1.5 * dz)]
    expect(len(a) == 10 and len(added) == 1 and
           all(a[k][0] < a[k + 1][0] for k in range(9)),
           "5. a click added a row at z = %s" % added)
    ed.click(ed.PLOT, ed.pixel(*[pt for pt in a if pt[0] in added][0]))  # select it
    taken = ed.key(ed.PLOT, ed.KEY_DELETE)
    frames = applied_and_saved(tornado, "delete_point")
    expect(frames[0][1] == q, "5. Delete removed it: %s" % frames[0][1])
    note("Delete: taken %s, sources %s" % (taken, list(simple.GetSources().keys())))
    expect(taken and tornado.SMProxy in [p.SMProxy for p in simple.GetSources().values()],
           "5. the editor took Delete from the GUI's shortcuts (Edit > Delete): the Tornado "
           "stays")
    ed.click(ed.PLOT, ed.pixel(200.0, 75.0), button=2)
    frames = applied_and_saved(tornado, "right_click")
    expect(frames[0][1] == [pt for pt in q if pt[0] != 200.0],
           "5. a right click removed (200, 75): %s" % frames[0][1])
    q = frames[0][1]

    # 6. Add a keyframe (the current time, 0, is taken: 1 s after the last), widen its top.
    activate("TwisterForgeProfileAddKeyframe")
    frames = applied_and_saved(tornado, "add_keyframe")
    expect([t for t, _ in frames] == [0.0, 1.0] and same_points(frames[1][1], q) and
           ed.picked() == 1,
           "6. Add made keyframe 1 at t = 1 s, a copy of the held profile: %s"
           % [t for t, _ in frames])
    top = frames[1][1][-1]
    ed.drag(ed.PLOT, ed.pixel(*top), ed.pixel(top[0], 200.0))
    frames = applied_and_saved(tornado, "widen")
    expect(frames[0][1] == q and close(frames[1][1][-1][1], 200.0, 1.5 * dr),
           "6. keyframe 1's top widened to r = %g, keyframe 0 unchanged" % frames[1][1][-1][1])
    simple.GetTimeKeeper().Time = 0.5
    k1, k0, blend = ed.curve(0), ed.curve(2), ed.curve(1)
    worst = max(abs(b[1] - 0.5 * (u[1] + v[1])) for b, u, v in zip(blend, k1, k0))
    expect(len(blend) == len(k1) == len(k0) > 100 and worst < 1e-9 * 200,
           "6. the blend at t = 0.5 s is the mean of the keyframes (worst %.3g m)" % worst)
    ed.grab("FunnelKeyframes", os.path.join(out, "editor_keyframes.png"))

    # 7. Move keyframe 1 in time in the strip, then delete it.
    dt = 2.0 / abs(ed.strip_pixel(3.0)[0] - ed.strip_pixel(1.0)[0])
    ed.drag(ed.STRIP, ed.strip_pixel(1.0), ed.strip_pixel(3.0))
    frames = applied_and_saved(tornado, "move_keyframe")
    expect(len(frames) == 2 and close(frames[1][0], 3.0, 2.0 * dt),
           "7. keyframe 1 moved to t = %g" % frames[1][0])
    activate("TwisterForgeProfileDeleteKeyframe")
    frames = applied_and_saved(tornado, "delete_keyframe")
    expect(len(frames) == 1 and frames[0] == (0.0, q), "7. Delete left keyframe 0: %s" % frames)
    # The edited keyframes drive the funnel.
    simple.UpdatePipeline(proxy=tornado)
    funnel = simple.OutputPort(tornado, 2).GetDataInformation().GetNumberOfPoints()
    expect(funnel > 0, "the funnel has %d points" % funnel)

    # 8. Live feedback: with Auto Apply on, the funnel follows a drag before the button is
    # released (no Apply pressed).
    settings = servermanager.vtkPVGeneralSettings.GetInstance()
    settings.SetAutoApply(True)
    width = lambda: (lambda b: b[1] - b[0])(
        simple.OutputPort(tornado, 2).GetDataInformation().GetBounds())
    before = width()
    top = q[-1]
    ed.mouse(ed.PLOT, 0, ed.pixel(*top))
    for k in range(1, 5):
        ed.mouse(ed.PLOT, 1, ed.pixel(top[0], top[1] * (1.0 + 0.1 * k)))
    ed.wait(1500)
    live = keyframes_of(list(tornado.FunnelKeyframes))
    during = width()
    ed.mouse(ed.PLOT, 2, ed.pixel(top[0], top[1] * 1.4))
    ed.wait(1000)
    settings.SetAutoApply(False)
    expect(len(live) == 1 and close(live[0][1][-1][1], top[1] * 1.4, 1.5 * dr) and
           during > before + 0.3 * top[1],
           "8. Auto Apply: mid-drag the property's top r is %g (from %g) and the funnel %g m "
           "wide (from %g)" % (live[0][1][-1][1], top[1], during, before))

    # The picture of the README and the user guide: a narrow cone at t = 0 widening into an
    # hourglass at t = 4 s, the blend at t = 1.5 s, in the GUI at that time.
    ed.set_value("TwisterForgeProfilePreset", 0)  # cone
    ed.set_value("TwisterForgeProfilePresetHeight", 1000)
    ed.set_value("TwisterForgeProfilePresetBaseRadius", 30)
    activate("TwisterForgeProfileApplyPreset")
    activate("TwisterForgeProfileDuplicateKeyframe")
    ed.set_value("TwisterForgeProfileKeyframeTime", 4.0)
    ed.set_value("TwisterForgeProfilePreset", 4)  # hourglass
    ed.set_value("TwisterForgeProfilePresetBaseRadius", 90)
    activate("TwisterForgeProfileApplyPreset")
    frames = applied_and_saved(tornado, "picture")
    expect([t for t, _ in frames] == [0.0, 4.0], "the picture's keyframes at t = 0 and 4 s")
    # A drag of keyframe 1's point at z = 750, a picture at each step (the animated GIF of the
    # user guide, made with ImageMagick's convert when it is there).
    top = frames[1][1][6]
    start, end = ed.pixel(*top), ed.pixel(top[0], top[1] * 1.25)
    steps = []
    ed.mouse(ed.PLOT, 0, start)
    for k in range(11):
        w = k / 10.0
        ed.mouse(ed.PLOT, 1, (start[0] + w * (end[0] - start[0]), start[1]))
        steps.append(os.path.join(out, "drag_%02d.png" % k))
        ed.grab("FunnelKeyframes", steps[-1])
    ed.mouse(ed.PLOT, 2, end)
    if shutil.which("convert"):
        subprocess.run(["convert", "-delay", "25", "-loop", "0"] + steps + ["-delay", "150",
                        steps[-1], os.path.join(out, "profile_editor_drag.gif")],
                       check=True, timeout=120)
        note("animation %s" % os.path.join(out, "profile_editor_drag.gif"))
    activate("Accept")
    scene = simple.GetAnimationScene()
    times = list(tornado.TimestepValues)
    scene.AnimationTime = min(times, key=lambda t: abs(t - 1.5))
    ed.resize_dock("pipelineBrowserDock", height=150)
    for view in simple.GetViews():
        if view.GetXMLName() == "RenderView":
            # From the side and a little above, the funnel filling the view (30 degrees).
            b = simple.OutputPort(tornado, 2).GetDataInformation().GetBounds()
            centre = [0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5])]
            distance = 0.62 * (b[5] - b[4]) / math.tan(math.radians(15.0))
            way = [0.6, -0.8, 0.12]
            norm = math.sqrt(sum(w * w for w in way))
            view.CameraFocalPoint = centre
            view.CameraPosition = [c + distance * w / norm for c, w in zip(centre, way)]
            view.CameraViewUp = [0.0, 0.0, 1.0]
            view.StillRender()  # simple.Render would reset the camera on its first call
    ed.show("FunnelKeyframes")
    ed.screenshot(os.path.join(out, "gui_profile_editor.png"))
    ed.grab("FunnelKeyframes", os.path.join(out, "profile_editor.png"))
    for name in ("FunnelKeyframes", ed.PLOT, ed.STRIP):
        note("geometry of %s: %s" % (name, ed.geometry(name)))
    if not failures:
        status = 0
        note("PASS")
    else:
        note("FAILED: %d checks" % len(failures))
except Exception:
    note("FAILED:\n" + traceback.format_exc())
os._exit(status)
