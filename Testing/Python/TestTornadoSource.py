"""pvpython test of the Tornado source (theory.md §2, §6, §7).

Part 1, the scene file: Tornado(SceneFile=Data/scenes/default.json) announces frames ×
frame_interval as its time steps; stepping forward through several of them (up to 1 s; the
late frames, to the last one, with a copy of the scene without particles, which is first
checked to give the same core), the Core has
segments + 1 points at t = 0 and stays within the remesh band later, carries every array of
theory.md §6 with the right components and finite values, and field data Time (the requested
time), Circulation (the scene's) and CoreRadius (core_radius_fraction × initial length); the
core moves (the base stays on z = 0, the tethered top moves with the wind only); stepping on
from the cache gives the same core as a fresh run straight to that time, and going back to
t = 0 restarts.

Part 2, the properties (no scene file, ParticlesPerStep = 0): the defaults give Segments + 1
points and TimestepValues from Frames × FrameInterval; a static core (CoreSelfAdvection = 0) with a wind
translates every vertex by wind × t; the velocity is linear in Circulation and shifts by the
wind; Segments and Interpolation take effect.
"""
import os
import sys
import time as time_module

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
from paraview.simple import *  # noqa: E402,F401,F403

import tftest  # noqa: E402
from tftest import check, close  # noqa: E402

tftest.load_plugin(globals())

# Segment lengths stay within [mergeBelow, splitAbove] × target (Kernels/Core/Filament.h).
BAND = (0.5, 1.5)


def check_core(core, label, time, circulation, core_radius):
    """Checks theory.md §6 on one Core output; returns its points."""
    n = core.GetNumberOfPoints()
    check(n >= 2, "%s: %d points" % (label, n))
    check(core.GetNumberOfLines() == 1,
          "%s: %d lines, expected one polyline" % (label, core.GetNumberOfLines()))
    if core.GetNumberOfLines() == 1:
        check(core.GetCell(0).GetNumberOfPoints() == n,
              "%s: the polyline does not run through all %d points" % (label, n))
    pd = core.GetPointData()
    for name, components in tftest.CORE_POINT_ARRAYS.items():
        array = pd.GetArray(name)
        if not check(array is not None, "%s: point array %s missing" % (label, name)):
            continue
        check(array.GetNumberOfComponents() == components,
              "%s: %s has %d components, expected %d"
              % (label, name, array.GetNumberOfComponents(), components))
        check(array.GetNumberOfTuples() == n,
              "%s: %s has %d tuples for %d points" % (label, name, array.GetNumberOfTuples(), n))
        values = tftest.array_of(pd, name)
        check(np.all(np.isfinite(values)), "%s: %s has non-finite values" % (label, name))
    for name in tftest.CORE_FIELD_ARRAYS:
        check(tftest.field_value(core, name) is not None,
              "%s: field data %s missing" % (label, name))

    t = tftest.field_value(core, "Time")
    if t is not None:
        check(close(t, time, 1e-9), "%s: field data Time = %r, requested %r" % (label, t, time))
    g = tftest.field_value(core, "Circulation")
    if g is not None:
        check(close(g, circulation, 1e-9 * abs(circulation)),
              "%s: CoreCirculation = %r, scene says %r" % (label, g, circulation))
    a = tftest.field_value(core, "CoreRadius")
    if a is not None:
        check(close(a, core_radius, 1e-9 * core_radius),
              "%s: CoreRadius = %r, expected 0.0005 x initial length = %r"
              % (label, a, core_radius))

    p = tftest.points_of(core)
    check(np.all(np.isfinite(p)), "%s: non-finite vertices" % label)

    # The frame: unit, orthogonal, right-handed (B = T x N).
    T, N, B = (tftest.array_of(pd, k) for k in ("Tangent", "Normal", "Binormal"))
    if T is not None and N is not None and B is not None:
        for name, v in (("Tangent", T), ("Normal", N), ("Binormal", B)):
            check(np.allclose(np.linalg.norm(v, axis=1), 1.0, atol=1e-6),
                  "%s: %s is not of unit length" % (label, name))
        check(np.allclose(np.einsum("ij,ij->i", T, N), 0.0, atol=1e-6),
              "%s: Tangent and Normal are not orthogonal" % label)
        check(np.allclose(np.cross(T, N), B, atol=1e-6),
              "%s: Binormal is not Tangent x Normal" % label)
        # The tangent follows the polyline (base to top).
        seg = np.diff(p, axis=0)
        seg /= np.linalg.norm(seg, axis=1)[:, None]
        check(np.all(np.einsum("ij,ij->i", T[:-1], seg) > 0.5),
              "%s: Tangent does not point along the core, base to top" % label)
    s = tftest.array_of(pd, "ArcLength")
    if s is not None and len(s) == len(p):
        lengths = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
        check(np.allclose(s, lengths, rtol=1e-9, atol=1e-6),
              "%s: ArcLength is not the cumulative polyline length" % label)
    k = tftest.array_of(pd, "Curvature")
    if k is not None:
        check(np.all(k >= 0.0), "%s: negative Curvature" % label)
    return p


def scene_file_part():
    scene = tftest.load_scene(tftest.DEFAULT_SCENE)
    frames = scene["time"]["frames"]
    interval = scene["time"]["frame_interval"]
    segments = scene["core"]["segments"]
    circulation = scene["core"]["circulation"]
    fraction = scene["core"].get("core_radius_fraction", 0.0005)
    wind = np.array(scene["core"]["wind"], dtype=float)

    t = Tornado(SceneFile=tftest.DEFAULT_SCENE)
    errors = tftest.ErrorCapture(t)
    steps = list(t.TimestepValues)
    check(len(steps) == frames, "TimestepValues: %d values, scene has %d frames"
          % (len(steps), frames))
    check(all(close(v, k * interval, 1e-12) for k, v in enumerate(steps)),
          "TimestepValues are not k x frame_interval: %r ..." % steps[:4])

    core = tftest.fetch(t, 0.0)
    n0 = core.GetNumberOfPoints()
    check(n0 == segments + 1, "t = 0: %d points, expected segments + 1 = %d" % (n0, segments + 1))
    p_initial = tftest.points_of(core)
    length0 = tftest.polyline_length(p_initial)
    core_radius = fraction * length0
    target = length0 / segments
    check_core(core, "t = 0", 0.0, circulation, core_radius)
    check(np.allclose(np.linalg.norm(np.diff(p_initial, axis=0), axis=1), target, rtol=1e-3),
          "t = 0: the core is not resampled into equal segments")
    check(close(p_initial[0][2], 0.0, 1e-9), "t = 0: base z = %r, not on the ground"
          % p_initial[0][2])

    # Forward through several frames: each continues from the cached state.
    results = {}
    for frame in (1, 5, 12, 25):
        print("default scene: frame %d" % frame, flush=True)
        results[frame] = check_frame(t, steps, frame, p_initial, wind, circulation, core_radius,
                                     target, "default scene")
    check(not errors.errors, "errors on a good scene:\n" + errors.text())

    # A fresh run straight to a frame gives the core reached step by step.
    direct = Tornado(SceneFile=tftest.DEFAULT_SCENE)
    p = tftest.points_of(tftest.fetch(direct, steps[12]))
    check(p.shape == results[12].shape and np.allclose(p, results[12], rtol=0, atol=1e-9 * length0),
          "frame 12 reached step by step differs from a direct run")
    Delete(direct)

    # Back to t = 0: the run restarts from the initial core.
    p = tftest.points_of(tftest.fetch(t, 0.0))
    check(p.shape == p_initial.shape and np.array_equal(p, p_initial),
          "going back to t = 0 does not give the initial core")
    Delete(t)

    # Late frames: the same scene without particles (they do not act back on the core, and
    # their cost grows with their number), checked to give the very same core first.
    path = tftest.derived_scene("default_no_particles.json", {"particles.per_step": 0})
    u = Tornado(SceneFile=path)
    errors = tftest.ErrorCapture(u)
    p = tftest.points_of(tftest.fetch(u, steps[25]))
    check(p.shape == results[25].shape and np.allclose(p, results[25], rtol=0, atol=1e-9 * length0),
          "without particles the core differs at frame 25: particles act back on the core?")
    late = None
    for frame in (75, frames - 1):
        print("default scene without particles: frame %d" % frame, flush=True)
        late = check_frame(u, steps, frame, p_initial, wind, circulation, core_radius, target,
                           "default scene, no particles")
    time = steps[frames - 1]
    base_moved = np.linalg.norm(late[0] - p_initial[0])
    check(base_moved > 1.0, "the base moved only %.3g m in %g s" % (base_moved, time))
    # Self-advection: the core bends, it does not only translate with the wind.
    translated = p_initial + wind * time
    if len(late) == len(translated):
        bend = np.max(np.linalg.norm(late - translated, axis=1))
    else:
        bend = float("inf")  # remeshed: it certainly did not just translate
    check(bend > 1.0, "the core only translated with the wind (largest deviation %.3g m)" % bend)
    check(not errors.errors, "errors on a good scene:\n" + errors.text())
    Delete(u)


def check_frame(t, steps, frame, p_initial, wind, circulation, core_radius, target, scene):
    """Updates `t` to `frame` and checks the Core there; returns its points."""
    time = steps[frame]
    core = tftest.fetch(t, time)
    label = "%s, frame %d (t = %g s)" % (scene, frame, time)
    p = check_core(core, label, time, circulation, core_radius)
    if len(p) < 2:
        return p
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    check(seg.min() >= BAND[0] * target * (1 - 1e-9) and seg.max() <= BAND[1] * target * (1 + 1e-9),
          "%s: segment lengths %.3g..%.3g m outside the remesh band [%.3g, %.3g] m"
          % (label, seg.min(), seg.max(), BAND[0] * target, BAND[1] * target))
    length = tftest.polyline_length(p)
    check(length / (BAND[1] * target) - 1e-9 <= len(p) - 1 <= length / (BAND[0] * target) + 1e-9,
          "%s: %d points for a %.1f m core, outside the remesh band" % (label, len(p), length))
    check(close(p[0][2], 0.0, 1e-6), "%s: base z = %r, off the ground" % (label, p[0][2]))
    # The tethered top moves with the wind only.
    expected_top = p_initial[-1] + wind * time
    check(np.allclose(p[-1], expected_top, atol=1e-6 * tftest.polyline_length(p_initial)),
          "%s: tethered top at %r, expected initial + wind x t = %r"
          % (label, p[-1].tolist(), expected_top.tolist()))
    if frame > 0:
        moved = np.abs(p[0] - p_initial[0]).max()
        check(moved > 0.0, "%s: the base has not moved" % label)
    return p


def properties_part():
    # Default properties: the source works without a scene file. No particles: they do not
    # act back on the core, and they cost.
    t = Tornado()
    errors = tftest.ErrorCapture(t)
    if t.GetProperty("ParticlesPerStep") is not None:
        t.SetPropertyWithName("ParticlesPerStep", 0)
    if t.GetProperty("ParticlesCondensationPerStep") is not None:
        t.SetPropertyWithName("ParticlesCondensationPerStep", 0)
    # Still air and Γ = 1000 m²/s, so that the velocity below is linear in Γ alone.
    t.CoreCirculation = 1000.0
    t.CoreWind = [0.0, 0.0, 0.0]
    check(t.SceneFile in ("", None), "SceneFile defaults to %r" % t.SceneFile)
    steps = list(t.TimestepValues)
    frames = t.TimeFrames
    check(len(steps) == frames and close(steps[-1], (frames - 1) * t.TimeFrameInterval, 1e-12),
          "properties: TimestepValues do not follow Frames x FrameInterval")
    core = tftest.fetch(t, 0.0)
    segments = t.CoreSegments
    check(core.GetNumberOfPoints() == segments + 1,
          "properties: %d points, expected Segments + 1 = %d"
          % (core.GetNumberOfPoints(), segments + 1))
    p0 = tftest.points_of(core)
    length0 = tftest.polyline_length(p0)
    check_core(core, "properties, t = 0", 0.0, t.CoreCirculation, t.CoreRadiusFraction * length0)
    v1 = tftest.array_of(core.GetPointData(), "Velocity")

    # Velocity is linear in the circulation (wind 0): doubling Γ doubles it, its sign flips it.
    t.CoreCirculation = 2 * t.CoreCirculation
    core = tftest.fetch(t, 0.0)
    check(close(tftest.field_value(core, "Circulation"), 2000.0, 1e-9),
          "properties: Circulation field data does not follow the property")
    v2 = tftest.array_of(core.GetPointData(), "Velocity")
    check(np.allclose(v2, 2 * v1, rtol=1e-9, atol=1e-9 * np.abs(v1).max()),
          "properties: doubling Circulation does not double the velocity")
    t.CoreCirculation = -1000.0
    v3 = tftest.array_of(tftest.fetch(t, 0.0).GetPointData(), "Velocity")
    check(np.allclose(v3, -v1, rtol=1e-9, atol=1e-9 * np.abs(v1).max()),
          "properties: flipping the sign of Circulation does not flip the velocity")
    t.CoreCirculation = 1000.0

    # The wind adds to every vertex's velocity.
    wind = np.array([6.0, -4.0, 0.0])
    t.CoreWind = wind.tolist()
    v4 = tftest.array_of(tftest.fetch(t, 0.0).GetPointData(), "Velocity")
    check(np.allclose(v4 - v1, wind, atol=1e-9 * np.abs(v1).max()),
          "properties: Wind does not add the wind to the velocity")

    # Static core: every vertex translates by wind × t, exactly (RK4 of a constant).
    t.CoreSelfAdvection = 0
    time = steps[50]
    core = tftest.fetch(t, time)
    p = tftest.points_of(core)
    check(p.shape == p0.shape and np.allclose(p, p0 + wind * time, rtol=0, atol=1e-9 * length0),
          "properties: CoreSelfAdvection = 0 does not translate the core by wind x t (largest "
          "deviation %s m)" % (np.abs(p - (p0 + wind * time)).max() if p.shape == p0.shape else "?"))
    v = tftest.array_of(core.GetPointData(), "Velocity")
    check(v is not None and np.allclose(v, wind, rtol=0, atol=1e-12),
          "properties: a static core's Velocity is not the wind")
    check_core(core, "properties, static, t = %g" % time, time, 1000.0,
               t.CoreRadiusFraction * length0)

    # Self-advection back on: the same core no longer just translates.
    t.CoreSelfAdvection = 1
    p = tftest.points_of(tftest.fetch(t, time))
    check(p.shape != p0.shape or np.abs(p - (p0 + wind * time)).max() > 1e-3,
          "properties: CoreSelfAdvection = 1 gives the static core")

    # Segments and Interpolation.
    t.CoreWind = [0.0, 0.0, 0.0]
    t.CoreSegments = 32
    core = tftest.fetch(t, 0.0)
    check(core.GetNumberOfPoints() == 33,
          "properties: CoreSegments = 32 gives %d points" % core.GetNumberOfPoints())
    t.CoreInterpolation = "polyline"
    t.CorePoints = [0, 0, 0, 0, 0, 400, 300, 0, 400]
    core = tftest.fetch(t, 0.0)
    p = tftest.points_of(core)
    on_polyline = [(abs(q[0]) < 1e-9 and q[2] <= 400 + 1e-9) or abs(q[2] - 400) < 1e-9 for q in p]
    check(len(p) == 33 and all(on_polyline),
          "properties: CoreInterpolation = polyline does not resample the control polyline")
    check(not errors.errors, "errors on good properties:\n" + errors.text())
    Delete(t)


for part in (scene_file_part, properties_part):
    started = time_module.time()
    part()
    print("%s: %.1f s" % (part.__name__, time_module.time() - started), flush=True)
tftest.finish()
