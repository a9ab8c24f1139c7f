"""pvpython test of the Tornado source on bad input (theory.md §7.1: an error that names the key).

For each bad property value and each bad scene file: updating the source does not crash, the
Core output is empty (0 points), and the vtkErrorMacro message — captured with an ErrorEvent
observer on the algorithm (tftest.ErrorCapture) — names the scene key (and, for a property,
the property). Then the value is fixed on the same proxy and the source works again, with no
further error.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from paraview.simple import *  # noqa: E402,F401,F403

import tftest  # noqa: E402
from tftest import check  # noqa: E402

tftest.load_plugin(globals())

NAN = float("nan")
INF = float("inf")


def expect_error(t, errors, label, *needles):
    """Updates `t` (at t = 0.2 s, a later frame) and checks the failure."""
    errors.clear()
    core = tftest.fetch(t, 0.2)
    check(core.GetNumberOfPoints() == 0,
          "%s: the Core has %d points, expected an empty output" % (label, core.GetNumberOfPoints()))
    text = errors.text()
    if check(errors.errors, "%s: no error reported" % label):
        print("%s -> %s" % (label, errors.errors[0].strip().splitlines()[-1]), flush=True)
    for needle in needles:
        check(needle in text, "%s: the error does not name %r:\n%s" % (label, needle, text))


def expect_working(t, errors, label, points=None):
    errors.clear()
    core = tftest.fetch(t, 0.2)
    n = core.GetNumberOfPoints()
    check(n >= 2 if points is None else n == points,
          "%s: after the fix the Core has %d points" % (label, n))
    check(not errors.errors, "%s: errors after the fix:\n%s" % (label, errors.text()))
    check(tftest.field_value(core, "Time") is not None, "%s: no field data Time after the fix" % label)


def set_property(t, name, value):
    # By the XML name (the Python attribute has the same name: labels match the names).
    t.SetPropertyWithName(name, value)


def property_cases():
    t = Tornado()
    errors = tftest.ErrorCapture(t)
    expect_working(t, errors, "default properties", t.CoreSegments + 1)
    default_points = [0, 0, 0, 60, 0, 300, 200, 40, 650, 260, 80, 1000]
    default_keyframes = [0, 0, 40, 0, 250, 60, 0, 600, 110, 0, 1000, 180]
    cases = [
        # (label, property, bad value, good value, what the message must name)
        ("CoreCirculation = 0", "CoreCirculation", 0.0, 1000.0, ["core.circulation", "CoreCirculation"]),
        ("CoreSegments = 1", "CoreSegments", 1, 64, ["core.segments", "CoreSegments"]),
        ("TimeStep = -1", "TimeStep", -1.0, 0.001, ["time.dt", "TimeStep"]),
        ("CorePoints with one point", "CorePoints", [0, 0, 0], default_points,
         ["core.points", "CorePoints"]),
        ("CorePoints with coincident consecutive points", "CorePoints",
         [0, 0, 0, 60, 0, 300, 60, 0, 300, 260, 80, 1000], default_points,
         ["core.points", "CorePoints"]),
        ("FrameInterval not a multiple of Dt", "TimeFrameInterval", 0.0405, 0.04,
         ["time.frame_interval", "TimeFrameInterval"]),
        ("CoreRadiusFraction = 0", "CoreRadiusFraction", 0.0, 0.0005,
         ["core.core_radius_fraction", "CoreRadiusFraction"]),
        ("TimeFrames = 0", "TimeFrames", 0, 100, ["time.frames", "TimeFrames"]),
        ("TerrainNormal = 0", "TerrainNormal", [0, 0, 0], [0, 0, 1],
         ["terrain.normal", "TerrainNormal"]),
        # Every class of bad input (Documentation/reliability.md): NaN and inf anywhere, zero or
        # negative radii, profile z and keyframe order, the particle memory cap
        ("CoreCirculation = nan", "CoreCirculation", NAN, 1000.0, ["core.circulation", "CoreCirculation"]),
        ("TimeStep = inf", "TimeStep", INF, 0.001, ["time.dt", "TimeStep"]),
        ("Wind with a NaN", "CoreWind", [NAN, 0, 0], [0, 0, 0], ["core.wind[0]", "CoreWind"]),
        ("CorePoints with an inf", "CorePoints",
         [0, 0, 0, 60, 0, INF, 200, 40, 650, 260, 80, 1000], default_points,
         ["core.points[1]", "finite", "CorePoints"]),
        ("TerrainPoint with a NaN", "TerrainPoint", [0, 0, NAN], [0, 0, 0],
         ["terrain.point", "finite", "TerrainPoint"]),
        ("FunnelAlpha = -inf", "FunnelAlpha", -INF, 50.0, ["funnel.alpha", "FunnelAlpha"]),
        ("ParticlesLifetime = nan", "ParticlesLifetime", NAN, 30.0,
         ["particles.lifetime", "ParticlesLifetime"]),
        ("CoreRadiusFraction < 0", "CoreRadiusFraction", -0.001, 0.0005,
         ["core.core_radius_fraction", "(0, 0.05]", "CoreRadiusFraction"]),
        ("Keyframes with r = 0", "FunnelKeyframes", [0, 0, 40, 0, 250, 0, 0, 600, 110, 0, 1000, 180],
         default_keyframes, ["funnel.keyframes[0].profile[1].r", "(0, inf)", "FunnelKeyframes"]),
        ("Keyframes with a NaN radius", "FunnelKeyframes",
         [0, 0, 40, 0, 250, NAN, 0, 600, 110, 0, 1000, 180], default_keyframes,
         ["funnel.keyframes[0].profile[1].r", "FunnelKeyframes"]),
        ("Keyframes with z not increasing", "FunnelKeyframes",
         [0, 0, 40, 0, 600, 60, 0, 250, 110, 0, 1000, 180], default_keyframes,
         ["funnel.keyframes[0].profile[2].z", "strictly increasing", "FunnelKeyframes"]),
        ("Keyframes out of order in time", "FunnelKeyframes",
         [0, 0, 40, 0, 1000, 180, 5, 0, 40, 5, 1000, 180, 2, 0, 40, 2, 1000, 180],
         default_keyframes, ["funnel.keyframes[2].time", "strictly increasing", "FunnelKeyframes"]),
        ("Keyframes empty", "FunnelKeyframes", [], default_keyframes,
         ["funnel.keyframes", "at least 1", "FunnelKeyframes"]),
        ("CorePoints empty", "CorePoints", [], default_points, ["core.points", "CorePoints"]),
        ("Wind keyframes out of order in time", "CoreWindKeyframes",
         [1.0, 5, 0, 0, 0.5, 8, 0, 0], [],
         ["core.wind[1].time", "strictly increasing", "CoreWindKeyframes"]),
        ("Wind keyframe above 1000 m/s", "CoreWindKeyframes", [0.0, 5, 2000, 0], [],
         ["core.wind[0].wind[1]", "[-1000, 1000]", "CoreWindKeyframes"]),
        ("ParticlesMax above the memory cap", "ParticlesMax", 100000000, 150000,
         ["particles.max", "memory cap of 8 GiB", "[0, 48806446]", "ParticlesMax"]),
        # The terrain properties
        ("TerrainType heightfield without a file", "TerrainType", 1, 0,
         ["terrain.file", "required for a heightfield", "TerrainFile"]),
        ("TerrainCollision = 2", "TerrainCollision", 2, 0, ["terrain.collision", "TerrainCollision"]),
        ("TerrainType = 5", "TerrainType", 5, 0, ["terrain.type", "TerrainType"]),
        # Responsive editing's properties (not scene keys)
        ("ParticleTimeBudget = -1", "ParticleTimeBudget", -1.0, 0.0,
         ["[0, 1e9]", "ParticleTimeBudget"]),
        ("ParticleTimeBudget = nan", "ParticleTimeBudget", NAN, 0.0,
         ["[0, 1e9]", "ParticleTimeBudget"]),
        ("ParticleParts = 65", "ParticleParts", 65, 0, ["[0, 64]", "ParticleParts"]),
        ("ParticleParts = -1", "ParticleParts", -1, 0, ["[0, 64]", "ParticleParts"]),
    ]
    for label, name, bad, good, needles in cases:
        set_property(t, name, bad)
        expect_error(t, errors, label, *needles)
        set_property(t, name, good)
        expect_working(t, errors, label + ", fixed")
    # A dt too large for the core's stability (a strong, finely resolved core): the message
    # names the parameter, its allowed range and the criterion's numbers.
    set_property(t, "CoreCirculation", 1e5)
    set_property(t, "CoreSegments", 128)
    set_property(t, "TimeStep", 0.004)
    expect_error(t, errors, "Dt above the stability limit", "time.dt", "TimeStep",
                 "too large for the core's stability", "allowed range (0, ", "RK4 needs w dt <= 4")
    set_property(t, "TimeStep", 0.001)
    expect_working(t, errors, "Dt above the stability limit, fixed")
    set_property(t, "CoreCirculation", 1000.0)
    set_property(t, "CoreSegments", 64)
    expect_working(t, errors, "default properties again", 65)
    Delete(t)


def scene_file_cases():
    bad = tftest.BAD_SCENES
    cases = [
        ("bad_unknown_key.json", ["core.vorticity_boost"]),
        ("bad_wrong_type.json", ["core.segments", "integer"]),
        ("bad_out_of_range.json", ["core.core_radius_fraction", "0.05"]),
        ("bad_one_point.json", ["core.points", "at least 2"]),
        ("bad_coincident.json", ["core.points[2]", "core.points[1]"]),
        ("bad_truncated.json", ["bad_truncated.json", "JSON"]),
        ("no_such_scene.json", ["no_such_scene.json"]),
        # A case per class of bad input (Testing/Data/scenes/bad_*.json)
        ("bad_nan.json", ["not valid JSON", "core.circulation"]),
        ("bad_inf.json", ["number overflow", "time.dt"]),
        ("bad_radius.json", ["funnel.keyframes[0].profile[1].r", "(0, inf)"]),
        ("bad_circulation.json", ["core.circulation", ", not 0"]),
        ("bad_dt.json", ["time.dt", "(0, 1]"]),
        ("bad_profile_z.json", ["funnel.keyframes[0].profile[2].z", "strictly increasing"]),
        ("bad_keyframe_order.json", ["funnel.keyframes[2].time", "strictly increasing"]),
        ("bad_huge_particles.json", ["particles.max", "memory cap of 8 GiB"]),
        ("bad_unstable_dt.json", ["bad_unstable_dt.json", "time.dt", "too large for the core's stability",
                                  "allowed range (0, 0.00128] s"]),
        ("bad_empty.json", ["bad_empty.json", "cannot be read"]),
        ("bad_empty_points.json", ["core.points", "at least 2"]),
        (".", ["cannot be read"]),  # a folder given as the scene file
    ]
    t = Tornado(SceneFile=tftest.DEFAULT_SCENE)
    errors = tftest.ErrorCapture(t)
    expect_working(t, errors, "default scene")
    for name, needles in cases:
        path = os.path.join(bad, name)
        check(name.startswith("no_such") or name == "." or os.path.isfile(path),
              "test data missing: " + path)
        t.SceneFile = path
        expect_error(t, errors, name, *needles)
        check(len(t.TimestepValues) == 0,
              "%s: the source still announces %d time steps" % (name, len(t.TimestepValues)))
        t.SceneFile = tftest.DEFAULT_SCENE
        expect_working(t, errors, name + ", back to the default scene")
    # A valid scene whose filament blows up during the run: the update fails with the error
    # (the time steps are announced: the scene itself is valid), the next scene works.
    t.SceneFile = os.path.join(bad, "bad_blowup.json")
    expect_error(t, errors, "bad_blowup.json", "core: the filament blew up at t = ")
    t.SceneFile = tftest.DEFAULT_SCENE
    expect_working(t, errors, "bad_blowup.json, back to the default scene")
    # A bad scene file on a fresh source: the first update already fails cleanly.
    u = Tornado(SceneFile=os.path.join(bad, "bad_truncated.json"))
    errors_u = tftest.ErrorCapture(u)
    expect_error(u, errors_u, "fresh source on bad_truncated.json", "bad_truncated.json")
    Delete(u)
    Delete(t)


property_cases()
scene_file_cases()
tftest.finish()
