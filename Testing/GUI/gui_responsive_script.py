"""Run inside the ParaView GUI started as the README says (scripts/paraview.sh --script=THIS,
by RunGuiResponsive.py): responsive editing with the particles catching up by themselves
(Plugin/Behaviors/pqTwisterForgeParticleFollower.h).

1. Sources > TwisterForge > Tornado: its Particle Time Budget is the GUI's (> 0). The budget
   is then set to 1e-9 s in the panel, so that every update advances the particles by exactly
   one frame whatever the machine (a first picture is then lagging for certain), the time set
   to T, and Apply.
2. The first picture: the Core at T (field data Time), the Particles behind it (Lagging = 1,
   their Time the first frame's). Its Core is saved for the comparison.
3. No input: the GUI runs (tfgui.wait) until the Particles reach T by themselves (Lagging = 0,
   their Time = T), one update a frame; the Core and Particles are saved (RESULT_DIR) for
   the comparison with a pvpython run without budget (RunGuiResponsive.py).
4. It stops, and starts again:
   - an edit in the panel (Core Circulation typed, not applied) while the particles catch up
     after an Apply: no further update while the edit waits; Apply: they catch up again;
   - Abort (the progress bar's button, enabled while it follows): no further update; Resume
     Particles: they catch up again;
   - the source deleted while it follows: nothing more happens, the GUI carries on;
   - an update that fails (a Scene File that does not exist, applied while the particles
     catch up): a bounded number of updates, no loop.
5. In parts (Particle Parts 3, a third Tornado): the GUI follows them by itself to the end —
   the updates whose particles stay at T while the next part runs included — showing a third,
   then two thirds of the particles at T.
Updates are counted by the Tornado algorithm's EndEvent (builtin session: the object itself).
Writes each finding and PASS (every check held) to the log; quits with os._exit (0 then).
"""
import os
import time
import traceback

import numpy as np

from tfgui import note, loaded_plugin, activate, wait, type_into

T = float(os.environ.get("TF_RESPONSIVE_TIME", "1.0"))
RESULT_DIR = os.environ["TF_RESPONSIVE_RESULT"]
status = 1
failures = []


def expect(condition, text):
    note(("ok: " if condition else "FAIL: ") + text)
    if not condition:
        failures.append(text)


def output(tornado, port):
    return tornado.GetClientSideObject().GetOutputDataObject(port)


def field(tornado, port, name):
    a = output(tornado, port).GetFieldData().GetArray(name)
    return a.GetValue(0) if a is not None and a.GetNumberOfTuples() else None


def save(tornado, path):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    core, particles = output(tornado, 0), output(tornado, 1)
    np.savez(path,
             core_points=vtk_to_numpy(core.GetPoints().GetData()),
             particle_points=vtk_to_numpy(particles.GetPoints().GetData())
             if particles.GetPoints() else np.zeros((0, 3)),
             particle_ids=vtk_to_numpy(particles.GetPointData().GetArray("ParticleId"))
             if particles.GetPointData().GetArray("ParticleId") else np.zeros(0),
             core_time=field(tornado, 0, "Time"), particle_time=field(tornado, 1, "Time"))


class Updates:
    """Counts the Tornado's executions (its algorithm's EndEvent)."""

    def __init__(self, tornado):
        self.count = 0
        self.algorithm = tornado.GetClientSideObject()
        self.tag = self.algorithm.AddObserver("EndEvent", self._end)

    def remove(self):
        """(Before the Tornado goes: a Python observer must not outlive the script's hold.)"""
        self.algorithm.RemoveObserver(self.tag)

    def _end(self, obj, event):
        self.count += 1


def wait_until(condition, limit_s, step_ms=100):
    start = time.time()
    while not condition() and time.time() - start < limit_s:
        wait(step_ms)
    return condition()


def catching_up(tornado, updates, label):
    """The particles advance by themselves: two more updates within 60 s."""
    before = updates.count
    moved = wait_until(lambda: updates.count >= before + 2, 60)
    expect(moved, "%s: the particles catch up by themselves (%d updates)"
           % (label, updates.count - before))


def still(tornado, updates, label):
    """No update for 3 s, once one already asked for has finished (no update for 1.5 s; a
    follower that goes on asks for one 20 ms after each)."""
    start, seen, quiet_since = time.time(), updates.count, time.time()
    while time.time() - quiet_since < 1.5 and time.time() - start < 30:
        wait(100)
        if updates.count != seen:
            seen, quiet_since = updates.count, time.time()
    before, particle_time = updates.count, field(tornado, 1, "Time")
    wait(3000)
    expect(updates.count == before and field(tornado, 1, "Time") == particle_time,
           "%s: no further update (%d in 3 s), the particles stay at t = %s"
           % (label, updates.count - before, particle_time))


def new_tornado():
    from paraview import simple
    before = set(simple.GetSources().values())
    activate("Tornado")  # Sources > TwisterForge > Tornado
    created = [s for s in simple.GetSources().values() if s not in before]
    return created[0]


try:
    from paraview import simple
    if loaded_plugin():
        note("plug-in loaded")
    # 1. Made in the GUI: the GUI's budget; then one frame an update, at time T.
    tornado = new_tornado()
    gui_budget = float(tornado.ParticleTimeBudget)
    note("the GUI's Particle Time Budget: %s s" % gui_budget)
    expect(gui_budget > 0.0, "a Tornado made in the GUI has a Particle Time Budget > 0")
    with open(os.path.join(RESULT_DIR, "gui_budget.txt"), "w") as f:
        f.write("%r\n" % gui_budget)
    type_into("ParticleTimeBudget", "1e-09")
    scene = simple.GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    scene.AnimationTime = T
    updates = Updates(tornado)
    activate("Accept")  # Apply
    # 2. The first picture.
    core_time, lagging = field(tornado, 0, "Time"), field(tornado, 1, "Lagging")
    first_particles = field(tornado, 1, "Time")
    note("first picture: %d update(s), core at t = %s, particles at t = %s, Lagging %s"
         % (updates.count, core_time, first_particles, lagging))
    expect(float(tornado.ParticleTimeBudget) == 1e-9, "the budget typed in the panel applied")
    expect(core_time == T, "the first picture's Core is at t = %s" % T)
    expect(lagging == 1 and first_particles is not None and first_particles < T,
           "the first picture's Particles lag (Lagging 1, t = %s)" % first_particles)
    save(tornado, os.path.join(RESULT_DIR, "first.npz"))
    # 3. No input: the particles reach T by themselves.
    first_updates = updates.count
    reached = wait_until(lambda: field(tornado, 1, "Lagging") == 0, 300)
    note("after %d more update(s): particles at t = %s, Lagging %s"
         % (updates.count - first_updates, field(tornado, 1, "Time"), field(tornado, 1, "Lagging")))
    expect(reached, "the particles reached the current time by themselves")
    expect(field(tornado, 1, "Time") == T and field(tornado, 0, "Time") == T,
           "then the Particles' and the Core's Time are t = %s" % T)
    frames = int(round(T / (tornado.TimestepValues[1] - tornado.TimestepValues[0])))
    expect(updates.count - first_updates == frames - 1,
           "one update a frame: %d after the first (frames to t: %d)"
           % (updates.count - first_updates, frames))
    save(tornado, os.path.join(RESULT_DIR, "final.npz"))
    still(tornado, updates, "complete")

    # 4a. An edit waiting in the panel stops it; Apply starts it again.
    type_into("CoreCirculation", "21000")
    activate("Accept")
    catching_up(tornado, updates, "after Apply")
    type_into("CoreCirculation", "22000")  # not applied
    still(tornado, updates, "an edit waiting in the panel")
    expect(field(tornado, 1, "Lagging") == 1, "the particles still lag during the edit")
    activate("Accept")
    catching_up(tornado, updates, "after the edit's Apply")
    # 4b. Abort stops it; Resume Particles starts it again.
    activate("AbortButton")
    still(tornado, updates, "Abort")
    activate("ResumeParticles")
    catching_up(tornado, updates, "Resume Particles")
    # 4c. Deleted while it follows.
    updates.remove()
    simple.Delete(tornado)
    del tornado
    wait(2000)
    note("ok: deleted while following, the GUI carries on")
    # 4d. An update that fails while it follows: no loop.
    tornado = new_tornado()
    type_into("ParticleTimeBudget", "1e-09")
    updates = Updates(tornado)
    activate("Accept")
    catching_up(tornado, updates, "a second Tornado")
    type_into("SceneFile", os.path.join(RESULT_DIR, "no_such_scene.json"))
    activate("Accept")
    before = updates.count
    wait(5000)
    note("after the failing Apply: %d update(s) in 5 s, Lagging %s"
         % (updates.count - before, field(tornado, 1, "Lagging")))
    expect(updates.count - before <= 2, "an update that fails is not repeated (%d in 5 s)"
           % (updates.count - before))
    updates.remove()
    # 5. In parts (Particle Parts 3 typed in the panel): the GUI follows them to the end,
    # through the updates whose particles stay at the time while the next part runs.
    tornado = new_tornado()
    type_into("ParticleTimeBudget", "1e-09")
    type_into("ParticleParts", "3")
    updates = Updates(tornado)
    activate("Accept")
    seen = set()

    def parts_done():
        seen.add((field(tornado, 1, "Time"), field(tornado, 1, "ParticleShare")))
        return field(tornado, 1, "Lagging") == 0

    reached = wait_until(parts_done, 300, step_ms=20)
    note("in parts: %d updates, (Time, share) seen: %s" % (updates.count, sorted(seen)))
    expect(int(tornado.ParticleParts) == 3, "Particle Parts typed in the panel applied")
    expect(reached, "in parts: the GUI follows the particles to the current time by itself")
    expect((T, 1.0 / 3.0) in seen and (T, 2.0 / 3.0) in seen,
           "in parts: a third, then two thirds of the particles shown at t = %s" % T)
    expect(updates.count >= 3 * frames, "in parts: one frame an update, each part (%d updates)"
           % updates.count)
    updates.remove()
    if failures:
        note("FAIL: %d check(s)" % len(failures))
    else:
        status = 0
        note("PASS")
except Exception:
    note("FAILED:\n" + traceback.format_exc())
os._exit(status)
