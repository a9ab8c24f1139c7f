"""GUI test of responsive editing (Documentation/user-guide.md, "Responsive editing"): the
ParaView GUI, started as the README says, runs gui_responsive_script.py (a Tornado made in
the GUI at time T, Apply: the core at T first, then the particles by themselves, frame by
frame, and the cases that stop and restart them); then this pvpython checks:
  - pvpython's Tornado has no budget (Particle Time Budget 0: every output at the requested
    time), the GUI's one had a budget > 0;
  - the GUI's first picture had the Core of a pvpython run without budget at T, bit for bit;
  - the Particles the GUI reached by itself are those of that run, bit for bit (positions,
    ParticleId), at its Time.
Run by pvpython.
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "Python"))
import numpy as np  # noqa: E402
from paraview.simple import *  # noqa: E402,F401,F403

import tftest  # noqa: E402
from tftest import check  # noqa: E402
from guirun import run_gui  # noqa: E402

T = 1.0
out = tftest.OUTPUT_DIR
os.makedirs(out, exist_ok=True)
for name in ("first.npz", "final.npz", "gui_budget.txt"):
    if os.path.exists(os.path.join(out, name)):
        os.remove(os.path.join(out, name))
log = os.path.join(out, "gui_responsive_script.log")
rc, steps = run_gui("gui_responsive_script.py", log,
                    env={"TF_RESPONSIVE_RESULT": out, "TF_RESPONSIVE_TIME": repr(T)}, timeout=450)
check(rc == 0 and "PASS" in steps, "gui_responsive_script.py did not pass (exit %s)" % rc)

tftest.load_plugin(globals())
reference = Tornado()  # noqa: F405 (the menu's Tornado, as pvpython makes it)
check(float(reference.ParticleTimeBudget) == 0.0,
      "pvpython's Particle Time Budget must be 0, got %s" % reference.ParticleTimeBudget)
if os.path.exists(os.path.join(out, "gui_budget.txt")):
    gui_budget = float(open(os.path.join(out, "gui_budget.txt")).read())
    check(gui_budget > 0.0, "the GUI's Particle Time Budget must be > 0, got %s" % gui_budget)
reference.UpdatePipeline(T)
core = servermanager.Fetch(reference, idx=0)  # noqa: F405
particles = servermanager.Fetch(reference, idx=1)  # noqa: F405
check(tftest.field_value(particles, "Lagging") == 0, "pvpython without budget: Lagging must be 0")
core_points = tftest.points_of(core)
particle_points = tftest.points_of(particles)
particle_ids = tftest.array_of(particles.GetPointData(), "ParticleId")
print("pvpython at t = %s: %d core points, %d particles" % (T, len(core_points), len(particle_points)))
for name in ("first", "final"):
    path = os.path.join(out, name + ".npz")
    if not os.path.exists(path):
        check(False, "the GUI saved no %s picture" % name)
        continue
    gui = np.load(path)
    check(float(gui["core_time"]) == T, "%s: the GUI's Core at t = %s" % (name, gui["core_time"]))
    check(np.array_equal(gui["core_points"], core_points),
          "%s: the GUI's Core differs from pvpython's at t = %s" % (name, T))
final = os.path.join(out, "final.npz")
if os.path.exists(final):
    gui = np.load(final)
    check(float(gui["particle_time"]) == T, "final: the GUI's Particles at t = %s" % gui["particle_time"])
    check(len(particle_points) > 0, "pvpython: no particles at t = %s" % T)
    check(np.array_equal(gui["particle_points"], particle_points),
          "final: the GUI's %d particles differ from pvpython's %d"
          % (len(gui["particle_points"]), len(particle_points)))
    check(np.array_equal(gui["particle_ids"], particle_ids), "final: ParticleId differ")
tftest.finish()
