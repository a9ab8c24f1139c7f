"""The condensation fills the funnel and the dust cloud hides its base (pvbatch under xvfb).

The default scene at t = 3.0 s (its physics unchanged; only its frames are fewer, one every
0.5 s, and its Density grid 64³, so that the test runs in well under a minute), shown with
the one look (twisterforge.look.apply_look) in a 480x270 view and saved. Then, with the same
camera, on a black background, three masks are rendered, each output alone in one flat
unlit colour:

  - the funnel's projected outline: the Funnel surface, opaque;
  - the condensation: the particles of Kind 1 (a Threshold of the Particles output) as the
    look draws them (Point Gaussian spheres of the look's radius);
  - the dust: the particles of Kind 0, the same way.

Required (the values measured when the test was written in brackets):
  - at least 60 % of the funnel-outline pixels are covered by condensation [89.7 %];
  - in a band on the ground line around the core's base (twice as wide as the funnel's
    diameter at the ground, as high as its radius, projected), at least 25 % of the pixels
    are covered by dust [50.4 %; the cloud is about as wide as the funnel];
  - in the look's picture, at least 40 % of the funnel-outline pixels change when the
    condensation is hidden (the condensation is what is seen there) [76 %].

It can fail: with the condensation switched off (argument `off`: the scene's
particles.condensation_per_step = 0) the funnel's coverage is 0 % and the look's change
about 3 %; with the dust off (argument `nodust`: particles.per_step = 0) the band's dust is 0 %.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
from paraview import servermanager, simple  # noqa: E402

import tftest  # noqa: E402
from tftest import check  # noqa: E402

WIDTH, HEIGHT = 480, 270
FUNNEL_COVERED = 0.60   # of the funnel-outline pixels, by condensation
BASE_DUSTY = 0.25       # of the box around the base, by dust
LOOK_CHANGED = 0.40     # of the funnel-outline pixels of the look's picture


def shot(view, name):
    path = os.path.join(tftest.OUTPUT_DIR, name + ".png")
    simple.SaveScreenshot(path, view, ImageResolution=[WIDTH, HEIGHT])
    return tftest.read_png(path)


def flat(d, rgb):
    """A flat, unlit, opaque colour."""
    d.ColorArrayName = ["POINTS", ""]
    d.AmbientColor = rgb
    d.DiffuseColor = rgb
    d.Ambient, d.Diffuse, d.Specular = 1.0, 0.0, 0.0
    d.Opacity = 1.0


def main():
    mode = sys.argv[1] if len(sys.argv) > 1 else ""
    os.makedirs(tftest.OUTPUT_DIR, exist_ok=True)
    changes = {"time.frames": 7, "time.frame_interval": 0.5,
               "particles.density_resolution": 64}
    if mode == "off":       # no condensation: the test must fail
        changes["particles.condensation_per_step"] = 0
    elif mode == "nodust":  # no dust: the test must fail
        changes.update({"particles.per_step": 0,
                        "particles.condensation_per_step":
                            tftest.load_scene(tftest.DEFAULT_SCENE)["particles"][
                                "condensation_per_step"]})
    path = tftest.derived_scene("coverage.json", changes)
    scene = tftest.load_scene(path)
    tftest.load_plugin(globals())
    from twisterforge import look

    tornado = globals()["Tornado"](SceneFile=path)
    errors = tftest.ErrorCapture(tornado)
    time = list(tornado.TimestepValues)[-1]
    check(abs(time - 3.0) < 1e-9, "the last frame at t = %g, not 3" % time)
    view = simple.CreateView("RenderView")
    view.ViewSize = [WIDTH, HEIGHT]
    view.ViewTime = time
    tornado.UpdatePipeline(time)
    handles = look.apply_look(tornado, view)
    reps = handles["representations"]
    ports = look.outputs(tornado)
    picture = shot(view, "look")

    # The look's picture without the condensation (the Density volume and the particles).
    for name in ("Particles", "Density"):
        if name in reps:
            reps[name].Visibility = 0
    bare = shot(view, "look_without_condensation")

    # The masks: one output alone, flat, on black.
    radius = reps["Particles"].GaussianRadius
    for rep in view.Representations:
        rep.Visibility = 0
    view.UseColorPaletteForBackground = 0
    view.BackgroundColorMode = "Single Color"
    view.Background = [0.0, 0.0, 0.0]
    view.OrientationAxesVisibility = 0

    funnel = reps["Funnel"]
    flat(funnel, [1.0, 1.0, 1.0])
    funnel.Visibility = 1
    outline = shot(view, "mask_funnel").max(axis=2) > 0.05
    funnel.Visibility = 0

    masks = {}
    for kind, name in ((1, "condensation"), (0, "dust")):
        selected = simple.Threshold(Input=ports["Particles"], Scalars=["POINTS", "Kind"],
                                    LowerThreshold=kind - 0.5, UpperThreshold=kind + 0.5)
        selected.UpdatePipeline(time)
        count = selected.GetDataInformation().GetNumberOfPoints()
        print("%s: %d particles" % (name, count), flush=True)
        d = simple.Show(selected, view)
        d.SetRepresentationType("Point Gaussian")
        d.ShaderPreset = "Sphere"
        d.GaussianRadius = radius
        flat(d, [1.0, 1.0, 1.0])
        masks[name] = shot(view, "mask_" + name).max(axis=2) > 0.05
        simple.Hide(selected, view)

    # The box around the base: the core's lowest point, projected; the funnel's radius at
    # the ground (its profile's first row) sets the box's size in pixels.
    core = servermanager.Fetch(ports["Core"])
    block = tftest.core_block(core)
    points = tftest.points_of(block)
    base = list(points[int(np.argmin(points[:, 2]))])
    ground_radius = scene["funnel"]["keyframes"][0]["profile"][0][1]
    matrix = view.GetActiveCamera().GetCompositeProjectionTransformMatrix(
        WIDTH / HEIGHT, -1.0, 1.0)

    def pixel(p):
        h = matrix.MultiplyPoint(list(p) + [1.0])
        return ((h[0] / h[3] + 1) * 0.5 * WIDTH, (h[1] / h[3] + 1) * 0.5 * HEIGHT)

    u, v = pixel(base)
    _, top = pixel([base[0], base[1], base[2] + ground_radius])
    r = max(top - v, 2.0)
    rows = slice(max(int(round(v)), 0), min(int(round(v + r)) + 1, HEIGHT))
    cols = slice(max(int(round(u - 2 * r)), 0), min(int(round(u + 2 * r)) + 1, WIDTH))
    box = masks["dust"][rows, cols]

    funnel_pixels = int(outline.sum())
    covered = float((outline & masks["condensation"]).sum()) / max(funnel_pixels, 1)
    dusty = float(box.mean()) if box.size else 0.0
    changed = np.abs(picture - bare).max(axis=2) > 0.05
    seen = float((outline & changed).sum()) / max(funnel_pixels, 1)
    print("funnel outline: %d pixels (%.1f %% of the view); covered by condensation %.1f %%"
          % (funnel_pixels, 100.0 * funnel_pixels / (WIDTH * HEIGHT), 100 * covered), flush=True)
    print("base at pixel (%.0f, %.0f), box %dx%d: dust %.1f %%"
          % (u, v, box.shape[1] if box.size else 0, box.shape[0] if box.size else 0,
             100 * dusty), flush=True)
    print("the look's picture: %.1f %% of the funnel-outline pixels change without the "
          "condensation" % (100 * seen), flush=True)

    check(funnel_pixels > 0.01 * WIDTH * HEIGHT, "the funnel's outline is %d pixels"
          % funnel_pixels)
    check(covered >= FUNNEL_COVERED, "condensation covers %.1f %% of the funnel's outline, "
          "under %.0f %%" % (100 * covered, 100 * FUNNEL_COVERED))
    check(dusty >= BASE_DUSTY, "dust covers %.1f %% of the box around the base, under %.0f %%"
          % (100 * dusty, 100 * BASE_DUSTY))
    check(seen >= LOOK_CHANGED, "the condensation changes %.1f %% of the funnel's outline in "
          "the look's picture, under %.0f %%" % (100 * seen, 100 * LOOK_CHANGED))
    check(not errors.errors, "errors: %s" % errors.errors)
    # The view goes before pvbatch's exit (GLXBadContext otherwise).
    simple.Delete(view)
    del view
    tftest.finish()


if __name__ == "__main__":
    main()
