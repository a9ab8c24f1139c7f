"""Responsive editing in pvpython (Documentation/user-guide.md, "Responsive editing").

1. Progress and abort: the source's ProgressEvents increase within [0, 1]; an abort asked for
   from a ProgressEvent observer (as ParaView's Abort button does, AbortExecute) part-way
   through an update stops it without a crash or an error: the outputs are one consistent
   state (the Particles' Time equals the Core's, a whole substep before the requested time,
   Lagging = 1), and the next update continues to the requested frame, equal bit for bit to a
   fresh source's.
2. A time budget (Particle Time Budget; 1e-9 s, so that every update stops after its first
   whole frame): the Core is at the requested time at once, bit for bit a fresh source's
   without budget (the core does not depend on the particles); the Particles show frame 1,
   then 2, ... one frame an update (ResumeParticles), Lagging = 1 until the update that
   reaches the frame, after which they equal the fresh source's bit for bit.
3. The particles in parts (Particle Parts 3, the same budget, after an edit): part k (every
   particle whose id is k mod 3) advances one frame an update, alone; while the first part is
   on its way it is shown at its frame; from the update it reaches the frame on, the Particles
   are at the requested time and are exactly the fresh source's particles of the parts done
   (ParticleShare 1/3, 2/3), until, with the last part, Lagging = 0 and they are the fresh
   source's bit for bit. ParticleProgress grows every update. Another time asked for meanwhile:
   a later one, the parts go on to their frame and the whole run they make then goes on to it,
   the fresh source's bit for bit; an earlier one that no part has passed, the parts aim at it;
   one that a part has passed ends the parts (the run goes on whole). The parts' checkpoints
   are the whole run's: back in time after the parts starts from the nearest. With a cap that
   binds before the frame they are not used.
At every update the source's information property ParticleState (what the GUI follows) is
the outputs' field data.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
from paraview.simple import *  # noqa: E402,F401,F403

import tftest  # noqa: E402
from tftest import check  # noqa: E402

tftest.load_plugin(globals())

SCENE = tftest.derived_scene("responsive.json", {"core.segments": 32, "particles.per_step": 20})
FRAME = 6
DT = tftest.load_scene(SCENE).get("time", {}).get("dt", 1e-3)


def outputs(source, time):
    source.UpdatePipeline(time)
    return servermanager.Fetch(source, idx=0), servermanager.Fetch(source, idx=1)


def particle_state(source):
    """The source's information property ParticleState, as the GUI's follower reads it."""
    prop = source.SMProxy.GetProperty("ParticleState")
    source.SMProxy.UpdatePropertyInformation(prop)
    return [prop.GetElement(i) for i in range(prop.GetNumberOfElements())]


def state_matches(source, core, particles, label):
    """ParticleState is the last update's field data: valid, Lagging, the Core's Time, the
    Particles' Time, ParticleProgress, ParticleShare."""
    want = [1.0, tftest.field_value(particles, "Lagging"), tftest.field_value(core, "Time"),
            tftest.field_value(particles, "Time"),
            tftest.field_value(particles, "ParticleProgress"),
            tftest.field_value(particles, "ParticleShare")]
    got = particle_state(source)
    check(got == want, "%s: ParticleState %s, the field data %s" % (label, got, want))


def same_particles(a, b, label):
    check(np.array_equal(tftest.points_of(a), tftest.points_of(b)), label + ": positions differ")
    for name in ("ParticleId", "Age", "Velocity"):
        check(np.array_equal(tftest.array_of(a.GetPointData(), name),
                             tftest.array_of(b.GetPointData(), name)), label + ": " + name + " differ")
    check(a.GetNumberOfPoints() > 0, label + ": no particles")


fresh = Tornado(SceneFile=SCENE)
check(particle_state(fresh)[0] == 0.0, "ParticleState before the first update: not valid")
times = fresh.TimestepValues
T = times[FRAME]
fresh_core, fresh_particles = outputs(fresh, T)
state_matches(fresh, fresh_core, fresh_particles, "no budget")
check(tftest.field_value(fresh_particles, "Lagging") == 0, "no budget: Lagging must be 0")

# 1. Progress and abort.
aborted = Tornado(SceneFile=SCENE)
errors = tftest.ErrorCapture(aborted)
algorithm = aborted.GetClientSideObject()
seen = []
abort_at = [0.4]


def on_progress(obj, event):
    seen.append(obj.GetProgress())
    if abort_at and obj.GetProgress() >= abort_at[0]:
        abort_at.pop()
        obj.SetAbortExecute(1)


algorithm.AddObserver("ProgressEvent", on_progress)
core, particles = outputs(aborted, T)
check(len(seen) >= 10, "progress: %d events" % len(seen))
check(all(0.0 <= p <= 1.0 for p in seen), "progress outside [0, 1]")
check(all(b >= a for a, b in zip(seen, seen[1:])), "progress decreases: %s" % seen[:20])
t_core, t_particles = tftest.field_value(core, "Time"), tftest.field_value(particles, "Time")
print("aborted (%d progress events): core and particles at t = %s, %s (asked %s)"
      % (len(seen), t_core, t_particles, T), flush=True)
check(t_core == t_particles, "after an abort the Core (%s) and Particles (%s) must be at one time"
      % (t_core, t_particles))
check(0.0 < t_particles < T, "after an abort the state must be part-way, got t = %s" % t_particles)
check(abs(t_particles / DT - round(t_particles / DT)) < 1e-6, "not a whole substep: %s" % t_particles)
check(tftest.field_value(particles, "Lagging") == 1, "after an abort: Lagging must be 1")
check(not errors.errors, "an abort is no error:\n" + errors.text())
# The next update continues from there.
seen.clear()
aborted.InvokeCommand("ResumeParticles")
core, particles = outputs(aborted, T)
check(tftest.field_value(core, "Time") == tftest.field_value(fresh_core, "Time"), "resumed: Time")
check(tftest.field_value(particles, "Lagging") == 0, "resumed: Lagging must be 0")
same_particles(particles, fresh_particles, "resumed after the abort")
check(np.array_equal(tftest.points_of(core), tftest.points_of(fresh_core)), "resumed: core differs")
check(seen and seen[-1] == 1.0, "a finished update ends at progress 1")
Delete(aborted)

# 2. A time budget: the core first, the particles one frame an update.
budgeted = Tornado(SceneFile=SCENE)
budgeted.ParticleTimeBudget = 1e-9
errors = tftest.ErrorCapture(budgeted)
for k in range(1, FRAME + 1):
    if k > 1:
        budgeted.InvokeCommand("ResumeParticles")
    core, particles = outputs(budgeted, T)
    check(np.array_equal(tftest.points_of(core), tftest.points_of(fresh_core)),
          "update %d: the Core must be the fresh source's at the requested time" % k)
    check(tftest.field_value(core, "Time") == tftest.field_value(fresh_core, "Time"),
          "update %d: Core Time" % k)
    check(tftest.field_value(particles, "Time") == times[k],
          "update %d: the Particles must be at frame %d (t = %s), got %s"
          % (k, k, times[k], tftest.field_value(particles, "Time")))
    lagging = tftest.field_value(particles, "Lagging")
    check(lagging == (1 if k < FRAME else 0), "update %d: Lagging %s" % (k, lagging))
    check(tftest.field_value(core, "Lagging") == lagging, "update %d: Core's Lagging" % k)
    state_matches(budgeted, core, particles, "budgeted, update %d" % k)
same_particles(particles, fresh_particles, "budgeted, after %d updates" % FRAME)
check(not errors.errors, "a budget is no error:\n" + errors.text())
Delete(budgeted)


def ids_of(data):
    return tftest.array_of(data.GetPointData(), "ParticleId")


def subset(data, keep):
    """The points and ids of `data` whose id satisfies keep(id), in order."""
    ids = ids_of(data)
    mask = np.array([keep(int(i)) for i in ids], dtype=bool)
    return tftest.points_of(data)[mask], ids[mask]


# 3. The particles in parts, after an edit (the run restarts at t = 0).
parted = Tornado(SceneFile=SCENE)
parted.ParticleTimeBudget = 1e-9
parted.ParticleParts = 3
errors = tftest.ErrorCapture(parted)
parted.UpdatePipeline(times[0])
parted.CoreCirculation = float(parted.CoreCirculation) * 1.05  # the edit
edited = Tornado(SceneFile=SCENE)
edited.CoreCirculation = parted.CoreCirculation
edited_core, edited_particles = outputs(edited, T)


def followed(source, time, want_core, label):
    """The updates of `source` at `time` as the GUI follows them (ResumeParticles between
    them) until Lagging = 0: (update number, particles, share, time) of each, every update
    checked for its Core (want_core's), a growing ParticleProgress and a bounded count."""
    last_progress, updates = -1.0, 0
    while True:
        if updates > 0:
            source.InvokeCommand("ResumeParticles")
        core, particles = outputs(source, time)
        updates += 1
        check(updates <= 3 * FRAME, "%s: still lagging after %d updates" % (label, updates))
        check(np.array_equal(tftest.points_of(core), tftest.points_of(want_core)),
              "%s, update %d: the Core must be at the time asked for" % (label, updates))
        state_matches(source, core, particles, "%s, update %d" % (label, updates))
        progress = tftest.field_value(particles, "ParticleProgress")
        check(progress > last_progress, "%s, update %d: ParticleProgress %s after %s"
              % (label, updates, progress, last_progress))
        last_progress = progress
        yield (updates, particles, tftest.field_value(particles, "ParticleShare"),
               tftest.field_value(particles, "Time"))
        if tftest.field_value(particles, "Lagging") == 0:
            return


for updates, particles, share, t in followed(parted, T, edited_core, "parts"):
    done = updates // FRAME  # parts at the frame
    if tftest.field_value(particles, "Lagging") == 0:
        break
    check(abs(share - max(done, 1) / 3.0) < 1e-12, "parts, update %d: ParticleShare %s"
          % (updates, share))
    if done == 0:  # the first part on its way, at its frame
        check(t == times[updates], "parts, update %d: Time %s" % (updates, t))
        check(all(int(i) % 3 == 0 for i in ids_of(particles)), "the first part: ids mod 3")
    else:  # the parts done, at the requested time: the whole run's particles of those parts
        check(t == T, "parts, update %d: the parts done must be at t = %s, got %s" % (updates, T, t))
        got_points, got_ids = tftest.points_of(particles), ids_of(particles)
        want_points, want_ids = subset(edited_particles, lambda i: i % 3 < done)
        check(np.array_equal(got_ids, want_ids), "parts, update %d: the ids of %d parts" % (updates, done))
        check(np.array_equal(got_points, want_points),
              "parts, update %d: the parts' particles must be the whole run's" % updates)
print("parts: %d updates" % updates, flush=True)
check(updates == 3 * FRAME, "parts: %d updates, expected %d (one frame each)" % (updates, 3 * FRAME))
check(share == 1.0 and t == T, "parts: complete: share %s, Time %s" % (share, t))
same_particles(particles, edited_particles, "in parts, complete")
check(not errors.errors, "parts are no error:\n" + errors.text())
# Another time asked for while the parts run (a time step, the animation playing).
# An earlier time that no part has passed: the parts aim at it.
moved = Tornado(SceneFile=SCENE)
moved.ParticleTimeBudget = 1e-9
moved.ParticleParts = 3
core, particles = outputs(moved, T)
check(tftest.field_value(particles, "ParticleShare") == 1.0 / 3.0, "moved: in parts first")
EARLIER = FRAME - 2
core, particles = outputs(moved, times[EARLIER])
check(tftest.field_value(particles, "ParticleShare") == 1.0 / 3.0 and
      tftest.field_value(particles, "Time") == times[2] and
      tftest.field_value(particles, "Lagging") == 1,
      "an earlier time no part has passed: the parts go on (share %s, Time %s)"
      % (tftest.field_value(particles, "ParticleShare"), tftest.field_value(particles, "Time")))
# A later time: the parts go on to their frame (now EARLIER), the whole run they make then on
# to T; ParticleProgress grows on the way; the end is the fresh source's, bit for bit.
whole_at_parts_frame = False
for updates, particles, share, t in followed(moved, T, fresh_core, "moved"):
    check(t <= times[EARLIER] or share == 1.0,
          "moved, update %d: the parts past their frame (Time %s, share %s)" % (updates, t, share))
    if updates == 1:
        check(share == 1.0 / 3.0 and t == times[3],
              "a later time: the parts go on (share %s, Time %s)" % (share, t))
    if share == 1.0 and t == times[EARLIER]:
        whole_at_parts_frame = True
check(whole_at_parts_frame, "moved: the parts' whole run was never shown at their frame")
check(t == T, "moved: complete at Time %s, not T" % t)
same_particles(particles, fresh_particles, "moved: the parts, then the whole run to T")
Delete(moved)
# An earlier time that a part has passed: the parts end, the run goes on whole from t = 0, one
# frame an update, and that run is not split again.
passed = Tornado(SceneFile=SCENE)
passed.ParticleTimeBudget = 1e-9
passed.ParticleParts = 3
for k in range(FRAME):
    if k > 0:
        passed.InvokeCommand("ResumeParticles")
    core, particles = outputs(passed, T)
check(tftest.field_value(particles, "ParticleShare") == 1.0 / 3.0 and
      tftest.field_value(particles, "Time") == T, "passed: the first part at T")
core, particles = outputs(passed, times[FRAME - 1])
check(tftest.field_value(particles, "ParticleShare") == 1.0 and
      tftest.field_value(particles, "Time") == times[1] and
      tftest.field_value(particles, "Lagging") == 1,
      "an earlier time a part has passed: the whole run at frame 1 (share %s, Time %s)"
      % (tftest.field_value(particles, "ParticleShare"), tftest.field_value(particles, "Time")))
core, particles = outputs(passed, T)
check(tftest.field_value(particles, "ParticleShare") == 1.0 and
      tftest.field_value(particles, "Time") == times[2],
      "after the parts ended no more parts for that run")
Delete(passed)
# The parts' checkpoints become the whole run's: back to frame 11 after parts to frame 12, the
# run starts from its checkpoint of frame 10 (one frame: at the time in one update), not t = 0.
LATE = 12
late = Tornado(SceneFile=SCENE)
late.ParticleTimeBudget = 1e-9
late.ParticleParts = 2
fresh_core, fresh_back = outputs(fresh, times[LATE - 1])
for k in range(4 * LATE):
    if k > 0:
        late.InvokeCommand("ResumeParticles")
    core, particles = outputs(late, times[LATE])
    if tftest.field_value(particles, "Lagging") == 0:
        break
check(tftest.field_value(particles, "Lagging") == 0, "late: the parts did not finish")
core, particles = outputs(late, times[LATE - 1])
check(tftest.field_value(particles, "Time") == times[LATE - 1] and
      tftest.field_value(particles, "Lagging") == 0,
      "back after the parts: not from the checkpoint of frame 10 (Time %s, Lagging %s)"
      % (tftest.field_value(particles, "Time"), tftest.field_value(particles, "Lagging")))
same_particles(particles, fresh_back, "back after the parts, from their checkpoint")
Delete(late)
# A cap that binds before the frame: no parts, one frame an update.
capped_scene = tftest.derived_scene("responsive_capped.json", {
    "core.segments": 32, "particles.per_step": 20, "particles.max": 100})
capped = Tornado(SceneFile=capped_scene)
capped.ParticleTimeBudget = 1e-9
capped.ParticleParts = 3
core, particles = outputs(capped, T)
check(tftest.field_value(particles, "Time") == times[1] and
      tftest.field_value(particles, "ParticleShare") == 1.0,
      "a binding cap: the run whole, frame 1 first (Time %s, share %s)"
      % (tftest.field_value(particles, "Time"), tftest.field_value(particles, "ParticleShare")))
Delete(capped)
Delete(parted)
Delete(edited)
Delete(fresh)
tftest.finish()
