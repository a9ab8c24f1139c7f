"""The TwisterForge museum kiosk's player (started and supervised by scripts/museum.sh).

    /usr/bin/python3 scripts/museum_kiosk.py prepare --playlist FILE --cache DIR --cli PROGRAM
    pvpython scripts/museum_kiosk.py play --cache DIR [--size full|WxH] [--log FILE]
                                          [--hold S] [--speed X] [--loops N] [--plugin SO]

prepare: reads the playlist (Data/museum/playlist.txt describes the format) and computes every
scene of it into the cache once, with the command line (`twisterforge run`): DIR/<scene>-<hash>/
tornado.pvd and its core_NNNN.vtp, particles_NNNN.vtp, funnel_NNNN.vtp, ... (hash: of the scene
file's bytes; a folder is computed again when the scene file or the twisterforge program
changed). Then it writes DIR/kiosk.json, the resolved playlist the player plays: for each entry
the series, its frame times, its parts, the bounds its camera frames, the core's speed range,
the scene's wind and ground (land, or sea for a waterspout), the title and the captions. Plain
Python, no ParaView session (VTK's XML reader for the bounds, where importable: Debian's
/usr/bin/python3 has it).

play: plays the prepared playlist forever (or --loops N passes) in one render window of
pvpython, full screen by default, with the project's one look (twisterforge.look, in the
plug-in: --plugin, default $TWISTERFORGE_PLUGIN or the build's), from the entry it was playing
when it last stopped (DIR/kiosk-state.json: a restarted player resumes that scene from its
start). Frame k of a scene is presented at (t_k - t_0) / speed seconds after the scene's first
frame, by a steady clock (time.monotonic): the next frame is read from the cache before its due
time, then the player sleeps until that time and renders it. A frame that could not be read and
drawn in time is skipped (the next one due is shown), so playback stays in real time and never
shows a frame twice or out of order. Every frame (and every second while it waits) the player
touches DIR/kiosk-heartbeat, by which museum.sh sees a hung player. --log appends a line, a
JSON object, per event: "start" and "window" (the player's), "scene" (its title and first
caption), and one "frame" per presented frame (the entry, the frame k of n, its scene time t,
its due and its presentation time `shown` in seconds after the scene's first frame, the
caption's index, the frames skipped so far, the camera's position); museum.sh adds "supervisor"
lines (a player started, exited, restarted). The kiosk's test
(Testing/Python/TestMuseumKiosk.py) checks the pace on it.

Why pvpython's render window and not the ParaView GUI with --script: the GUI keeps its menus,
toolbars and keyboard shortcuts (View > panels, Edit, the Python shell, Ctrl+Space, the
camera's mouse interaction), which a script cannot remove (ParaView 5.11's Python has no Qt
bindings), so a visitor at the keyboard or mouse could edit the pipeline. pvpython's window is
a bare X window: no panels, no menus, made full screen (override-redirect: no window manager
frame, stays above the desktop) with the cursor hidden, and its interactor has no interactor
style, so keys and mouse do nothing; the player only drains the window's events.
"""
import argparse
import hashlib
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
import xml.etree.ElementTree as ElementTree

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, ".."))
SCENES = os.path.join(ROOT, "Data", "scenes")
MANIFEST = "kiosk.json"
STATE = "kiosk-state.json"
STAMP = ".museum-stamp"
PLUGIN = os.path.join(ROOT, "build", "lib", "paraview-plugins", "TwisterForge",
                      "TwisterForge.so")


def fail(message):
    print("museum: error: " + message, file=sys.stderr, flush=True)
    sys.exit(1)


# ---------------------------------------------------------------------------------------------
# The playlist
# ---------------------------------------------------------------------------------------------
def parse_playlist(path):
    """[{scene, title, captions: [[time, text], ...]}] from a playlist file.

    A line that starts with '#' and a blank line are skipped. A line that starts in the first
    column names a scene: a file name of Data/scenes (".json" may be left out) or a path
    (relative to the playlist's folder), then, after white space, an optional title (default:
    the scene's "name"). An indented line under it is a caption of that scene: a time in
    seconds of the scene's time, white space, the text; a caption is shown from its time until
    the next one's (default, a scene without captions: its "description", from t = 0). An
    indented line right under a caption that does not start with a number goes on with its
    text."""
    entries = []
    previous_was_caption = False
    folder = os.path.dirname(os.path.abspath(path))
    try:
        with open(path, encoding="utf-8") as f:
            lines = f.read().splitlines()
    except OSError as e:
        fail("cannot read the playlist %s: %s" % (path, e.strerror))
    for number, line in enumerate(lines, 1):
        where = "%s:%d" % (path, number)
        if not line.strip() or line.lstrip().startswith("#"):
            previous_was_caption = False
            continue
        previous_was_caption = line[0] in " \t" and previous_was_caption
        if line[0] in " \t":
            if not entries:
                fail(where + ": a caption (an indented line) before the first scene")
            parts = line.split(None, 1)
            captions = entries[-1]["captions"]
            try:
                at = float(parts[0])
            except ValueError:
                if captions and previous_was_caption:  # the caption goes on
                    captions[-1][1] += " " + line.strip()
                    continue
                at = float("nan")
            if len(parts) < 2 or not (at >= 0.0 and at < 1e9):
                fail(where + ": a caption is a time >= 0 (s) and a text, got %r" % line.strip())
            if captions and at <= captions[-1][0]:
                fail(where + ": caption times must increase (%g after %g)"
                     % (at, captions[-1][0]))
            captions.append([at, parts[1].strip()])
            previous_was_caption = True
            continue
        parts = line.split(None, 1)
        entries.append({"scene": resolve_scene(parts[0], folder, where),
                        "title": parts[1].strip() if len(parts) > 1 else None,
                        "captions": []})
    if not entries:
        fail("the playlist %s names no scene" % path)
    return entries


def resolve_scene(name, folder, where):
    candidates = [os.path.join(folder, name)]
    if not os.path.isabs(name):
        candidates.append(os.path.join(SCENES, name))
        if not name.endswith(".json"):
            candidates.append(os.path.join(SCENES, name + ".json"))
    for c in candidates:
        if os.path.isfile(c):
            return os.path.abspath(c)
    fail(where + ": no scene file %r (looked for %s)" % (name, ", ".join(candidates)))


# ---------------------------------------------------------------------------------------------
# prepare: the cache
# ---------------------------------------------------------------------------------------------
def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def series_info(pvd):
    """(times, blocks, bounds, speed) of a collection the command line wrote: its sorted,
    distinct time steps, the names of its parts (Core, Particles, Funnel, Terrain, ...), the
    bounds [x0, x1, y0, y1, z0, z1] of its Core and Funnel over its first, middle and last
    frames (the camera's frame; None when there are neither) and the top of the core's speed
    |Velocity| over those frames, rounded up to 10 m/s (the range of the core's colours; None
    without). Read with VTK's XML reader: /usr/bin/python3 is Debian ParaView's Python, its
    vtkmodules are there."""
    root = ElementTree.parse(pvd).getroot()
    sets = list(root.iter("DataSet"))
    times = sorted({float(d.get("timestep")) for d in sets})
    blocks = sorted({d.get("name") for d in sets if d.get("name")})
    if not times:
        return times, blocks, None, None
    try:
        from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
    except ImportError:  # another Python: the player reads them
        return times, blocks, None, None
    picks = {times[0], times[len(times) // 2], times[-1]}
    box = None
    speed = 0.0
    folder = os.path.dirname(pvd)
    for d in sets:
        if float(d.get("timestep")) in picks and d.get("name") in ("Core", "Funnel"):
            reader = vtkXMLPolyDataReader()
            reader.SetFileName(os.path.join(folder, d.get("file")))
            reader.Update()
            data = reader.GetOutput()
            if data.GetNumberOfPoints() == 0:
                continue
            b = data.GetBounds()
            box = list(b) if box is None else [min(box[i], b[i]) if i % 2 == 0 else
                                               max(box[i], b[i]) for i in range(6)]
            velocity = data.GetPointData().GetArray("Velocity")
            if d.get("name") == "Core" and velocity is not None:
                speed = max([speed] + [sum(x * x for x in velocity.GetTuple3(i)) ** 0.5
                                       for i in range(velocity.GetNumberOfTuples())])
    top = 10.0 * max(1.0, -(-speed // 10.0)) if speed > 0.0 else None
    return times, blocks, box, top


def ground_of(scene, meta):
    """"sea" for a waterspout (the scene's file name or its name says so: the paper's Fig. 7,
    as scripts/paper_figures.sh renders it), otherwise "land": the one look's ground."""
    words = (os.path.basename(scene) + " " + str(meta.get("name", ""))).lower()
    return "sea" if "waterspout" in words else "land"


def prepare(args):
    entries = parse_playlist(args.playlist)
    os.makedirs(args.cache, exist_ok=True)
    cli = os.path.abspath(args.cli)
    if not os.access(cli, os.X_OK):
        fail("no twisterforge program at %s" % cli)
    program = sha256(cli)
    computed = {}
    for e in entries:
        scene = e["scene"]
        with open(scene, "rb") as f:
            data = f.read()
        try:
            meta = json.loads(data.decode("utf-8"))
        except (UnicodeDecodeError, ValueError) as error:
            fail("%s: not a JSON scene file (%s)" % (scene, error))
        if scene not in computed:
            stem = os.path.splitext(os.path.basename(scene))[0]
            out = os.path.join(os.path.abspath(args.cache),
                               "%s-%s" % (stem, hashlib.sha256(data).hexdigest()[:12]))
            stamp = os.path.join(out, STAMP)
            pvd = os.path.join(out, "tornado.pvd")
            fresh = False
            if os.path.isfile(stamp) and os.path.isfile(pvd):
                with open(stamp) as f:
                    fresh = f.read().strip() == program
            if fresh:
                print("museum: %s: cached in %s" % (os.path.basename(scene), out), flush=True)
            else:
                print("museum: computing %s into %s" % (os.path.basename(scene), out), flush=True)
                command = [cli, "run", scene, "--out", out, "--overwrite"]
                if args.quiet:
                    command.append("--quiet")
                if subprocess.call(command) != 0:
                    fail("twisterforge run failed on %s (the playlist's scene)" % scene)
                with open(stamp, "w") as f:
                    f.write(program + "\n")
            computed[scene] = pvd
        pvd = computed[scene]
        times, blocks, bounds, speed = series_info(pvd)
        if not times:
            fail("%s: the series has no frames" % pvd)
        e["pvd"] = pvd
        e["times"] = times
        e["blocks"] = blocks
        e["bounds"] = bounds
        e["speed_range"] = [0.0, speed] if speed else None
        wind = (meta.get("core") or {}).get("wind")
        e["wind"] = [float(w) for w in wind] if isinstance(wind, list) and len(wind) == 3 \
            else [0.0, 0.0, 0.0]
        e["ground"] = ground_of(scene, meta)
        if e["title"] is None:
            e["title"] = meta.get("name") or os.path.basename(scene)
        if not e["captions"]:
            e["captions"] = [[0.0, meta.get("description", "")]]
    manifest = os.path.join(args.cache, MANIFEST)
    with open(manifest + ".tmp", "w", encoding="utf-8") as f:
        json.dump({"version": 1, "playlist": os.path.abspath(args.playlist),
                   "entries": entries}, f, indent=1)
    os.replace(manifest + ".tmp", manifest)
    print("museum: %d scenes ready (%s)" % (len(entries), manifest), flush=True)


# ---------------------------------------------------------------------------------------------
# The look: the project's one look (Plugin/twisterforge/look.py, embedded in the plug-in; the
# player loads the plug-in for it), through a thin adapter. apply_look(source, view, title,
# caption, ...) returns an object with set_caption(text), show(), hide() and delete(); the
# kiosk calls nothing else of it.
# ---------------------------------------------------------------------------------------------
PARTS = ("Core", "Particles", "Funnel", "Glyphs", "Terrain", "Debris", "Solids")


class KioskLook:
    """One entry's look: the PVD reader's parts (ExtractBlock proxies, the dict the one look
    takes), the one look's handles, and what a later show() restores. The kiosk keeps one look
    per playlist entry and shows one at a time (creating and deleting ParaView proxies every
    scene would leak a little memory each time, and costs a second or two). The looks share
    the view and ParaView's colour maps (one per array name: the core's speed, the dust's
    kind or age, the terrain's elevation): show() puts back this look's camera and colour
    maps, which another entry's look may have changed."""

    def __init__(self, view, parts, handles):
        from paraview import simple
        self.view = view
        self.parts = parts  # {part name: ExtractBlock}: deleted after the look's sources
        self.handles = handles
        self.camera = (list(view.CameraFocalPoint), list(view.CameraPosition),
                       list(view.CameraViewUp), float(view.CameraViewAngle))
        self.visible = {}  # representation -> its visibility as the look made it
        for d in self.representations():
            self.visible[d] = int(d.Visibility)
        self.maps = []  # (transfer function, {property: value}) as the look left them
        for d in handles["representations"].values():
            name = d.ColorArrayName[1] if d.ColorArrayName else ""
            if not name:
                continue
            lut = simple.GetColorTransferFunction(name)
            self.maps.append((lut, snapshot(lut, ("RGBPoints", "IndexedColors", "Annotations",
                                                  "InterpretValuesAsCategories",
                                                  "AutomaticRescaleRangeMode", "VectorMode"))))
            if d.GetProperty("ScalarOpacityFunction") is not None and name != "Velocity":
                opacity = simple.GetOpacityTransferFunction(name)
                self.maps.append((opacity, snapshot(opacity, ("Points",))))

    def representations(self):
        h = self.handles
        reps = list(h["representations"].values())
        reps += [h[k] for k in ("horizon", "ruler", "title", "caption", "time", "wind")
                 if h.get(k) is not None]
        return reps

    def set_caption(self, text):
        from twisterforge.look import set_caption
        d = set_caption(self.handles, text)
        self.visible.setdefault(d, 1)  # made now, when the look had none

    def show(self):
        for d, visible in self.visible.items():
            d.Visibility = visible
        for function, values in self.maps:
            for key, value in values.items():
                setattr(function, key, value)
        if self.handles.get("bar") is not None:
            self.handles["bar"].Visibility = 1
        focal, position, up, angle = self.camera
        self.view.CameraFocalPoint = focal
        self.view.CameraPosition = position
        self.view.CameraViewUp = up
        self.view.CameraViewAngle = angle

    def hide(self):
        for d in self.visible:
            d.Visibility = 0
        if self.handles.get("bar") is not None:
            self.handles["bar"].Visibility = 0

    def delete(self):
        from paraview.simple import Delete
        from twisterforge.look import remove_look
        self.hide()
        remove_look(self.handles)
        for p in reversed(list(self.parts.values())):
            Delete(p)
        self.parts = {}
        self.visible = {}
        self.maps = []


def snapshot(proxy, names):
    values = {}
    for name in names:
        if proxy.GetProperty(name) is not None:
            value = getattr(proxy, name)
            values[name] = list(value) if hasattr(value, "__len__") and \
                not isinstance(value, str) else value
    return values


def wrap(text, width=90):
    return "\n".join(textwrap.wrap(text, width)) if text else " "


def apply_look(source, view, title, caption, blocks=None, bounds=None, wind=None,
               ground="land", speed_range=None):
    """Shows `source` (a PVD reader of a cached series: blocks Core, Particles, Funnel,
    Terrain, Debris, Solids) in `view` with the one look (twisterforge.look.apply_look: sky,
    ground, the core coloured by its speed and its legend, the funnel, the dust, debris and
    solids, the title, the time, the ruler, the peak wind) and the caption, the camera from
    the side across `wind` framing `bounds`. blocks, bounds, wind, ground and speed_range
    (the series' part names, the Core's and Funnel's bounds over the series, the scene's
    core.wind, "land" or "sea", the core's speeds: prepare's) spare reading them here."""
    from paraview.simple import ExtractBlock
    from twisterforge.look import apply_look as one_look
    if blocks is None:
        blocks = block_names(source)
    times = list(source.TimestepValues) or [0.0]
    parts = {}
    for name in PARTS:
        if name in blocks:
            parts[name] = ExtractBlock(registrationName=name, Input=source,
                                       Selectors=["/Root/" + name])
            parts[name].UpdatePipeline(times[0])  # its arrays, for the colour maps
    focus = list(bounds) if bounds else camera_bounds(source, lambda name: parts.get(name))
    focus[4] = min(focus[4], 0.0)
    if "Terrain" in parts:
        terrain = parts["Terrain"].GetDataInformation().GetBounds()
        if terrain[4] <= terrain[5]:
            focus[4] = min(focus[4], terrain[4])
    handles = one_look(parts, view, title=title, caption=wrap(caption), bounds=focus,
                       wind=wind or [0.0, 0.0, 0.0], speed_range=speed_range, ground=ground)
    look = KioskLook(view, parts, handles)
    look.show()
    return look


def block_names(reader):
    from paraview import servermanager
    reader.UpdatePipelineInformation()
    reader.UpdatePipeline(reader.TimestepValues[0] if reader.TimestepValues else 0.0)
    data = servermanager.Fetch(reader)
    names = set()
    for i in range(data.GetNumberOfBlocks()):
        names.add(data.GetMetaData(i).Get(data.NAME()))
    return names


def camera_bounds(reader, block):
    """The Core's and the Funnel's bounds, united over the first, middle and last frames."""
    times = list(reader.TimestepValues) or [0.0]
    picks = sorted({times[0], times[len(times) // 2], times[-1]})
    parts = [p for p in (block("Core"), block("Funnel")) if p is not None]
    box = [1e300, -1e300, 1e300, -1e300, 1e300, -1e300]
    for t in picks:
        for p in parts:
            p.UpdatePipeline(t)
            b = p.GetDataInformation().GetBounds()
            if b[0] <= b[1]:
                for i in range(3):
                    box[2 * i] = min(box[2 * i], b[2 * i])
                    box[2 * i + 1] = max(box[2 * i + 1], b[2 * i + 1])
    if box[0] > box[1]:
        box = [-500.0, 500.0, -500.0, 500.0, 0.0, 1000.0]
    box[4] = min(box[4], 0.0)
    return box


# ---------------------------------------------------------------------------------------------
# play
# ---------------------------------------------------------------------------------------------
class Log:
    def __init__(self, path):
        self.f = open(path, "a", buffering=1, encoding="utf-8") if path else None

    def write(self, event, **fields):
        """One line, a JSON object: the event, the player's pid, the wall clock, the fields."""
        if self.f is None:
            return
        line = {"event": event, "pid": os.getpid(), "wall": round(time.time(), 6)}
        line.update((k, round(v, 6) if isinstance(v, float) else v) for k, v in fields.items())
        self.f.write(json.dumps(line) + "\n")


def resident_mb():
    """The player's resident memory (MB; 0 where /proc is missing): logged at each scene, to
    see a leak over days."""
    try:
        with open("/proc/self/statm") as f:
            return round(int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6, 1)
    except (OSError, ValueError, IndexError):
        return 0


def caption_index(captions, t):
    """The caption shown at scene time t: the last one whose time is <= t (the first before
    the first one's time)."""
    index = 0
    for i, (at, _) in enumerate(captions):
        if at <= t + 1e-9:
            index = i
    return index


def schedule(times, speed):
    """The due time of each frame, in seconds after the scene's first frame was presented."""
    return [(t - times[0]) / speed for t in times]


def next_frame(k, due, now):
    """After frame k was presented, the frame to show next at time `now` (seconds after the
    scene's start): k + 1, or a later one when the frames after k + 1 are already due too
    (those late frames are skipped); len(due) when the scene is over."""
    j = k + 1
    while j + 1 < len(due) and due[j + 1] <= now:
        j += 1
    return j


class Window:
    """The render view and its window: full screen or a given size, the cursor hidden, an
    interactor without an interactor style (keys and mouse do nothing) whose events are
    drained."""

    def __init__(self, size):
        from paraview.simple import CreateView
        from vtkmodules.vtkRenderingCore import vtkRenderWindowInteractor
        self.view = CreateView("RenderView")
        window = self.view.GetRenderWindow()
        window.SetWindowName("TwisterForge")
        if size == "full":
            self.view.ViewSize = list(window.GetScreenSize())
            window.SetFullScreen(1)
        else:
            self.view.ViewSize = list(size)
        self.interactor = vtkRenderWindowInteractor()
        self.interactor.SetInteractorStyle(None)
        self.interactor.SetRenderWindow(window)
        self.interactor.Initialize()
        self.interactor.EnableRenderOff()  # only the player renders
        self.timer = None
        self.window = window
        # ParaView resets the camera at a view's first render: render once, empty, so that
        # the look's camera is kept.
        self.present()

    def present(self):
        from paraview.simple import Render
        Render(self.view)
        self.window.HideCursor()
        heartbeat()

    def pump(self):
        """Handles the window's pending events (none of them does anything visible) and
        returns at once. VTK 9.2's ProcessEvents, when no event is pending, waits in select()
        for as long as its oldest timer has been running (a second at most, and a whole second
        with no timer): a timer created just before the call (observed by nothing, never due)
        makes that wait a few microseconds."""
        if self.timer is not None:
            self.interactor.DestroyTimer(self.timer)
        self.timer = self.interactor.CreateRepeatingTimer(60000)
        self.interactor.ProcessEvents()

    def wait_until(self, deadline):
        """Sleeps until time.monotonic() reaches deadline, draining the window's events
        every 50 ms at most."""
        while time.monotonic() < deadline:
            self.pump()
            heartbeat()
            now = time.monotonic()
            if now < deadline:
                time.sleep(min(0.05, deadline - now))


HEARTBEAT = {"path": None, "last": 0.0}


def heartbeat():
    """Touches DIR/kiosk-heartbeat (once a second at most): the player is alive. museum.sh
    kills a player whose heartbeat stopped (a hang is no exit)."""
    now = time.monotonic()
    if HEARTBEAT["path"] and now - HEARTBEAT["last"] >= 1.0:
        HEARTBEAT["last"] = now
        with open(HEARTBEAT["path"], "a"):
            os.utime(HEARTBEAT["path"])


def play_entry(window, entry, number, passes, args, log, looks):
    """Plays one entry of the playlist once. looks: {entry: (reader, look)}, the entries'
    pipelines, made at an entry's first play and kept (hidden) for the next passes."""
    from paraview.simple import GetTimeKeeper, PVDReader
    times = entry["times"]
    captions = entry["captions"]
    keeper = GetTimeKeeper()
    shown_caption = caption_index(captions, times[0])
    if number in looks:
        reader, look = looks[number]
        look.set_caption(wrap(captions[shown_caption][1]))
        look.show()
    else:
        reader = PVDReader(FileName=entry["pvd"])
        reader.UpdatePipelineInformation()
        heartbeat()
        look = apply_look(reader, window.view, entry["title"], captions[shown_caption][1],
                          blocks=entry.get("blocks"), bounds=entry.get("bounds"),
                          wind=entry.get("wind"), ground=entry.get("ground", "land"),
                          speed_range=entry.get("speed_range"))
        looks[number] = (reader, look)
        heartbeat()
    due = schedule(times, args.speed)
    name = os.path.splitext(os.path.basename(entry["scene"]))[0]
    log.write("scene", entry=number, scene=name, title=entry["title"], frames=len(times),
              caption=entry["captions"][0][1], rss_mb=resident_mb(), **{"pass": passes})
    k = -1
    start = None
    dropped = 0
    while True:
        now = 0.0 if start is None else time.monotonic() - start
        j = 0 if start is None else next_frame(k, due, now)
        if j >= len(times):
            break
        dropped += max(j - k - 1, 0)
        # Before its due time: the frame read and everything but the drawing done (the
        # window keeps showing the previous frame: nothing renders but present()).
        c = caption_index(captions, times[j])
        if c != shown_caption:
            look.set_caption(wrap(captions[c][1]))
            shown_caption = c
        keeper.Time = times[j]
        window.view.Update()
        if start is not None:
            window.wait_until(start + due[j])
        window.present()
        presented = time.monotonic()
        if start is None:
            start = presented
        log.write("frame", entry=number, scene=name, k=j, n=len(times), t=float(times[j]),
                  due=float(due[j]), shown=presented - start, caption=c, dropped=dropped,
                  camera=[round(x, 3) for x in window.view.CameraPosition],
                  **{"pass": passes})
        window.pump()
        k = j
    window.wait_until(time.monotonic() + args.hold)
    look.hide()


def read_state(cache, count):
    try:
        with open(os.path.join(cache, STATE)) as f:
            entry = int(json.load(f)["entry"])
        return entry if 0 <= entry < count else 0
    except (OSError, ValueError, KeyError, TypeError):
        return 0


def write_state(cache, entry):
    path = os.path.join(cache, STATE)
    with open(path + ".tmp", "w") as f:
        json.dump({"entry": entry}, f)
    os.replace(path + ".tmp", path)


def play(args):
    manifest = os.path.join(args.cache, MANIFEST)
    try:
        with open(manifest, encoding="utf-8") as f:
            entries = json.load(f)["entries"]
    except (OSError, ValueError, KeyError) as e:
        fail("no prepared playlist in %s (%s): run scripts/museum.sh" % (args.cache, e))
    if not entries:
        fail("the prepared playlist %s is empty" % manifest)
    log = Log(args.log)
    HEARTBEAT["path"] = os.path.join(args.cache, "kiosk-heartbeat")
    # SIGTERM (museum.sh stopping the kiosk): end at once and quietly (ParaView's own handler
    # prints a stack trace); set again once ParaView is loaded, in case it installed its own.
    def on_term(number, frame):
        os._exit(0)
    signal.signal(signal.SIGTERM, on_term)
    first = read_state(args.cache, len(entries))
    log.write("start", entries=len(entries), resume=first)
    if not os.path.isfile(args.plugin):
        fail("no TwisterForge plug-in at %s (the one look is in it): build it, or --plugin"
             % args.plugin)
    from paraview import simple
    simple.LoadPlugin(args.plugin, remote=False, ns=globals())
    window = Window(args.size)
    signal.signal(signal.SIGTERM, on_term)
    log.write("window", size=list(window.window.GetSize()),
              screen=list(window.window.GetScreenSize()))
    passes = 0
    looks = {}
    while args.loops == 0 or passes < args.loops:
        for number in range(first, len(entries)):
            write_state(args.cache, number)
            play_entry(window, entries[number], number, passes, args, log, looks)
        first = 0
        passes += 1
    write_state(args.cache, 0)


def parse_size(text):
    if text == "full":
        return "full"
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        w = h = 0
    if w < 64 or h < 64:
        raise argparse.ArgumentTypeError("full or WxH (at least 64x64), got %r" % text)
    return [w, h]


def main(argv):
    parser = argparse.ArgumentParser(description="The TwisterForge museum kiosk's player.")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("prepare", help="compute the playlist's scenes into the cache")
    p.add_argument("--playlist", required=True)
    p.add_argument("--cache", required=True)
    p.add_argument("--cli", required=True, help="the twisterforge program")
    p.add_argument("--quiet", action="store_true", help="no progress of twisterforge run")
    q = sub.add_parser("play", help="play the prepared playlist (pvpython)")
    q.add_argument("--cache", required=True)
    q.add_argument("--size", type=parse_size, default="full", help="full (default) or WxH")
    q.add_argument("--log", help="append a line per presented frame to this file")
    q.add_argument("--hold", type=float, default=1.5,
                   help="seconds the last frame of a scene stays (default 1.5)")
    q.add_argument("--speed", type=float, default=1.0,
                   help="playback speed, 1 = real time (default)")
    q.add_argument("--loops", type=int, default=0, help="passes to play (default 0: forever)")
    q.add_argument("--plugin", default=os.environ.get("TWISTERFORGE_PLUGIN") or PLUGIN,
                   help="the TwisterForge plug-in, for its look (default: $TWISTERFORGE_PLUGIN "
                        "or the build's)")
    args = parser.parse_args(argv)
    if args.command == "prepare":
        prepare(args)
    else:
        if not (args.speed > 0.0 and args.speed <= 100.0):
            parser.error("--speed must be in (0, 100]")
        if not (args.hold >= 0.0 and args.hold <= 3600.0):
            parser.error("--hold must be in [0, 3600] s")
        if args.loops < 0:
            parser.error("--loops must be >= 0")
        play(args)


if __name__ == "__main__":
    main(sys.argv[1:])
