"""Every shipped scene's winds stay within nature's envelope (Documentation/user-guide.md,
"How strong are the shipped tornadoes"; theory.md §3.3).

For each Data/scenes/*.json (globbed when the test runs; default.json is the menu's default)
the Tornado source is updated at one frame and the particles' Speed array is read: median,
99th percentile and maximum. The peak wind is the larger of the fastest particle and the fastest
sample of the Glyphs lattice (port 3: the flow itself, not the particles). The check: the 99th
percentile and the peak wind at most 150 m/s (the strongest tornado wind ever measured is about
135 m/s), and the median well above calm air (the scene still swirls).

Arguments:
  --frame N   the frame to measure (default: the scene's last frame; negative: counted from
              the end, -1 the last)
  --table     print a Markdown table of the speeds and the EF class of the peak wind
  --no-check  only measure (the "before" table of the user guide)
  SCENE ...   the scene files to measure (default: every Data/scenes/*.json)
"""
import argparse
import glob
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
from paraview import servermanager  # noqa: E402
from paraview.simple import *  # noqa: E402,F401,F403

import tftest  # noqa: E402
from tftest import check  # noqa: E402

LIMIT = 150.0  # m/s: the 99th percentile and the peak wind of every shipped scene

# Enhanced Fujita scale, 3-s gust (m/s): (class, lower bound).
EF = [("EF5", 89.0), ("EF4", 74.0), ("EF3", 61.0), ("EF2", 50.0), ("EF1", 38.0), ("EF0", 29.0)]


def ef_class(speed):
    for name, lower in EF:
        if speed > lower:
            return name
    return "below EF0"


parser = argparse.ArgumentParser()
parser.add_argument("--frame", type=int, default=-1)
parser.add_argument("--table", action="store_true")
parser.add_argument("--no-check", action="store_true")
parser.add_argument("scenes", nargs="*")
args = parser.parse_args()

tftest.load_plugin(globals())

scenes = args.scenes or sorted(glob.glob(os.path.join(tftest.SOURCE_DIR, "Data", "scenes", "*.json")))
check(len(scenes) >= 7 or args.scenes, "expected the shipped scenes, found %d" % len(scenes))

rows = []
for path in scenes:
    label = os.path.basename(path)
    t = Tornado(SceneFile=path, Terrain=None)  # not the previous source as the Terrain input
    errors = tftest.ErrorCapture(t)
    steps = list(t.TimestepValues)
    frame = args.frame if args.frame >= 0 else len(steps) + args.frame
    frame = max(0, min(frame, len(steps) - 1))
    t.UpdatePipeline(steps[frame])
    particles = servermanager.Fetch(t, idx=1)
    glyphs = servermanager.Fetch(t, idx=3)
    check(not errors.errors, "%s: errors: %s" % (label, errors.text()))
    speed = tftest.array_of(particles.GetPointData(), "Speed")
    lattice = tftest.array_of(glyphs.GetPointData(), "Speed")
    if speed is None or len(speed) == 0:
        check(False, "%s: no particles at frame %d" % (label, frame))
        Delete(t)
        continue
    median = float(np.median(speed))
    p99 = float(np.percentile(speed, 99))
    fastest = float(np.max(speed))
    peak = max(fastest, float(np.max(lattice)) if lattice is not None and len(lattice) else 0.0)
    rows.append((label, frame, len(speed), median, p99, fastest, peak))
    print("%s frame %d: %d particles, median %.1f, p99 %.1f, max %.1f, peak wind %.1f m/s (%s)"
          % (label, frame, len(speed), median, p99, fastest, peak, ef_class(peak)), flush=True)
    if not args.no_check:
        check(np.all(np.isfinite(speed)), "%s: non-finite particle speeds" % label)
        check(p99 <= LIMIT, "%s: p99 particle speed %.1f m/s > %g m/s" % (label, p99, LIMIT))
        check(peak <= LIMIT, "%s: peak wind %.1f m/s > %g m/s" % (label, peak, LIMIT))
        check(median >= 5.0, "%s: median particle speed %.1f m/s: the scene hardly moves"
              % (label, median))
    Delete(t)

if args.table:
    print("| scene | frame | particles | median | p99 | max | peak wind | EF class |")
    print("|---|---:|---:|---:|---:|---:|---:|---|")
    for label, frame, n, median, p99, fastest, peak in rows:
        print("| %s | %d | %d | %.0f | %.0f | %.0f | %.0f | %s |"
              % (label, frame, n, median, p99, fastest, peak, ef_class(peak)))

tftest.finish()
