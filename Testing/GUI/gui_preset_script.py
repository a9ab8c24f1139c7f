"""Run inside the ParaView GUI (paraview --dr --script=THIS) by RunGuiPreset.py: loads the
plug-in, creates a Tornado, picks Profile Preset = cone, Preset Height 800 and Preset Base
Radius 50 the way its Properties panel does (unchecked values, not applied), runs the macro
"Apply Profile Preset" from the folder named by PV_MACRO_PATH the way the Macros menu does
(the file's text executed in the GUI's Python), then reads the Keyframes table back and
checks it against the closed form of the cone, r = 50 (1 + 2 z / 800) at the 9 heights
z = 0, 100, ..., 800 of one keyframe at t = 0, and Profile Preset back at keyframes.
Quits with os._exit (0 when every check held); each step goes to $TWISTERFORGE_GUI_LOG.
"""
import os
import traceback

out = os.environ["TWISTERFORGE_OUTPUT_DIR"]
log = open(os.environ["TWISTERFORGE_GUI_LOG"], "w")


def note(text):
    log.write(text + "\n")
    log.flush()


status = 1
try:
    from paraview.simple import *  # noqa: F401,F403
    LoadPlugin(os.environ["TWISTERFORGE_PLUGIN"], remote=False, ns=globals())
    note("plug-in loaded")
    tornado = Tornado(registrationName="Tornado")
    SetActiveSource(tornado)
    Show(OutputPort(tornado, 2), GetActiveViewOrCreate("RenderView"))
    Render()
    # The Properties panel keeps picked values unchecked until Apply.
    tornado.GetProperty("FunnelProfilePreset").SMProperty.SetUncheckedElement(0, 1)  # cone
    tornado.GetProperty("FunnelPresetHeight").SMProperty.SetUncheckedElement(0, 800.0)
    tornado.GetProperty("FunnelPresetBaseRadius").SMProperty.SetUncheckedElement(0, 50.0)
    macros = [os.path.join(d, "Apply Profile Preset.py")
              for d in os.environ["PV_MACRO_PATH"].split(os.pathsep)]
    macro = [m for m in macros if os.path.isfile(m)][0]
    exec(compile(open(macro).read(), macro, "exec"), {"__name__": "__main__"})
    note("macro run: " + macro)
    rows = list(tornado.FunnelKeyframes)
    note("Keyframes: %s" % rows)
    expected = [c for k in range(9) for c in (0.0, 100.0 * k, 50.0 * (1.0 + 2.0 * k / 8.0))]
    bad = len(rows) != len(expected) or any(abs(a - b) > 1e-9 * max(1.0, abs(b))
                                            for a, b in zip(rows, expected))
    note("expected: %s" % expected)
    preset = tornado.FunnelProfilePreset
    note("Profile Preset after the macro: %s" % preset)
    # The table is in effect and editable: widen the top row, the funnel still updates.
    tornado.FunnelKeyframes = rows[:-1] + [rows[-1] * 1.5]
    UpdatePipeline(proxy=tornado)
    funnel = OutputPort(tornado, 2).GetDataInformation().GetNumberOfPoints()
    note("funnel points after editing a row: %d" % funnel)
    if not bad and preset == "keyframes" and funnel > 0:
        status = 0
        note("PASS")
    else:
        note("FAIL: rows match %s, preset %s, funnel points %d" % (not bad, preset, funnel))
except Exception:
    note("FAILED:\n" + traceback.format_exc())
log.close()
os._exit(status)
