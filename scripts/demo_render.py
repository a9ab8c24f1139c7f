"""Renders the frames and the movie of a TwisterForge run, for the demo (scripts/demo.sh).

  xvfb-run -a /usr/bin/pvbatch scripts/demo_render.py --pvd OUT/tornado.pvd --out OUT \
      [--scene SCENE.json] [--every K] [--size 1280x720] [--movie tornado.ogv] [--title T]
      [--caption C] [--time T] [--ground land|sea] [--close-up] [--core-only]
      [--plugin TwisterForge.so]

Reads the time series the command line wrote (tornado.pvd: core_NNNN.vtp, particles_NNNN.vtp,
funnel_NNNN.vtp, debris_NNNN.vtp, solids_NNNN.vtp, terrain.vtp or a sea's terrain_NNNN.vtp),
shows it with the one look
(twisterforge.look.apply_look, embedded in the plug-in: the plug-in is loaded for it) and
saves it with ParaView's own animation writer: OUT/frame_NNNN.png (NNNN the simulation frame;
with --every K every K-th frame, and always the last) and the movie OUT/MOVIE (Ogg Theora
.ogv, or .avi through FFmpeg; --movie "" for none), at 25 frames a second.

The camera and the core's colour scale are fixed for the whole run: the box of everything
the tornado sweeps through over the run, and the speeds up to their 98th percentile (the first
frames carry a short transient at the base several times faster than the rest).
"""
import argparse
import json
import math
import os
import sys
import time as clock
import xml.etree.ElementTree as ElementTree

from paraview import simple
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

HERE = os.path.dirname(os.path.abspath(__file__))
PLUGIN = os.environ.get("TWISTERFORGE_PLUGIN", os.path.join(
    HERE, "..", "build", "lib", "paraview-plugins", "TwisterForge", "TwisterForge.so"))


def parse_arguments(argv):
    parser = argparse.ArgumentParser(description="Render the frames and the movie of a run.")
    parser.add_argument("--pvd", required=True, help="tornado.pvd written by twisterforge run")
    parser.add_argument("--out", required=True, help="folder for frame_NNNN.png and the movie")
    parser.add_argument("--scene", help="the scene file (for its name and wind)")
    parser.add_argument("--every", type=int, default=1, help="render every K-th frame (default 1)")
    parser.add_argument("--size", default="1280x720", help="image size WxH (default 1280x720)")
    parser.add_argument("--movie", default="tornado.ogv",
                        help="the movie's file name in OUT (.ogv or .avi; '' for none)")
    parser.add_argument("--frames-too", dest="frames", action="store_true", default=True,
                        help=argparse.SUPPRESS)
    parser.add_argument("--no-frames", dest="frames", action="store_false",
                        help="write the movie only")
    parser.add_argument("--title", help="title (default: the scene's name)")
    parser.add_argument("--caption", help="a line at the bottom (default none)")
    parser.add_argument("--time", type=float,
                        help="one picture only: the frame nearest this time, OUT/frame.png")
    parser.add_argument("--ground", choices=("land", "sea"),
                        help="land (grass, dust) or sea (water, spray); default: sea when the "
                             "scene's terrain.type is \"sea\", else land")
    parser.add_argument("--close-up", action="store_true",
                        help="frame the solids (a house) and the debris instead of the tornado, "
                             "the dust hidden")
    parser.add_argument("--core-only", action="store_true",
                        help="hide the particles and the funnel: the core's lines show (a "
                             "multiple-vortex core's suction vortices)")
    parser.add_argument("--plugin", default=PLUGIN, help="the TwisterForge plug-in")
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


def read_parts(pvd):
    """{part prefix: [file, ...] in time order} and the times, from the collection."""
    root = ElementTree.parse(pvd).getroot()
    folder = os.path.dirname(os.path.abspath(pvd))
    parts = {}
    for d in root.iter("DataSet"):
        name = os.path.basename(d.get("file", ""))
        prefix = name.rsplit("_", 1)[0]
        parts.setdefault(prefix, []).append((float(d.get("timestep")), os.path.join(folder, name)))
    for prefix in parts:
        parts[prefix].sort()
    if not parts.get("core"):
        sys.exit("demo_render: %s lists no core_NNNN.vtp" % pvd)
    return parts


def survey(files):
    """The box of the given series over the whole run and the top of the core's speeds."""
    bounds = None
    speeds = []
    reader = vtkXMLPolyDataReader()
    for path, is_core in files:
        reader.SetFileName(path)
        reader.Update()
        data = reader.GetOutput()
        if data.GetNumberOfPoints() == 0:
            continue
        b = data.GetBounds()
        bounds = list(b) if bounds is None else [
            min(bounds[i], b[i]) if i % 2 == 0 else max(bounds[i], b[i]) for i in range(6)]
        velocity = data.GetPointData().GetArray("Velocity") if is_core else None
        if velocity is not None:
            speeds.extend(math.sqrt(sum(c * c for c in velocity.GetTuple3(i)))
                          for i in range(velocity.GetNumberOfTuples()))
    speeds.sort()
    top = speeds[min(len(speeds) - 1, int(0.98 * len(speeds)))] if speeds else 1.0
    step = 10.0 if top > 20 else 1.0
    return bounds, max(step, math.ceil(top / step) * step)


def main(argv):
    args = parse_arguments(argv)
    started = clock.time()
    simple.LoadPlugin(args.plugin, remote=False, ns=globals())
    from twisterforge.look import apply_look

    parts = read_parts(args.pvd)
    times = [t for t, _ in parts["core"]]
    scene = {}
    if args.scene:
        with open(args.scene) as f:
            scene = json.load(f)
    title = args.title or scene.get("name") or "TwisterForge tornado"
    wind = scene.get("core", {}).get("wind", [0.0, 0.0, 0.0])
    if args.ground is None:
        args.ground = "sea" if scene.get("terrain", {}).get("type") == "sea" else "land"

    # The box: the core and the funnel of every frame, the particles of a few (they stay
    # inside the funnel's reach); the core's speeds of every frame.
    n = len(times)
    sample = sorted(set(range(0, n, max(1, n // 10))) | {n - 1})
    files = [(p, True) for _, p in parts["core"]]
    files += [(parts["funnel"][k][1], False) for k in sample if "funnel" in parts]
    files += [(parts[k][i][1], False) for k in ("particles", "debris", "solids") if k in parts
              for i in sample]
    bounds, speed_top = survey(files)
    if args.close_up:
        # The solids and the debris at the frame shown (over the run without --time), and as
        # much again around them, at least 20 m.
        shown = sample if args.time is None else [
            min(range(n), key=lambda i: abs(times[i] - args.time))]
        near, _ = survey([(parts[k][i][1], False) for k in ("solids", "debris") if k in parts
                          for i in shown])
        if near is not None:
            reach = max(near[1] - near[0], near[3] - near[2], near[5] - near[4], 20.0)
            bounds = [near[0] - reach, near[1] + reach, near[2] - reach, near[3] + reach,
                      near[4], near[5] + reach]

    view = simple.CreateView("RenderView")
    view.ViewSize = args.resolution
    view.EnableRenderOnInteraction = 0
    names = {"core": "Core", "particles": "Particles", "funnel": "Funnel", "debris": "Debris",
             "solids": "Solids", "density": "Density", "terrain": "Terrain"}
    ports = {}
    for prefix, name in names.items():
        if len(parts.get(prefix, [])) == n:
            reader = (simple.XMLImageDataReader if prefix == "density" else
                      simple.XMLPolyDataReader)(FileName=[p for _, p in parts[prefix]])
            ports[name] = reader
    # The ground: terrain_NNNN.vtp a frame for a sea (a ground that moves), else terrain.vtp.
    terrain = os.path.join(os.path.dirname(os.path.abspath(args.pvd)), "terrain.vtp")
    if "Terrain" not in ports and os.path.isfile(terrain):
        ports["Terrain"] = simple.XMLPolyDataReader(FileName=[terrain])
    for reader in ports.values():
        reader.UpdatePipeline(0)
    if "Terrain" in ports and bounds is not None:
        bounds[4] = min(bounds[4], ports["Terrain"].GetDataInformation().GetBounds()[4])
    look = apply_look(ports, view, title=title, caption=args.caption, bounds=bounds,
                      wind=wind, speed_range=(0.0, speed_top), ground=args.ground,
                      eye=0.8 if args.close_up else None)
    if args.close_up and "Particles" in look["representations"]:
        look["representations"]["Particles"].Visibility = 0   # the dust would hide the planks
    if args.core_only:
        for name in ("Particles", "Funnel"):
            if name in look["representations"]:
                look["representations"][name].Visibility = 0

    # The animation: one step per frame of the run (the readers number them 0, 1, ...).
    animation = simple.GetAnimationScene()
    animation.UpdateAnimationUsingDataTimeSteps()
    animation.PlayMode = "Snap To TimeSteps"
    os.makedirs(args.out, exist_ok=True)
    if args.time is not None:
        k = min(range(n), key=lambda i: abs(times[i] - args.time))
        animation.AnimationTime = k
        path = os.path.join(args.out, "frame.png")
        simple.SaveScreenshot(path, view, ImageResolution=args.resolution)
        print("demo_render: frame %d (t = %.2f s) in %s in %.1f s"
              % (k, times[k], path, clock.time() - started), flush=True)
        return
    digits = max(4, len(str(n - 1)))
    written = 0
    if args.frames:
        simple.SaveAnimation(os.path.join(args.out, "frame.png"), view,
                             ImageResolution=args.resolution, FrameStride=args.every,
                             FrameWindow=[0, n - 1], SuffixFormat="_%%0%dd" % digits)
        written = len(range(0, n, args.every))
        if (n - 1) % args.every:
            # The stride skipped the last frame: it is always rendered.
            animation.AnimationTime = n - 1
            simple.SaveScreenshot(os.path.join(args.out, "frame_%0*d.png" % (digits, n - 1)),
                                  view, ImageResolution=args.resolution)
            written += 1
    if args.movie:
        movie = os.path.join(args.out, args.movie)
        simple.SaveAnimation(movie, view, ImageResolution=args.resolution, FrameRate=25,
                             FrameStride=args.every, FrameWindow=[0, n - 1])
    print("demo_render: %d PNG frames%s (%dx%d) in %s in %.1f s"
          % (written, " and %s" % args.movie if args.movie else "", args.resolution[0],
             args.resolution[1], args.out, clock.time() - started), flush=True)


main(sys.argv[1:])
