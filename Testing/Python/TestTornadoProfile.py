"""The funnel profile in pvpython: the Keyframes table, the preset menu and the
Profile output (a vtkTable for a Line Chart View).

Known answers: the natural spline through the collinear points of the "cone" preset is the
line itself, so the current profile is r = r0 (1 + 2 z / h) exactly (to round-off) on [0, h];
"cylinder" is r = r0; the "hourglass" preset's waist is the minimum of
g(s) = 1 + 0.5 s - 0.65 sin(pi s), g = 0.5804 at s = 0.4213 (to the spline's accuracy, 1 %).
The table has an ArcLength column, one radius column per keyframe ("Radius keyframe i
(t = ... s)") and "Radius" (the current profile); two keyframes in the
Keyframes table give two keyframe columns, and halfway between them (t = 1 s of 0 and 2 s)
the current profile lies between the two. Bad preset values are rejected with messages that
name the property (ProfilePreset, PresetHeight, PresetBaseRadius).
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
from paraview.simple import *  # noqa: E402,F401,F403

import tftest  # noqa: E402
from tftest import check  # noqa: E402

tftest.load_plugin(globals())


def profile_table(t, time=0.0):
    t.UpdatePipeline(time)
    table = servermanager.Fetch(t, idx=4)
    columns = {}
    for i in range(table.GetNumberOfColumns()):
        columns[table.GetColumnName(i)] = tftest.array_of(table.GetRowData(), table.GetColumnName(i))
    return columns


t = Tornado()
errors = tftest.ErrorCapture(t)
t.ParticlesPerStep = 0
t.ParticlesCondensationPerStep = 0
t.TimeFrames = 60

# Presets, against their closed forms.
t.FunnelProfilePreset = "cone"
t.FunnelPresetHeight = 800.0
t.FunnelPresetBaseRadius = 30.0
cols = profile_table(t)
z, r = cols.get("ArcLength"), cols.get("Radius")
check(z is not None and r is not None, "Profile table lacks ArcLength / Radius: %r" % list(cols))
if z is not None and r is not None:
    inside = z <= 800.0
    check(np.allclose(r[inside], 30.0 * (1 + 2 * z[inside] / 800.0), rtol=1e-12, atol=1e-9),
          "cone preset: r(z) is not r0 (1 + 2 z / h)")
    check(len([c for c in cols if c.startswith("Radius keyframe")]) == 1,
          "a preset is one keyframe: columns %r" % list(cols))

t.FunnelProfilePreset = "cylinder"
cols = profile_table(t)
check(np.allclose(cols["Radius"], 30.0, rtol=1e-12), "cylinder preset: r is not r0 everywhere")

t.FunnelProfilePreset = "hourglass"
t.FunnelPresetHeight = 1000.0
t.FunnelPresetBaseRadius = 100.0
cols = profile_table(t)
z, r = cols["ArcLength"], cols["Radius"]
waist = float(r.min())
z_waist = float(z[np.argmin(r)])
check(abs(waist / 100.0 - 0.5804) < 0.01 * 0.5804,
      "hourglass preset: waist r = %.4g m, expected 0.5804 r0 = 58.04 m" % waist)
check(abs(z_waist / 1000.0 - 0.4213) < 0.03,
      "hourglass preset: waist at z = %.4g m, expected 0.4213 h" % z_waist)

for name in ("v", "wedge", "c_shape", "shtern"):
    t.FunnelProfilePreset = name
    cols = profile_table(t)
    check(np.all(np.isfinite(cols["Radius"])) and cols["Radius"].min() > 0,
          "%s preset: a bad profile" % name)
    check(abs(cols["Radius"][0] - 100.0) < 1e-9,
          "%s preset: r(0) = %r, expected Preset Base Radius" % (name, cols["Radius"][0]))
check(not errors.errors, "presets: errors:\n" + errors.text())

# The Keyframes table: two keyframes, blended in time.
t.FunnelProfilePreset = "keyframes"
t.FunnelKeyframes = [0, 0, 20, 0, 1000, 60,
               2.0, 0, 100, 2.0, 1000, 300]
cols = profile_table(t, 1.0)
keyframe_columns = sorted(c for c in cols if c.startswith("Radius keyframe"))
check(len(keyframe_columns) == 2, "two keyframes: columns %r" % list(cols))
if len(keyframe_columns) == 2:
    a, b, c = cols[keyframe_columns[0]], cols[keyframe_columns[1]], cols["Radius"]
    check(np.allclose(a, 20 + 40 * cols["ArcLength"] / 1000.0, rtol=1e-12),
          "keyframe 0 is not the straight line through its two points")
    check(np.all(c > a) and np.all(c < b), "at t = 1 s the profile is not between the keyframes")
check(not errors.errors, "keyframes: errors:\n" + errors.text())

# Bad preset values: an error naming the property, an empty output; fixed, it works again.
for prop, bad, good, needles in (("FunnelPresetHeight", 0.0, 1000.0, ["FunnelPresetHeight", "preset.height"]),
                                 ("FunnelPresetBaseRadius", -5.0, 40.0,
                                  ["FunnelPresetBaseRadius", "preset.base_radius"]),
                                 ("FunnelPresetHeight", float("nan"), 1000.0, ["FunnelPresetHeight"]),
                                 ("FunnelProfilePreset", 9, 1, ["FunnelProfilePreset"])):
    t.FunnelProfilePreset = 1
    t.SetPropertyWithName(prop, bad)
    errors.clear()
    core = tftest.fetch(t, 0.2)
    check(core.GetNumberOfPoints() == 0, "%s = %r: the Core is not empty" % (prop, bad))
    for needle in needles:
        check(any(needle in e for e in errors.errors),
              "%s = %r: the error does not name %s: %r" % (prop, bad, needle, errors.errors))
    t.SetPropertyWithName(prop, good)
    errors.clear()
    check(tftest.fetch(t, 0.2).GetNumberOfPoints() > 0 and not errors.errors,
          "%s fixed: the source does not work again: %r" % (prop, errors.errors))
Delete(t)
tftest.finish()
