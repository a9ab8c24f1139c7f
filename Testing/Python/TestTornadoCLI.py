"""Tests of the twisterforge command line, run by pvpython (ParaView opens what it writes).

  TestTornadoCLI.py run                 default.json --frames 5 --quiet: exactly
                                        core_0000..0004.vtp + tornado.pvd (and the frames of
                                        the other outputs, particles_/funnel_NNNN.vtp, when
                                        the build writes them), no staging folder, nothing on
                                        stdout/stderr; the .pvd lists exactly those files (and
                                        terrain.vtp at every step), each as the part numbered
                                        and named as the Tornado source's output port, and
                                        opens as one time series of 5 steps whose blocks carry
                                        those names and whose Core field data Time matches
  TestTornadoCLI.py help CASE           --help of the program, of run and of bench (and -h):
                                        exit 0, the usage and every flag on stdout
  TestTornadoCLI.py flag_forms          --out DIR --frames N ... and --out=DIR --frames=N ...
                                        write the same files, byte for byte
  TestTornadoCLI.py bad_scene CASE      Testing/Data/scenes/bad_CASE.json (or a missing file):
                                        exit 1, "twisterforge: error:" naming the key on
                                        stderr, and no frames in the output folder
  TestTornadoCLI.py usage CASE          a usage error: exit 2, the message naming the flag
                                        (and its allowed range for a bad value), the usage text
                                        of the (sub)command, nothing written
  TestTornadoCLI.py output CASE         the output folder (Documentation/reliability.md): a run
                                        is refused where another run's output lies, unless
                                        --overwrite; --overwrite removes the old run's extra
                                        files only once the new run succeeded; an interrupted or
                                        killed run leaves the folder as it was
  TestTornadoCLI.py density             run --density: a density_NNNN.vti a frame, listed in
                                        tornado.pvd as part 8 "Density"; each grid's integral
                                        (the sum of its points' values times the voxel volume)
                                        of each kind is, within 1 %, the number of particles of
                                        that kind in the frame's particles_NNNN.vtp (counted by
                                        their Kind array, an independent count: the splat
                                        conserves particles, theory.md §4.5)
  TestTornadoCLI.py soak                500 frames at the particle cap: the program's RSS
                                        after the warm-up grows by less than SOAK_BOUND_MIB
  TestTornadoCLI.py sea                 Data/scenes/waterspout_sea.json --frames 3: a ground
                                        that moves is written a frame, terrain_0000..0002.vtp
                                        (no terrain.vtp), each listed at its time as the
                                        Terrain part, the water's heights differing between them
  TestTornadoCLI.py series              the default scene on Data/terrains/rising_mound.vti.series
                                        (a terrain series, theory.md §5.11) --frames 3: one
                                        terrain_NNNN.vtp a frame, each the frames' linear
                                        interpolation in time at its vertices (read from the
                                        .vti frames independently), the core's base on it
  TestTornadoCLI.py bench               `twisterforge bench` runs and prints its one line;
                                        with and without the persistent hints, on a static
                                        and on a moving core, the final positions are the
                                        same bits (--out), and the moving core moves them
"""
import hashlib
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ElementTree

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import tftest  # noqa: E402
from tftest import check, close  # noqa: E402


# The Tornado source's output ports (Plugin/TwisterForge.xml) of the files the command line
# writes: tornado.pvd's part and name of each.
PORTS = {"core": (0, "Core"), "particles": (1, "Particles"), "funnel": (2, "Funnel"),
         "terrain": (5, "Terrain"), "debris": (6, "Debris"), "solids": (7, "Solids"),
         "density": (8, "Density")}


def fresh_folder(name):
    path = os.path.join(tftest.OUTPUT_DIR, name)
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    return path


def twisterforge(*args):
    command = [tftest.CLI] + list(args)
    print("$ " + " ".join(command), flush=True)
    result = subprocess.run(command, capture_output=True, text=True, timeout=240)
    if result.stdout:
        print("stdout: " + result.stdout.rstrip())
    if result.stderr:
        print("stderr: " + result.stderr.rstrip())
    print("exit code %d" % result.returncode, flush=True)
    return result


def listing(folder):
    return sorted(os.listdir(folder)) if os.path.isdir(folder) else []


def test_run():
    out = fresh_folder("run")
    frames = 5
    result = twisterforge("run", tftest.DEFAULT_SCENE, "--out", out, "--frames", str(frames),
                          "--quiet")
    check(result.returncode == 0, "run: exit code %d" % result.returncode)
    check(result.stdout == "" and result.stderr == "",
          "run --quiet printed something:\n%s%s" % (result.stdout, result.stderr))
    # Exactly: core_NNNN.vtp for every frame and tornado.pvd; besides them only the per-frame
    # files of the other outputs (particles_NNNN.vtp, funnel_NNNN.vtp), each for every frame.
    found = listing(out)
    hidden = [f for f in found if f.startswith(".")]
    check(not hidden, "run: staging left behind: %r" % hidden)
    check("tornado.pvd" in found, "run: no tornado.pvd")
    frame_files = {}
    for name in found:
        m = re.fullmatch(r"([a-z]+)_(\d{4})\.vtp", name)
        if m:
            frame_files.setdefault(m.group(1), set()).add(int(m.group(2)))
        else:
            check(name in ("tornado.pvd", "terrain.vtp"),
                  "run: unexpected file %r in the output folder" % name)
    check("terrain.vtp" in found, "run: no terrain.vtp (the ground, written once)")
    check(frame_files.get("core") == set(range(frames)),
          "run: core frames %r, expected core_0000..%04d.vtp" %
          (sorted(frame_files.get("core", [])), frames - 1))
    for output, numbers in frame_files.items():
        check(output in ("core", "particles", "funnel"), "run: unknown output %s_NNNN.vtp" % output)
        check(numbers == set(range(frames)), "run: %s frames %r, expected 0..%d"
              % (output, sorted(numbers), frames - 1))
    print("run: wrote %s + tornado.pvd" % ", ".join(
        "%d %s_NNNN.vtp" % (len(n), o) for o, n in sorted(frame_files.items())), flush=True)

    # The collection lists every file (terrain.vtp at every time step), each as the part
    # numbered and named as the Tornado source's output port.
    root = ElementTree.parse(os.path.join(out, "tornado.pvd")).getroot()
    listed = [(d.get("timestep"), d.get("part"), d.get("name"), d.get("file"))
              for d in root.iter("DataSet")]
    check(sorted(set(f for _, _, _, f in listed)) ==
          sorted(f for f in found if f.endswith(".vtp")),
          "run: tornado.pvd does not list exactly the written files")
    for _, part, name, f in listed:
        prefix = f.split("_")[0] if f != "terrain.vtp" else "terrain"
        expected = PORTS.get(prefix)
        check(expected is not None and (part, name) == (str(expected[0]), expected[1]),
              "run: %s is listed as part %r named %r, expected the source's port %r"
              % (f, part, name, expected))
    timesteps = sorted(set(t for t, _, _, _ in listed))
    check(all(sum(1 for t2, _, _, f in listed if t2 == t and f == "terrain.vtp") == 1
              for t in timesteps), "run: terrain.vtp is not listed once at every time step")
    cores = [(float(t), f) for t, _, _, f in listed if f.startswith("core_")]

    scene = tftest.load_scene(tftest.DEFAULT_SCENE)
    interval = scene["time"]["frame_interval"]
    segments = scene["core"]["segments"]

    from paraview.simple import OpenDataFile, Delete
    from paraview import servermanager
    reader = OpenDataFile(os.path.join(out, "tornado.pvd"))
    if not check(reader is not None, "tornado.pvd does not open in ParaView"):
        return
    check(reader.GetXMLName() == "PVDReader",
          "tornado.pvd opens with %s, not the PVD reader" % reader.GetXMLName())
    steps = list(reader.TimestepValues)
    check(len(steps) == frames, "tornado.pvd: %d time steps, expected %d" % (len(steps), frames))
    check(all(close(v, k * interval, 1e-12) for k, v in enumerate(steps)),
          "tornado.pvd: time steps %r are not k x frame_interval" % steps)
    cores.sort()
    check([f for _, f in cores] == ["core_%04d.vtp" % k for k in range(frames)] and
          all(close(t, k * interval, 1e-12) for k, (t, _) in enumerate(cores)),
          "tornado.pvd: core_NNNN.vtp are not listed at t = NNNN x frame_interval")
    # ParaView's PVD reader names the blocks by the `name` attribute, in the parts' order.
    reader.UpdatePipeline(steps[0])
    data = servermanager.Fetch(reader)
    blocks = []
    if check(data is not None and data.IsA("vtkMultiBlockDataSet"),
             "tornado.pvd: not a multiblock in ParaView: %r" % data):
        for i in range(data.GetNumberOfBlocks()):
            meta = data.GetMetaData(i) if data.HasMetaData(i) else None
            blocks.append(meta.Get(data.NAME()) if meta is not None and meta.Has(data.NAME())
                          else None)
    expected = [name for prefix, (_, name) in sorted(PORTS.items(), key=lambda kv: kv[1][0])
                if prefix in frame_files or prefix == "terrain"]
    check(blocks == expected, "tornado.pvd: ParaView's blocks are %r, expected %r"
          % (blocks, expected))
    previous = None
    for k, time in enumerate(steps):
        reader.UpdatePipeline(time)
        # One part: the core's polydata; several (core, particles, funnel): a multiblock.
        data = tftest.core_block(servermanager.Fetch(reader))
        label = "tornado.pvd step %d" % k
        if not check(data is not None, "%s: no Core polydata in the data set" % label):
            continue
        t = tftest.field_value(data, "Time")
        check(t is not None and close(t, time, 1e-9),
              "%s: field data Time = %r, the collection says %r" % (label, t, time))
        check(tftest.field_value(data, "Circulation") == scene["core"]["circulation"],
              "%s: Circulation %r" % (label, tftest.field_value(data, "Circulation")))
        for name, components in tftest.CORE_POINT_ARRAYS.items():
            array = data.GetPointData().GetArray(name)
            check(array is not None and array.GetNumberOfComponents() == components,
                  "%s: point array %s missing or with the wrong components" % (label, name))
        p = tftest.points_of(data)
        if k == 0:
            check(len(p) == segments + 1, "%s: %d points, expected %d" % (label, len(p), segments + 1))
        if previous is not None and len(p) == len(previous):
            check(abs(p - previous).max() > 0.0, "%s: the core did not move" % label)
        previous = p
    Delete(reader)


def test_bad_scene(case):
    needles = {
        "unknown_key": ["core.vorticity_boost"],
        "wrong_type": ["core.segments", "integer"],
        "out_of_range": ["core.core_radius_fraction", "(0, 0.05]"],
        "one_point": ["core.points", "at least 2"],
        "coincident": ["core.points[2]", "core.points[1]"],
        "truncated": ["bad_truncated.json", "JSON"],
        "missing_file": ["no_such_scene.json"],
        # One case per class of bad input (Documentation/reliability.md)
        "nan": ["bad_nan.json", "not valid JSON", "\"core.circulation\""],
        "inf": ["bad_inf.json", "number overflow", "\"time.dt\""],
        "radius": ["\"funnel.keyframes[0].profile[1].r\" = 0", "(0, inf)"],
        "circulation": ["\"core.circulation\" = 0", "[-1e8, 1e8], not 0"],
        "dt": ["\"time.dt\" = -0.001", "(0, 1]"],
        "profile_z": ["\"funnel.keyframes[0].profile[2].z\" = 400", "strictly increasing"],
        "keyframe_order": ["\"funnel.keyframes[2].time\" = 2", "strictly increasing"],
        "huge_particles": ["\"particles.max\" = 100000000", "memory cap of 8 GiB",
                           "allowed range [0, 48806446]"],
        "unstable_dt": ["bad_unstable_dt.json", "\"time.dt\" = 0.004", "too large for the core's stability",
                        "allowed range (0, 0.00128] s", "RK4 needs w dt <= 4"],
        "blowup": ["core: the filament blew up at t = "],
        "empty": ["bad_empty.json", "cannot be read"],
        "empty_points": ["\"core.points\" has 0 points, needs at least 2"],
        "folder": ["cannot be read"],
        "fifo": ["not a regular file"],
        # Bad terrains (Testing/Data/terrains, scripts/make_terrains.py)
        "terrain_nan": ["terrain.file", "nan_elevation.vti", "elevation at grid sample (2, 2)",
                        "must be finite"],
        "terrain_1xn": ["terrain.file", "1 x 5 grid", "at least 2 x 2"],
        "terrain_no_points": ["terrain.file", "no_points.vtp", "no points"],
        "terrain_missing_array": ["terrain.file", "no elevation array \"elevation\"",
                                  "terrain.array", "\"height\""],
        "terrain_below": ["core.points", "starts below the terrain", "40 m under"],
        "terrain_missing_file": ["terrain.file", "no_such_dem.vti", "cannot open"],
    }[case]
    if case == "missing_file":
        scene = os.path.join(tftest.BAD_SCENES, "no_such_scene.json")
    elif case == "folder":
        scene = fresh_folder("scene_is_a_folder")
        os.makedirs(scene)
    elif case == "fifo":
        # Opening a FIFO for reading blocks until a writer comes: the CLI must not hang on it.
        scene = fresh_folder("scene_fifo") + ".json"
        if os.path.exists(scene):
            os.remove(scene)
        os.mkfifo(scene)
    else:
        scene = os.path.join(tftest.BAD_SCENES, "bad_%s.json" % case)
        check(os.path.isfile(scene), "test data missing: " + scene)
    # An output folder that already exists (and is empty) must stay empty; one that does
    # not exist must hold no frames either.
    for existing in (True, False):
        out = fresh_folder("bad_%s_%s" % (case, "existing" if existing else "new"))
        if existing:
            os.makedirs(out)
        result = twisterforge("run", scene, "--out", out, "--frames", "3", "--quiet")
        check(result.returncode == 1, "%s: exit code %d, expected 1" % (case, result.returncode))
        check("twisterforge: error:" in result.stderr,
              "%s: no \"twisterforge: error:\" on stderr" % case)
        for needle in needles:
            check(needle in result.stderr, "%s: stderr does not name %r" % (case, needle))
        left = listing(out)
        check(not left, "%s: the output folder holds %r after the error" % (case, left))


def test_usage(case):
    """A usage error of `run` or `bench`: exit 2, the message (a bad flag named; a bad value
    with the flag, its allowed range and the value), an empty line, the (sub)command's usage
    text, nothing on stdout and nothing written."""
    scene = tftest.DEFAULT_SCENE
    out = fresh_folder("usage_" + case)
    run = "twisterforge run: "
    bench = "twisterforge bench: "
    args, message = {
        "no_out": (["run", scene], run + "--out is required"),
        "no_scene": (["run", "--out", out], run + "SCENE.json is required"),
        "two_scenes": (["run", scene, scene + ".copy", "--out", out],
                       run + "The following argument was not expected: " + scene + ".copy"),
        "frames_zero": (["run", scene, "--out", out, "--frames", "0"],
                        run + '--frames must be an integer in [1, 1000000], got "0"'),
        "frames_negative": (["run", scene, "--out=" + out, "--frames=-3"],
                            run + '--frames must be an integer in [1, 1000000], got "-3"'),
        "frames_not_a_number": (["run", scene, "--out", out, "--frames", "five"],
                                run + '--frames must be an integer in [1, 1000000], got "five"'),
        "threads_not_a_number": (["run", scene, "--out", out, "--threads=abc"],
                                 run + '--threads must be an integer in [1, 1024], got "abc"'),
        "threads_too_many": (["run", scene, "--out", out, "--threads", "5000"],
                             run + '--threads must be an integer in [1, 1024], got "5000"'),
        "device": (["run", scene, "--out", out, "--device=tpu"],
                   run + '--device must be auto, cpu or gpu, got "tpu"'),
        "unknown_option": (["run", scene, "--out", out, "--colour=red"],
                           run + "The following argument was not expected: --colour=red"),
        "unknown_command": (["simulate", scene, "--out", out],
                            'twisterforge: unknown command "simulate" (the commands: run, bench)'),
        "unknown_program_option": (["--colour", "run"],
                                   'twisterforge: unknown option "--colour" (the commands: run, '
                                   'bench)'),
        "no_command": ([], "twisterforge: A subcommand is required"),
        "missing_value": (["run", scene, "--out"], run + "--out: 1 required DIR missing"),
        "bench_particles_zero": (["bench", "--particles", "0"],
                                 bench + '--particles must be an integer in [1, 200000000], '
                                 'got "0"'),
        "bench_dt_negative": (["bench", "--dt=-1"],
                              bench + '--dt must be a finite number > 0, got "-1"'),
        "bench_tolerance_nan": (["bench", "--tolerance", "nan"],
                                bench + '--tolerance must be a finite number >= 0, got "nan"'),
        "bench_exact_and_tolerance": (["bench", "--exact", "--tolerance", "1e-3"],
                                      bench + "--tolerance excludes --exact"),
        "bench_missing_value": (["bench", "--steps"], bench + "--steps: 1 required K missing"),
        "bench_unknown_option": (["bench", "--colour"],
                                 bench + "The following argument was not expected: --colour"),
        "bench_swirl": (["bench", "--swirl", "fast"],
                        bench + '--swirl must be local, biot_savart or scene, got "fast"'),
    }[case]
    result = twisterforge(*args)
    check(result.returncode == 2, "%s: exit code %d, expected 2" % (case, result.returncode))
    lines = result.stderr.splitlines()
    check(lines[:2] == [message, ""], "%s: stderr begins %r, expected %r" % (case, lines[:2], message))
    usage = {"run": "usage: twisterforge run SCENE.json --out DIR",
             "bench": "usage: twisterforge bench [--particles N]"}.get(
                 args[0] if args else "", "usage: twisterforge run SCENE.json --out DIR [options]")
    check(len(lines) > 2 and lines[2].startswith(usage),
          "%s: the usage text %r does not follow the message: %r" % (case, usage, lines[2:3]))
    check(result.stdout == "", "%s: printed on stdout: %r" % (case, result.stdout))
    check(not listing(out), "%s: a usage error wrote %r" % (case, listing(out)))


# Every flag of each (sub)command, as its --help must list it.
RUN_FLAGS = ["--out", "--frames", "--threads", "--device", "--density", "--overwrite", "--quiet", "--help"]
BENCH_FLAGS = ["--particles", "--segments", "--steps", "--warmup", "--swirl", "--tolerance",
               "--exact", "--device", "--threads", "--scene", "--seeds", "--dt", "--out",
               "--compare-host", "--no-accel", "--no-hints", "--moving-core", "--trajectory",
               "--every", "--frames", "--error-particles", "--error-time", "--help"]


def test_help(case):
    """--help (or -h) of the program or a subcommand: exit 0, its usage and every flag on
    stdout, nothing on stderr, and nothing run (a run's --help writes no folder)."""
    out = fresh_folder("help_" + case)
    args, usage, flags = {
        "program": (["--help"], "usage: twisterforge run SCENE.json --out DIR [options]",
                    ["run", "bench", "--version", "--help"]),
        "program_short": (["-h"], "usage: twisterforge run SCENE.json --out DIR [options]",
                          ["run", "bench"]),
        "run": (["run", "--help"], "usage: twisterforge run SCENE.json --out DIR", RUN_FLAGS),
        "run_after_flags": (["run", tftest.DEFAULT_SCENE, "--out", out, "--help"],
                            "usage: twisterforge run SCENE.json --out DIR", RUN_FLAGS),
        "bench": (["bench", "--help"], "usage: twisterforge bench [--particles N]", BENCH_FLAGS),
        "bench_short": (["bench", "-h"], "usage: twisterforge bench [--particles N]", BENCH_FLAGS),
    }[case]
    result = twisterforge(*args)
    check(result.returncode == 0, "%s: exit code %d, expected 0" % (case, result.returncode))
    check(result.stderr == "", "%s: printed on stderr: %r" % (case, result.stderr))
    check(result.stdout.startswith(usage), "%s: stdout does not begin with %r: %r"
          % (case, usage, result.stdout[:80]))
    listed = set(re.findall(r"(?m)^\s+(-h,)?(--[a-z-]+|run|bench)\b", result.stdout))
    listed = set(name for _, name in listed)
    missing = [f for f in flags if f not in listed]
    check(not missing, "%s: --help does not list %r" % (case, missing))
    if case.startswith("bench"):
        check("tf::defaultScene()" in result.stdout,
              "%s: the help does not say that the default scene is tf::defaultScene()" % case)
    check(not os.path.exists(out), "%s: --help wrote %r" % (case, listing(out)))


def test_flag_forms():
    """`--flag VALUE` and `--flag=VALUE` are the same flag: the same files, byte for byte."""
    scene = tftest.DEFAULT_SCENE
    spaced = fresh_folder("flag_forms_spaced")
    joined = fresh_folder("flag_forms_joined")
    a = twisterforge("run", scene, "--out", spaced, "--frames", "3", "--threads", "2",
                     "--device", "cpu", "--quiet")
    b = twisterforge("run", scene, "--out=" + joined, "--frames=3", "--threads=2",
                     "--device=cpu", "--quiet")
    check(a.returncode == 0 and b.returncode == 0,
          "flag_forms: exit codes %d, %d" % (a.returncode, b.returncode))
    first, second = snapshot(spaced), snapshot(joined)
    check(len(first) > 0 and "tornado.pvd" in first and "core_0002.vtp" in first and
          "core_0003.vtp" not in first,
          "flag_forms: --out DIR --frames 3 wrote %r" % sorted(first))
    check(first == second, "flag_forms: --out DIR and --out=DIR wrote different files: %r vs %r"
          % (sorted(first), sorted(second)))
    # A flag given twice: the last one counts (as before CLI11).
    twice = fresh_folder("flag_forms_twice")
    c = twisterforge("run", scene, "--out", twice, "--frames", "9", "--frames=3", "--threads",
                     "2", "--device", "cpu", "--quiet")
    check(c.returncode == 0 and snapshot(twice) == first,
          "flag_forms: --frames 9 --frames=3 did not write the run of --frames 3")


def snapshot(folder):
    """{name: sha1 of the content} of every file in folder (hidden ones included)."""
    result = {}
    for name in listing(folder):
        path = os.path.join(folder, name)
        if os.path.isfile(path):
            with open(path, "rb") as f:
                result[name] = hashlib.sha1(f.read()).hexdigest()
        else:
            result[name] = "<folder>"
    return result


def frames_of(folder):
    return sorted(n for n in listing(folder) if re.fullmatch(r"[a-z]+_\d{4}\.vtp", n))


def pvd_files(folder):
    """The files tornado.pvd lists, each once (terrain.vtp is listed at every time step)."""
    root = ElementTree.parse(os.path.join(folder, "tornado.pvd")).getroot()
    return sorted(set(d.get("file") for d in root.iter("DataSet")))


def staging_folders(folder):
    return [n for n in listing(folder) if n.startswith(".twisterforge-partial-")]


def fast_scene(frames, name="fast.json", **particles):
    """The default scene with 1 substep a frame (short runs with many frames)."""
    scene = tftest.load_scene(tftest.DEFAULT_SCENE)
    scene["time"] = {"dt": 0.001, "frame_interval": 0.001, "frames": frames}
    scene["core"]["segments"] = 32
    scene["funnel"]["swirl"] = "local"
    scene["particles"].update(particles)
    path = os.path.join(tftest.OUTPUT_DIR, name)
    os.makedirs(tftest.OUTPUT_DIR, exist_ok=True)
    with open(path, "w") as f:
        json.dump(scene, f)
    return path


def test_output(case):
    scene = tftest.DEFAULT_SCENE
    if case == "refuse":
        # A second run into a folder holding a run is refused and changes nothing.
        out = fresh_folder("refuse")
        check(twisterforge("run", scene, "--out", out, "--frames", "3", "--quiet").returncode == 0,
              "refuse: the first run failed")
        with open(os.path.join(out, "notes.txt"), "w") as f:
            f.write("the user's own file\n")
        before = snapshot(out)
        result = twisterforge("run", scene, "--out", out, "--frames", "2", "--quiet")
        check(result.returncode == 1, "refuse: exit code %d, expected 1" % result.returncode)
        for needle in ("--out", "holds another run's output", "tornado.pvd", "--overwrite"):
            check(needle in result.stderr, "refuse: stderr does not name %r" % needle)
        check(snapshot(out) == before, "refuse: the folder changed")
        # Frames without a collection (a run of another tool, or a hand copy) count as well.
        only = fresh_folder("refuse_frames_only")
        os.makedirs(only)
        with open(os.path.join(only, "core_0007.vtp"), "w") as f:
            f.write("not ours")
        result = twisterforge("run", scene, "--out", only, "--frames", "2", "--quiet")
        check(result.returncode == 1 and "1 *_NNNN.vtp file" in result.stderr,
              "refuse: a folder with only core_0007.vtp was not refused:\n" + result.stderr)
        check(listing(only) == ["core_0007.vtp"], "refuse: %r" % listing(only))
        # Files that are not a run's output do not stop a run (and are kept).
        other = fresh_folder("refuse_unrelated")
        os.makedirs(other)
        for name in ("notes.txt", "core.vtp", "render_0001.png", "Core_0001.vtp"):
            with open(os.path.join(other, name), "w") as f:
                f.write("x")
        result = twisterforge("run", scene, "--out", other, "--frames", "2", "--quiet")
        check(result.returncode == 0, "refuse: unrelated files stopped the run:\n" + result.stderr)
        for name in ("notes.txt", "core.vtp", "render_0001.png", "Core_0001.vtp"):
            check(name in listing(other), "refuse: %s was removed" % name)
    elif case == "overwrite":
        out = fresh_folder("overwrite")
        check(twisterforge("run", scene, "--out", out, "--frames", "5", "--quiet").returncode == 0,
              "overwrite: the first run failed")
        with open(os.path.join(out, "notes.txt"), "w") as f:
            f.write("kept\n")
        first = snapshot(out)
        result = twisterforge("run", scene, "--out", out, "--frames", "3", "--quiet", "--overwrite")
        check(result.returncode == 0, "overwrite: exit code %d" % result.returncode)
        frames = frames_of(out)
        check(all(int(n[-8:-4]) < 3 for n in frames) and len(frames) == 9,
              "overwrite: frames left %r, expected the 3 frames x 3 outputs of the new run" % frames)
        check(pvd_files(out) == sorted(frames + ["terrain.vtp"]),
              "overwrite: tornado.pvd does not list exactly the frames and terrain.vtp")
        check("notes.txt" in listing(out), "overwrite: removed a file that is not a run's output")
        check(not staging_folders(out), "overwrite: staging left behind")
        changed = [n for n in frames if first.get(n) == snapshot(out).get(n)]
        # (frame 0 is the initial state, the same in both runs; later frames must be rewritten)
        print("overwrite: files with the same content as before: %r" % changed)
        # A failing run with --overwrite leaves the previous run as it was.
        before = snapshot(out)
        result = twisterforge("run", os.path.join(tftest.BAD_SCENES, "bad_blowup.json"), "--out",
                              out, "--quiet", "--overwrite")
        check(result.returncode == 1 and "blew up" in result.stderr,
              "overwrite: the blow-up scene did not fail:\n" + result.stderr)
        check(snapshot(out) == before, "overwrite: a failed run changed the previous run")
    elif case in ("interrupt", "kill"):
        # SIGTERM during the run: exit 128 + 15, the folder exactly as before, no staging.
        # SIGKILL: no chance to clean up, but what the folder shows is still the previous run,
        # complete; the next run removes the dead run's staging folder.
        out = fresh_folder(case)
        check(twisterforge("run", scene, "--out", out, "--frames", "2", "--quiet").returncode == 0,
              "%s: the first run failed" % case)
        before = snapshot(out)
        long_scene = fast_scene(20000, name=case + ".json")
        command = [tftest.CLI, "run", long_scene, "--out", out, "--overwrite", "--quiet"]
        print("$ " + " ".join(command), flush=True)
        process = subprocess.Popen(command, stderr=subprocess.PIPE, text=True)
        deadline = time.time() + 60
        staged = []
        while time.time() < deadline and process.poll() is None:
            stages = staging_folders(out)
            if stages:
                staged = listing(os.path.join(out, stages[0]))
                if len(staged) >= 30:
                    break
            time.sleep(0.02)
        check(len(staged) >= 30, "%s: the run wrote no frames into its staging folder" % case)
        process.send_signal(signal.SIGTERM if case == "interrupt" else signal.SIGKILL)
        _, err = process.communicate(timeout=60)
        print("exit code %d, stderr: %s" % (process.returncode, err.strip()), flush=True)
        visible = {n: h for n, h in snapshot(out).items() if not n.startswith(".")}
        check(visible == before, "%s: the folder's files changed: %r" % (case, sorted(visible)))
        if case == "interrupt":
            check(process.returncode == 128 + signal.SIGTERM,
                  "interrupt: exit code %d, expected %d" % (process.returncode, 128 + signal.SIGTERM))
            check("interrupted" in err, "interrupt: no message on stderr")
            check(not staging_folders(out), "interrupt: staging folder left behind")
        else:
            check(process.returncode == -signal.SIGKILL, "kill: exit code %d" % process.returncode)
            check(staging_folders(out), "kill: expected the dead run's staging folder")
            result = twisterforge("run", scene, "--out", out, "--frames", "2", "--quiet",
                                  "--overwrite")
            check(result.returncode == 0, "kill: the next run failed:\n" + result.stderr)
            check(not staging_folders(out), "kill: the dead run's staging folder is still there")
    else:
        print("unknown output case " + case)
        sys.exit(2)


SOAK_BOUND_MIB = 4.0


def read_xml(path, reader_class):
    reader = reader_class()
    reader.SetFileName(path)
    reader.Update()
    return reader.GetOutput()


def test_density():
    from vtkmodules.vtkIOXML import vtkXMLImageDataReader, vtkXMLPolyDataReader
    import numpy as np
    frames, resolution = 6, 48
    scene = tftest.derived_scene("cli_density.json", {"particles.density_resolution": resolution})
    out = fresh_folder("density")
    result = twisterforge("run", scene, "--out", out, "--frames", str(frames), "--density",
                          "--quiet")
    check(result.returncode == 0, "run --density: exit code %d" % result.returncode)
    names = ["density_%04d.vti" % k for k in range(frames)]
    found = listing(out)
    check(all(n in found for n in names), "run --density: density_NNNN.vti missing: %r" % found)
    root = ElementTree.parse(os.path.join(out, "tornado.pvd")).getroot()
    listed = {d.get("file"): (d.get("part"), d.get("name"), float(d.get("timestep")))
              for d in root.iter("DataSet")}
    interval = tftest.load_scene(scene)["time"]["frame_interval"]
    for k, name in enumerate(names):
        if name not in found:
            continue
        entry = listed.get(name)
        check(entry is not None and entry[:2] == ("8", "Density") and
              close(entry[2], k * interval, 1e-12),
              "tornado.pvd lists %s as %r, expected part 8 \"Density\" at t = %g"
              % (name, entry, k * interval))
        image = read_xml(os.path.join(out, name), vtkXMLImageDataReader)
        check(tuple(image.GetDimensions()) == (resolution,) * 3,
              "%s: dimensions %r, expected %d³" % (name, image.GetDimensions(), resolution))
        voxel = float(np.prod(image.GetSpacing()))
        particles = read_xml(os.path.join(out, "particles_%04d.vtp" % k), vtkXMLPolyDataReader)
        kind = tftest.array_of(particles.GetPointData(), "Kind")
        kind = np.zeros(0) if kind is None else kind
        for array, code in (("DustDensity", 0), ("CondensationDensity", 1)):
            values = tftest.array_of(image.GetPointData(), array)
            if not check(values is not None, "%s: no %s array" % (name, array)):
                continue
            integral = float(np.sum(values.astype(np.float64))) * voxel
            count = int(np.sum(kind == code))
            print("%s: %s integral %.2f, particles of kind %d: %d"
                  % (name, array, integral, code, count), flush=True)
            check(abs(integral - count) <= 0.01 * count + 1e-6,
                  "%s: the %s integral %.3f is not the %d particles of kind %d within 1 %%"
                  % (name, array, integral, count, code))
        if k == frames - 1:
            check(np.sum(kind == 1) > 1000 and np.sum(kind == 0) > 100,
                  "the last frame has particles of both kinds to splat (%d dust, %d "
                  "condensation)" % (np.sum(kind == 0), np.sum(kind == 1)))


def rss_kib(pid):
    try:
        with open("/proc/%d/status" % pid) as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def test_soak():
    """500 frames (1 substep each) at the particle cap, every frame written (1500 files): the
    RSS of the program is sampled every 20 ms; after the first 30 % of the run it must grow by
    less than SOAK_BOUND_MIB (the collection's list of frames grows by design, ~100 bytes a
    file). The engine's soak (Testing/Cxx/TestSoak.cpp) runs 4000 frames."""
    frames = 500
    scene = fast_scene(frames, name="soak.json", per_step=20, max=500)
    out = fresh_folder("soak")
    command = [tftest.CLI, "run", scene, "--out", out, "--quiet"]
    print("$ " + " ".join(command), flush=True)
    start = time.time()
    process = subprocess.Popen(command, stderr=subprocess.PIPE, text=True)
    samples = []
    while process.poll() is None:
        kib = rss_kib(process.pid)
        if kib:
            samples.append((time.time() - start, kib))
        time.sleep(0.02)
    _, err = process.communicate()
    seconds = time.time() - start
    check(process.returncode == 0, "soak: exit code %d: %s" % (process.returncode, err))
    check(len(frames_of(out)) == 3 * frames, "soak: %d frame files" % len(frames_of(out)))
    if not check(len(samples) >= 20, "soak: only %d RSS samples" % len(samples)):
        return
    warm = samples[int(0.3 * len(samples))][1]
    peak = max(k for _, k in samples[int(0.3 * len(samples)):])
    growth = (peak - warm) / 1024.0
    print("soak: %d frames in %.1f s, %d samples; RSS at 30 %%: %.1f MiB, peak after: %.1f MiB, "
          "first %.1f MiB; growth after the warm-up %.2f MiB (bound %.1f MiB)"
          % (frames, seconds, len(samples), warm / 1024.0, peak / 1024.0, samples[0][1] / 1024.0,
             growth, SOAK_BOUND_MIB), flush=True)
    for t, k in samples[:: max(1, len(samples) // 10)]:
        print("  t = %5.2f s  RSS %.1f MiB" % (t, k / 1024.0))
    check(growth < SOAK_BOUND_MIB, "soak: RSS grew by %.2f MiB after the warm-up" % growth)


def bench_line(*args):
    result = twisterforge("bench", "--particles", "3000", "--steps", "6", "--warmup", "2",
                          "--threads", "2", *args)
    check(result.returncode == 0, "bench %s: exit %d" % (" ".join(args), result.returncode))
    fields = dict(f.split("=", 1) for f in result.stdout.split() if "=" in f)
    check(float(fields.get("particle_steps_per_s", "0")) > 0.0,
          "bench %s: no particle_steps_per_s in %r" % (" ".join(args), result.stdout))
    return fields


def test_bench():
    folder = fresh_folder("bench")
    os.makedirs(folder)
    outputs = {}
    for swirl in ("local", "biot_savart"):
        for core in ("static", "moving"):
            for hints in ("on", "off"):
                path = os.path.join(folder, "%s_%s_%s.txt" % (swirl, core, hints))
                args = ["--swirl", swirl, "--out", path]
                args += ["--moving-core"] if core == "moving" else []
                args += ["--no-hints"] if hints == "off" else []
                fields = bench_line(*args)
                check(fields.get("core") == core and fields.get("hints") == hints,
                      "bench: core=%s hints=%s reported as %r" % (core, hints, fields))
                check(fields.get("bytes_per_particle") == "48",
                      "bench: bytes_per_particle %r, expected 48" % fields.get("bytes_per_particle"))
                with open(path, "rb") as f:
                    outputs[(swirl, core, hints)] = f.read()
            # The hints are a proof, not an approximation: the same bits without them.
            check(outputs[(swirl, core, "on")] == outputs[(swirl, core, "off")],
                  "bench %s, %s core: the hinted positions differ from the unhinted ones"
                  % (swirl, core))
        check(outputs[(swirl, "static", "on")] != outputs[(swirl, "moving", "on")],
              "bench %s: --moving-core did not change the positions" % swirl)


def test_sea():
    out = fresh_folder("cli_sea")
    scene = os.path.join(tftest.SOURCE_DIR, "Data", "scenes", "waterspout_sea.json")
    result = twisterforge("run", scene, "--out", out, "--frames", "3", "--quiet")
    check(result.returncode == 0, "sea run: exit code %d" % result.returncode)
    files = listing(out)
    terrains = [n for n in files if n.startswith("terrain")]
    check(terrains == ["terrain_0000.vtp", "terrain_0001.vtp", "terrain_0002.vtp"],
          "sea run: terrain files %r" % terrains)
    root = ElementTree.parse(os.path.join(out, "tornado.pvd")).getroot()
    listed = [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")
              if d.get("name") == "Terrain"]
    check([f for _, f in listed] == terrains, "sea run: the .pvd lists %r as Terrain" % listed)
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
    heights = []
    for name in terrains[::2]:
        reader = vtkXMLPolyDataReader()
        reader.SetFileName(os.path.join(out, name))
        reader.Update()
        heights.append(tftest.points_of(reader.GetOutput())[:, 2])
    check(len(heights) == 2 and len(heights[0]) == len(heights[1]) and len(heights[0]) > 1000
          and abs(heights[0] - heights[1]).max() > 1e-3,
          "sea run: the water did not move between terrain_0000 and terrain_0002")


def test_series():
    import numpy
    from vtkmodules.vtkIOXML import vtkXMLImageDataReader, vtkXMLPolyDataReader
    from vtkmodules.util.numpy_support import vtk_to_numpy
    out = fresh_folder("cli_series")
    folder = os.path.join(tftest.SOURCE_DIR, "Data", "terrains")
    series_file = os.path.join(folder, "rising_mound.vti.series")
    scene = tftest.load_scene(tftest.DEFAULT_SCENE)
    scene["time"] = {"dt": 0.002, "frame_interval": 0.5, "frames": 3}
    scene["core"]["segments"] = 32
    scene["particles"]["per_step"] = 4
    scene["terrain"] = {"type": "heightfield", "file": series_file}
    path = os.path.join(tftest.OUTPUT_DIR, "series.json")
    with open(path, "w") as f:
        json.dump(scene, f)
    result = twisterforge("run", path, "--out", out, "--quiet")
    check(result.returncode == 0, "series run: exit code %d" % result.returncode)
    terrains = [n for n in listing(out) if n.startswith("terrain")]
    check(terrains == ["terrain_0000.vtp", "terrain_0001.vtp", "terrain_0002.vtp"],
          "series run: terrain files %r" % terrains)
    # The frames as written (float32 heights on the grid), read here with VTK.
    with open(series_file) as f:
        entries = json.load(f)["files"]
    times = [e["time"] for e in entries]
    grids = []
    for e in entries:
        reader = vtkXMLImageDataReader()
        reader.SetFileName(os.path.join(folder, e["name"]))
        reader.Update()
        image = reader.GetOutput()
        grids.append(vtk_to_numpy(image.GetPointData().GetArray("elevation")).astype(float))
    origin, spacing, nx = image.GetOrigin(), image.GetSpacing(), image.GetDimensions()[0]
    for k, name in enumerate(terrains):
        t = 0.5 * k
        j = max(i for i in range(len(times)) if times[i] <= t)
        w = (t - times[j]) / (times[j + 1] - times[j])
        reader = vtkXMLPolyDataReader()
        reader.SetFileName(os.path.join(out, name))
        reader.Update()
        pts = tftest.points_of(reader.GetOutput())
        check(len(pts) == len(grids[0]), "series run: %s has %d points" % (name, len(pts)))
        ii = numpy.rint((pts[:, 0] - origin[0]) / spacing[0]).astype(int)
        jj = numpy.rint((pts[:, 1] - origin[1]) / spacing[1]).astype(int)
        node = jj * nx + ii
        want = (1.0 - w) * grids[j][node] + w * grids[j + 1][node]
        err = abs(pts[:, 2] - want).max()
        check(err < 1e-9, "series run: %s departs from the interpolated frames by %g m" % (name, err))
        core = read_xml(os.path.join(out, "core_%04d.vtp" % k), vtkXMLPolyDataReader)
        b = tftest.points_of(core)[0]
        # The base on the surface: within its grid cell, the TIN (two triangles of the cell's
        # corners) lies between the lowest and the highest corner.
        i0 = int((b[0] - origin[0]) // spacing[0])
        j0 = int((b[1] - origin[1]) // spacing[1])
        corners = [(1.0 - w) * grids[j][n] + w * grids[j + 1][n]
                   for n in (j0 * nx + i0, j0 * nx + i0 + 1, (j0 + 1) * nx + i0, (j0 + 1) * nx + i0 + 1)]
        check(min(corners) - 1e-9 <= b[2] <= max(corners) + 1e-9,
              "series run: the base at frame %d (z = %g) is off the surface (its cell's corners "
              "%r)" % (k, b[2], corners))
        if k == 2:
            check(b[2] > 0.05, "series run: the mound did not lift the base (z = %g)" % b[2])
    print("series run: 3 terrain frames equal the interpolated .vti frames (to 1e-9 m)")


def main(argv):
    if not os.path.isfile(tftest.CLI):
        print("FAIL: twisterforge not found: " + tftest.CLI)
        sys.exit(1)
    if argv[:1] == ["run"]:
        test_run()
    elif len(argv) == 2 and argv[0] == "bad_scene":
        test_bad_scene(argv[1])
    elif len(argv) == 2 and argv[0] == "usage":
        test_usage(argv[1])
    elif len(argv) == 2 and argv[0] == "help":
        test_help(argv[1])
    elif argv[:1] == ["flag_forms"]:
        test_flag_forms()
    elif len(argv) == 2 and argv[0] == "output":
        test_output(argv[1])
    elif argv[:1] == ["soak"]:
        test_soak()
    elif argv[:1] == ["density"]:
        test_density()
    elif argv[:1] == ["bench"]:
        test_bench()
    elif argv[:1] == ["sea"]:
        test_sea()
    elif argv[:1] == ["series"]:
        test_series()
    else:
        print("usage: TestTornadoCLI.py run | bad_scene CASE | usage CASE | help CASE | flag_forms | "
              "output CASE | soak | density | bench | sea | series")
        sys.exit(2)
    tftest.finish()


main(sys.argv[1:])
