"""Every shipped scene carries the paper's particle load (Documentation/user-guide.md, "The
particle load"): at least 10 particles seeded a core step and 1.5e5 alive at its last frame.

What it checks, and why that is a fair check:

1. For every Data/scenes/*.json (globbed when the test runs), from the scene's own keys alone
   (a key the file leaves out takes its default from the engine's key table,
   `twisterforge-keys json`: what the scene gets), never from a run: the particles seeded a
   core step, the rates of all kinds (per_step + condensation_per_step + flame_per_step +
   smoke_per_step), are at least 10; and the count alive at the
   last frame, t = (frames - 1) frame_interval, i.e. N = t / dt core steps, is at least 1.5e5,
   where for each kind

       alive = min(cap, rate x min(N, lifetime / dt))

   (theory.md §4.5: every core step seeds `rate` particles of the kind; a particle is removed
   when its age passes the lifetime or, at the cap, the oldest go first). That is the count
   without the particles that leave the domain, an upper bound of the run's.
2. What leaves the domain is measured, not assumed: the default scene (the menu's Tornado and
   the demo's) is run by the Tornado source to its last frame and its particles are counted by
   their Kind array: at least 1.5e5 alive, and of each kind at most the count of (1) and at
   least LOSS_FLOOR of it (its losses stay small, so (1) is a fair bound). With `--quick` it
   runs to frame QUICK_FRAME only (CI: the count there against (1) at that frame, which tests
   the seeding rates and the losses of the first seconds); with `--all` every shipped scene is
   run to its last frame and must have 1.5e5 alive (minutes: the user guide's table).
"""
import argparse
import glob
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

import tftest  # noqa: E402
from tftest import check  # noqa: E402

PAPER_PER_STEP = 10       # particles seeded a step (the paper, §5)
PAPER_ALIVE = 150000      # particles alive (the paper, §5)
LOSS_FLOOR = 0.85         # a kind's measured count against the count without losses
QUICK_FRAME = 50          # --quick: the default scene to t = 2 s

parser = argparse.ArgumentParser()
parser.add_argument("--quick", action="store_true",
                    help="run the default scene to frame %d, not to its end" % QUICK_FRAME)
parser.add_argument("--all", action="store_true",
                    help="run every shipped scene to its last frame (minutes; the user guide's "
                         "table), not only the default scene")
args = parser.parse_args()

keys_tool = os.environ.get("TWISTERFORGE_KEYS",
                           os.path.join(tftest.BUILD_DIR, "bin", "twisterforge-keys"))
table = json.loads(subprocess.run([keys_tool, "json"], check=True, capture_output=True,
                                  text=True).stdout)
defaults = {entry["key"]: entry.get("default") for entry in table["keys"]}


def value(scene, path):
    section, member = path.split(".")
    v = scene.get(section, {}).get(member)
    if v is None:
        v = defaults[path]
    return float(v)


KINDS = (("dust", "particles.per_step", "particles.max", "particles.lifetime"),
         ("condensation", "particles.condensation_per_step", "particles.condensation_max",
          "particles.condensation_lifetime"),
         ("flame", "particles.flame_per_step", "particles.flame_max", "particles.flame_lifetime"),
         ("smoke", "particles.smoke_per_step", "particles.smoke_max", "particles.smoke_lifetime"))
# (their order is their Kind code: 0 dust, 1 condensation, 2 flame, 3 smoke)


def seeded_per_step(scene):
    return sum(value(scene, rate) for _, rate, _, _ in KINDS)


def expected_alive(scene, frame):
    """{kind: alive at `frame` without domain losses}, from the keys only."""
    dt = value(scene, "time.dt")
    steps = round(frame * value(scene, "time.frame_interval") / dt)
    return {kind: min(value(scene, cap), value(scene, rate) * min(steps, value(scene, life) / dt))
            for kind, rate, cap, life in KINDS}


# 1. Every shipped scene, from its keys.
scenes = sorted(glob.glob(os.path.join(tftest.SOURCE_DIR, "Data", "scenes", "*.json")))
check(len(scenes) >= 7, "expected the shipped scenes, found %d" % len(scenes))
for path in scenes:
    label = os.path.basename(path)
    scene = tftest.load_scene(path)
    last = int(value(scene, "time.frames")) - 1
    per_step = seeded_per_step(scene)
    alive = expected_alive(scene, last)
    total = sum(alive.values())
    print("%-24s %3d a step, at frame %d (t = %.2f s): %s, %d in all (without domain losses)"
          % (label, per_step, last, last * value(scene, "time.frame_interval"),
             ", ".join("%d %s" % (n, k) for k, n in alive.items()), total), flush=True)
    check(per_step >= PAPER_PER_STEP, "%s seeds %d particles a step, the paper %d"
          % (label, per_step, PAPER_PER_STEP))
    check(total >= PAPER_ALIVE, "%s: %d particles alive at its last frame, the paper %d"
          % (label, total, PAPER_ALIVE))

# 2. The default scene run by the plug-in (the Tornado source): what the domain takes away.
from paraview import servermanager  # noqa: E402
from paraview.simple import Delete  # noqa: E402

tftest.load_plugin(globals())


def measure(path, frame):
    """The particles alive at `frame` of the scene at `path`, by kind, from a run."""
    tornado = Tornado(SceneFile=path, Terrain=None)  # noqa: F821 (from the plug-in)
    errors = tftest.ErrorCapture(tornado)
    time = list(tornado.TimestepValues)[frame]
    tornado.UpdatePipeline(time)
    particles = servermanager.Fetch(tornado, idx=1)
    check(not errors.errors, "%s: errors: %s" % (os.path.basename(path), errors.text()))
    kind = tftest.array_of(particles.GetPointData(), "Kind")
    kind = np.zeros(0) if kind is None else kind
    Delete(tornado)
    return time, {name: int(np.sum(kind == code)) for code, (name, _, _, _) in enumerate(KINDS)}


rows = []
for path in (scenes if args.all else [tftest.DEFAULT_SCENE]):
    label = os.path.basename(path)
    scene = tftest.load_scene(path)
    frame = int(value(scene, "time.frames")) - 1
    if args.quick and path == tftest.DEFAULT_SCENE:
        frame = QUICK_FRAME
    time, counts = measure(path, frame)
    bound = expected_alive(scene, frame)
    for name, rate, _, _ in KINDS:
        count = counts[name]
        print("%s at frame %d (t = %.2f s): %d %s alive, %d without domain losses (%.1f %%)"
              % (label, frame, time, count, name, bound[name],
                 100.0 * count / max(bound[name], 1)), flush=True)
        check(count <= bound[name] + 2 * value(scene, rate),
              "%s: %d %s alive, more than the %d seeded and not expired"
              % (label, count, name, bound[name]))
        if path == tftest.DEFAULT_SCENE:
            check(count >= LOSS_FLOOR * bound[name], "%s: %d %s alive, below %.0f %% of %d: the "
                  "domain takes more than the bound allows"
                  % (label, count, name, 100 * LOSS_FLOOR, bound[name]))
    total = sum(counts.values())
    rows.append((label, frame, time, counts, total, sum(bound.values())))
    if not (args.quick and path == tftest.DEFAULT_SCENE):
        check(total >= PAPER_ALIVE, "%s: %d particles alive at its last frame, the paper %d"
              % (label, total, PAPER_ALIVE))
if args.all:
    print("| scene | seeded a step | last frame (t) | dust | condensation | alive | bound |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for label, frame, time, counts, total, bound in rows:
        scene = tftest.load_scene(os.path.join(tftest.SOURCE_DIR, "Data", "scenes", label))
        per_step = seeded_per_step(scene)
        print("| %s | %d | %d (%.2f s) | %d | %d | %d | %d |"
              % (label, per_step, frame, time, counts["dust"], counts["condensation"], total,
                 bound))

tftest.finish()
