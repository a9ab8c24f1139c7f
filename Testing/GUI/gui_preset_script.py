"""Run inside the ParaView GUI started as the README says (scripts/paraview.sh --script=THIS,
by RunGui.py): Sources > TwisterForge > Tornado and Apply, then picks Funnel Profile Preset =
cone, Funnel Preset Height 800 and Funnel Preset Base Radius 50 the way its Properties panel
does (unchecked values, not applied), clicks the toolbar action Apply Profile Preset (the
QAction TwisterForgeApplyProfilePreset, triggered as a click does), then reads the Keyframes
table back and checks it against the closed form of the cone, r = 50 (1 + 2 z / 800) at the 9
heights z = 0, 100, ..., 800 of one keyframe at t = 0, and Profile Preset back at keyframes;
the edited table drives the funnel. Quits with os._exit (0 when every check held).
"""
import os
import traceback

from tfgui import note, loaded_plugin, new_tornado_applied, activate

status = 1
try:
    from paraview.simple import UpdatePipeline, OutputPort
    if loaded_plugin():
        note("plug-in loaded")
    tornado = new_tornado_applied()
    before = list(tornado.FunnelKeyframes)
    note("Keyframes before: %s" % before)
    # The Properties panel keeps picked values unchecked until Apply.
    tornado.GetProperty("FunnelProfilePreset").SMProperty.SetUncheckedElement(0, 1)  # cone
    tornado.GetProperty("FunnelPresetHeight").SMProperty.SetUncheckedElement(0, 800.0)
    tornado.GetProperty("FunnelPresetBaseRadius").SMProperty.SetUncheckedElement(0, 50.0)
    activate("TwisterForgeApplyProfilePreset")
    rows = list(tornado.FunnelKeyframes)
    note("Keyframes: %s" % rows)
    expected = [c for k in range(9) for c in (0.0, 100.0 * k, 50.0 * (1.0 + 2.0 * k / 8.0))]
    bad = len(rows) != len(expected) or any(abs(a - b) > 1e-9 * max(1.0, abs(b))
                                            for a, b in zip(rows, expected))
    note("expected: %s" % expected)
    preset = tornado.FunnelProfilePreset
    note("Profile Preset after the action: %s" % preset)
    # The table is in effect and editable: widen the top row, the funnel still updates.
    tornado.FunnelKeyframes = rows[:-1] + [rows[-1] * 1.5]
    UpdatePipeline(proxy=tornado)
    funnel = OutputPort(tornado, 2).GetDataInformation().GetNumberOfPoints()
    note("funnel points after editing a row: %d" % funnel)
    if not bad and rows != before and preset == "keyframes" and funnel > 0:
        status = 0
        note("PASS")
    else:
        note("FAIL: rows match %s, preset %s, funnel points %d" % (not bad, preset, funnel))
except Exception:
    note("FAILED:\n" + traceback.format_exc())
os._exit(status)
