"""Tests of the twisterforge command line, run by pvpython (ParaView opens what it writes).

  TestTornadoCLI.py run                 default.json --frames 5 --quiet: exactly
                                        core_0000..0004.vtp + tornado.pvd (and the frames of
                                        the other outputs, particles_/funnel_NNNN.vtp, when
                                        the build writes them), no staging folder, nothing on
                                        stdout/stderr; the .pvd lists exactly those files and
                                        opens as one time series of 5 steps whose Core field
                                        data Time matches
  TestTornadoCLI.py bad_scene CASE      Testing/Data/scenes/bad_CASE.json (or a missing file):
                                        exit 1, "twisterforge: error:" naming the key on
                                        stderr, and no frames in the output folder
  TestTornadoCLI.py usage CASE          a usage error: exit 2, the usage text, nothing written
"""
import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ElementTree

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import tftest  # noqa: E402
from tftest import check, close  # noqa: E402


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
            check(name == "tornado.pvd", "run: unexpected file %r in the output folder" % name)
    check(frame_files.get("core") == set(range(frames)),
          "run: core frames %r, expected core_0000..%04d.vtp" %
          (sorted(frame_files.get("core", [])), frames - 1))
    for output, numbers in frame_files.items():
        check(output in ("core", "particles", "funnel"), "run: unknown output %s_NNNN.vtp" % output)
        check(numbers == set(range(frames)), "run: %s frames %r, expected 0..%d"
              % (output, sorted(numbers), frames - 1))
    print("run: wrote %s + tornado.pvd" % ", ".join(
        "%d %s_NNNN.vtp" % (len(n), o) for o, n in sorted(frame_files.items())), flush=True)

    # The collection lists every file, each frame's core as part 0.
    root = ElementTree.parse(os.path.join(out, "tornado.pvd")).getroot()
    listed = [(d.get("timestep"), d.get("part"), d.get("file")) for d in root.iter("DataSet")]
    check(sorted(f for _, _, f in listed) == sorted(f for f in found if f.endswith(".vtp")),
          "run: tornado.pvd does not list exactly the written files")
    cores = [(float(t), f) for t, part, f in listed if f.startswith("core_")]
    check(all(part == "0" for _, part, f in listed if f.startswith("core_")),
          "run: the core is not part 0 of the collection")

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
    }[case]
    if case == "missing_file":
        scene = os.path.join(tftest.BAD_SCENES, "no_such_scene.json")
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
    scene = tftest.DEFAULT_SCENE
    out = fresh_folder("usage_" + case)
    args = {
        "no_out": ["run", scene],
        "no_scene": ["run", "--out", out],
        "frames_zero": ["run", scene, "--out", out, "--frames", "0"],
        "frames_not_a_number": ["run", scene, "--out", out, "--frames", "five"],
        "unknown_option": ["run", scene, "--out", out, "--colour", "red"],
        "unknown_command": ["simulate", scene, "--out", out],
        "missing_value": ["run", scene, "--out"],
    }[case]
    result = twisterforge(*args)
    check(result.returncode == 2, "%s: exit code %d, expected 2" % (case, result.returncode))
    check("usage: twisterforge run" in result.stderr, "%s: no usage text on stderr" % case)
    check(not listing(out), "%s: a usage error wrote %r" % (case, listing(out)))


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
    else:
        print("usage: TestTornadoCLI.py run | bad_scene CASE | usage CASE")
        sys.exit(2)
    tftest.finish()


main(sys.argv[1:])
