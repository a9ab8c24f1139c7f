"""The one look (twisterforge.look, embedded in the plug-in), run by pvbatch under xvfb.

  look    the default scene at t = 0.4 s with apply_look in a 640x360 view:
          - `import twisterforge.look` works once the plug-in is loaded;
          - the representations: Core Surface with lines as tubes coloured by |Velocity|,
            Particles Point Gaussian, Funnel translucent in one colour, Glyphs 3D Glyphs
            hidden, Terrain Surface, the sky a gradient;
          - the camera: view up z; looking across the scene's wind (8, 3, 0) m/s (the view
            direction's horizontal part perpendicular to it within 1 degree) and from the side
            (within 20 degrees of horizontal); every corner of the core's and the funnel's boxes
            inside the view;
          - the annotations: the title is the scene's name, the time reads "t = 0.40 s", the
            peak wind is the fastest particle or velocity sample (fetched here, within 1 m/s) and
            its EF class that of theory.md's table; the Enhanced Fujita classes at the table's
            bounds; the ruler stands on the ground, its length 1, 2 or 5 times a power of ten;
            the colour legend is visible, in m/s;
          - the picture: at least 20 % of its pixels differ from the sky alone (everything
            hidden), the ground fills the bottom rows, and hiding the title changes the
            picture's upper left corner only;
          - with a Density volume (a stand-in image with a CondensationDensity array) it is
            shown as a Volume; with a Kind array the particles are coloured by it, as categories;
          - set_caption makes the caption, then changes its text; remove_look deletes the look's
            sources and hides the outputs; with a composite Particles input (a block of a
            series read back, as the museum kiosk's) the peak wind is its fastest particle.
  movie   scripts/demo_render.py on a 6-frame run of the command line at 192x108: 6 PNG
          frames and tornado.ogv, an Ogg Theora file (its pages' "OggS" and the "theora"
          header) of more than 2 kB.
"""
import math
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
from paraview import servermanager, simple  # noqa: E402

import tftest  # noqa: E402
from tftest import check  # noqa: E402

WIDTH, HEIGHT = 640, 360


def annotation_text(source, time):
    source.UpdatePipeline(time)
    table = servermanager.Fetch(source)
    column = table.GetColumnByName("Text") or table.GetColumn(0)
    return column.GetValue(0)


def fastest(source, port, time):
    source.UpdatePipeline(time)
    data = servermanager.Fetch(source, idx=port)
    speed = data.GetPointData().GetArray("Speed") if data else None
    return max(speed.GetRange(0)[1], 0.0) if speed and speed.GetNumberOfTuples() else 0.0


def test_look():
    tftest.load_plugin(globals())
    from twisterforge import look
    # theory.md, "How strong the winds are": EF0 29-38, EF1 38-49, EF2 50-60, EF3 61-74,
    # EF4 74-89, EF5 > 89 m/s.
    for speed, name in ((10.0, "below EF0"), (29.0, "below EF0"), (30.0, "EF0"), (38.5, "EF1"),
                        (55.0, "EF2"), (65.0, "EF3"), (80.0, "EF4"), (89.5, "EF5"),
                        (140.0, "EF5")):
        check(look.ef_class(speed) == name, "ef_class(%g) is %s, not %s"
              % (speed, look.ef_class(speed), name))

    scene = tftest.load_scene(tftest.DEFAULT_SCENE)
    tornado = globals()["Tornado"](SceneFile=tftest.DEFAULT_SCENE)
    time = tornado.TimestepValues[10]
    check(abs(time - 0.4) < 1e-9, "frame 10 at t = %g, not 0.4" % time)
    view = simple.CreateView("RenderView")
    view.ViewSize = [WIDTH, HEIGHT]
    view.ViewTime = time
    tornado.UpdatePipeline(time)
    handles = look.apply_look(tornado, view)
    reps = handles["representations"]

    core, particles, funnel = reps["Core"], reps["Particles"], reps["Funnel"]
    check(core.Representation == "Surface" and core.RenderLinesAsTubes == 1,
          "Core: %s, tubes %s" % (core.Representation, core.RenderLinesAsTubes))
    check(list(core.ColorArrayName) == ["POINTS", "Velocity"]
          and core.LookupTable.VectorMode == "Magnitude", "Core coloured by |Velocity|")
    check(particles.Representation == "Point Gaussian", "Particles: %s" % particles.Representation)
    check(funnel.Representation == "Surface" and 0 < funnel.Opacity < 1
          and not funnel.ColorArrayName[1], "Funnel translucent, one colour")
    check(reps["Glyphs"].Representation == "3D Glyphs" and reps["Glyphs"].Visibility == 0,
          "Glyphs: 3D Glyphs, hidden")
    check(reps["Terrain"].Representation == "Surface", "Terrain: Surface")
    check(view.BackgroundColorMode == "Gradient", "the sky: %s" % view.BackgroundColorMode)

    # The camera.
    position, focal, up = (list(view.CameraPosition), list(view.CameraFocalPoint),
                           list(view.CameraViewUp))
    d = [f - p for f, p in zip(focal, position)]
    dn = math.sqrt(sum(c * c for c in d))
    check(up[2] / math.sqrt(sum(c * c for c in up)) > math.cos(math.radians(1.0)), "view up z")
    check(abs(d[2]) / dn < math.sin(math.radians(20.0)), "from the side: %s" % d)
    wind = scene["core"]["wind"]
    across = (d[0] * wind[0] + d[1] * wind[1]) / (math.hypot(d[0], d[1]) * math.hypot(*wind[:2]))
    check(abs(across) < math.sin(math.radians(1.0)), "across the wind: cos = %g" % across)
    camera = view.GetActiveCamera()
    matrix = camera.GetCompositeProjectionTransformMatrix(WIDTH / HEIGHT, -1.0, 1.0)
    for port in (0, 2):
        b = tornado.GetDataInformation(port).GetBounds()
        for corner in range(8):
            p = [b[2 * i + ((corner >> i) & 1)] for i in range(3)]
            h = matrix.MultiplyPoint(p + [1.0])
            check(h[3] > 0 and abs(h[0] / h[3]) <= 1 and abs(h[1] / h[3]) <= 1,
                  "corner %s of port %d out of view" % (p, port))

    # The annotations.
    check(handles["title"].Visibility == 1 and
          simple.FindSource("Title").Text == scene["name"], "the title is the scene's name")
    check(annotation_text(simple.FindSource("Time"), time) == "t = 0.40 s",
          "the time reads %r" % annotation_text(simple.FindSource("Time"), time))
    text = annotation_text(simple.FindSource("Peak wind"), time)
    match = re.match(r"peak wind (\d+) m/s +(.+)$", text)
    check(match is not None, "the peak wind reads %r" % text)
    peak = max(fastest(tornado, 1, time), fastest(tornado, 3, time))
    if match:
        print("peak wind: %r (fetched: %.1f m/s)" % (text, peak), flush=True)
        check(abs(int(match.group(1)) - peak) <= 1.0, "peak wind %s, fetched %.1f m/s"
              % (match.group(1), peak))
        check(match.group(2) == look.ef_class(peak), "EF class %s for %.1f m/s"
              % (match.group(2), peak))
    ruler = simple.FindSource("Scale")
    length = ruler.Point2[2] - ruler.Point1[2]
    mantissa = length / 10 ** math.floor(math.log10(length))
    check(abs(ruler.Point1[2]) < 1e-9 and ruler.Point1[:2] == ruler.Point2[:2]
          and min(abs(mantissa - m) for m in (1, 2, 5)) < 1e-9,
          "the ruler: %s to %s" % (list(ruler.Point1), list(ruler.Point2)))
    bar = handles["bar"]
    check(bar is not None and bar.Visibility == 1 and "m/s" in bar.Title, "the legend in m/s")

    # The picture.
    out = tftest.OUTPUT_DIR
    os.makedirs(out, exist_ok=True)
    shot = os.path.join(out, "look.png")
    simple.SaveScreenshot(shot, view, ImageResolution=[WIDTH, HEIGHT])
    image = tftest.read_png(shot)
    check(image.shape == (HEIGHT, WIDTH, 3), "the picture is %s" % (image.shape,))
    title = handles["title"]
    title.Visibility = 0
    untitled = os.path.join(out, "look_untitled.png")
    simple.SaveScreenshot(untitled, view, ImageResolution=[WIDTH, HEIGHT])
    changed = np.abs(tftest.read_png(untitled) - image).max(axis=2) > 0.05
    rows, cols = np.nonzero(changed)
    check(len(rows) > 0 and rows.min() > HEIGHT // 2 and cols.max() < WIDTH // 2,
          "hiding the title changes the upper left only (%d pixels)" % len(rows))
    for rep in view.Representations:
        rep.Visibility = 0
    sky_path = os.path.join(out, "look_sky.png")
    simple.SaveScreenshot(sky_path, view, ImageResolution=[WIDTH, HEIGHT])
    sky = tftest.read_png(sky_path)
    differs = np.abs(image - sky).max(axis=2) > 0.05
    print("%.1f %% of the pixels differ from the sky; the bottom rows %.1f %%"
          % (100 * differs.mean(), 100 * differs[:HEIGHT // 20].mean()), flush=True)
    check(differs.mean() > 0.20, "%.1f %% of the pixels differ from the sky"
          % (100 * differs.mean()))
    check(differs[:HEIGHT // 20].mean() > 0.95, "the ground fills the bottom rows")

    # A Density volume and a Kind array (stand-ins for the outputs that carry them).
    ports = look.outputs(tornado)
    density = simple.Calculator(Input=simple.Wavelet(), ResultArrayName="CondensationDensity",
                                Function="max(RTData - 150, 0)")
    kinds = simple.Calculator(Input=ports["Particles"], ResultArrayName="Kind",
                              Function="ParticleId % 2")
    ports.update(Density=density, Particles=kinds)
    other = simple.CreateView("RenderView")
    other.ViewSize = [WIDTH, HEIGHT]
    other.ViewTime = time
    handles = look.apply_look(ports, other)
    volume = handles["representations"]["Density"]
    check(volume.Representation == "Volume"
          and list(volume.ColorArrayName) == ["POINTS", "CondensationDensity"],
          "Density: %s by %s" % (volume.Representation, list(volume.ColorArrayName)))
    dust = handles["representations"]["Particles"]
    check(list(dust.ColorArrayName) == ["POINTS", "Kind"]
          and dust.LookupTable.InterpretValuesAsCategories == 1, "Particles by Kind")
    simple.SaveScreenshot(os.path.join(out, "look_density.png"), other,
                          ImageResolution=[WIDTH, HEIGHT])

    # set_caption: makes the caption the look had none of, then changes its text.
    caption = look.set_caption(handles, "first")
    check(handles["caption"] is caption and caption.Input.Text == "first"
          and caption.Visibility == 1, "set_caption makes a visible caption")
    check(look.set_caption(handles, "second") is caption and caption.Input.Text == "second",
          "set_caption changes the caption's text")
    # remove_look: the look's sources are deleted, the outputs' representations hidden.
    made = list(handles["sources"])
    look.remove_look(handles)
    left = [p for p in simple.GetSources().values() if any(p is m for m in made)]
    check(made and not left and volume.Visibility == 0 and dust.Visibility == 0,
          "remove_look deletes its %d sources (%d left) and hides the outputs"
          % (len(made), len(left)))
    # A composite input (a block of a series read back, as the museum kiosk's): the peak
    # wind is its blocks' fastest particle.
    grouped = simple.GroupDatasets(Input=[ports["Particles"]])
    handles = look.apply_look({"Core": ports["Core"], "Particles": grouped}, other)
    text = annotation_text(handles["wind"].Input, time)
    match = re.match(r"peak wind (\d+) m/s +(.+)$", text)
    peak = fastest(tornado, 1, time)
    check(match is not None and peak > 1.0 and abs(int(match.group(1)) - peak) <= 1.0,
          "the peak wind of a composite input reads %r (fetched: %.1f m/s)" % (text, peak))
    # At t = 0 the Particles hold no point yet, and their data information lists no array: the
    # look colours them by Kind all the same (they carry it once seeded), not by Age (which
    # painted the condensation in the dust's browns for the whole animation).
    tornado.UpdatePipeline(0.0)
    first = simple.CreateView("RenderView")
    first.ViewSize = [WIDTH, HEIGHT]
    first.ViewTime = 0.0
    particles = look.apply_look(tornado, first)["representations"]["Particles"]
    check(list(particles.ColorArrayName) == ["POINTS", "Kind"],
          "at t = 0 the Particles by Kind: %s" % list(particles.ColorArrayName))
    # Both views go before the exit: Mesa's GLX otherwise fails on the second view's context
    # while the interpreter tears down ("GLXBadContext"), after every check.
    for v in (first, other, view):
        simple.Delete(v)


def test_movie():
    out = os.path.join(tftest.OUTPUT_DIR, "movie")
    run = subprocess.run([tftest.CLI, "run", tftest.DEFAULT_SCENE, "--out", out, "--frames", "6",
                          "--overwrite"], capture_output=True, text=True)
    check(run.returncode == 0, "twisterforge run: %s" % run.stderr[-500:])
    pvbatch = os.environ.get("PVBATCH", "/usr/bin/pvbatch")
    render = subprocess.run([pvbatch, os.path.join(tftest.SOURCE_DIR, "scripts", "demo_render.py"),
                             "--pvd", os.path.join(out, "tornado.pvd"), "--out", out,
                             "--scene", tftest.DEFAULT_SCENE, "--size", "192x108",
                             "--plugin", tftest.PLUGIN], capture_output=True, text=True)
    print(render.stdout[-400:], flush=True)
    if render.returncode != 0:
        # All of it: xvfb_retry.sh retries when it reads "bad X server connection".
        print(render.stderr, flush=True)
    check(render.returncode == 0, "demo_render.py exited %d" % render.returncode)
    frames = sorted(f for f in os.listdir(out) if re.match(r"frame_\d{4}\.png$", f))
    check(frames == ["frame_%04d.png" % k for k in range(6)], "the frames: %s" % frames)
    movie = os.path.join(out, "tornado.ogv")
    data = open(movie, "rb").read() if os.path.isfile(movie) else b""
    print("tornado.ogv: %d bytes, %d Ogg pages" % (len(data), data.count(b"OggS")), flush=True)
    check(len(data) > 2048 and data.startswith(b"OggS") and b"theora" in data[:200]
          and data.count(b"OggS") >= 3, "tornado.ogv: an Ogg Theora movie of more than 2 kB")


if __name__ == "__main__":
    {"look": test_look, "movie": test_movie}[sys.argv[1]]()
    tftest.finish()
