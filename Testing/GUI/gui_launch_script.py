"""Run inside the ParaView GUI started as the README says (scripts/paraview.sh --script=THIS,
by RunGui.py): the TwisterForge plug-in is loaded (from the plugins file of the build, so
Tools > Manage Plugins lists it loaded with Auto Load ticked), the Tornado source and the
Tornado Velocity filter exist, and the toolbar action Apply Profile Preset is in the GUI (in
the TwisterForge toolbar) with no environment variable for macros. Writes PASS to the log
when every check held; quits with os._exit (0 then).
"""
import os
import traceback

from tfgui import note, loaded_plugin, describe

status = 1
try:
    import paraview.simple as simple
    failures = []
    plugin = loaded_plugin()
    note("plug-in: %s" % (plugin,))
    if plugin is None:
        failures.append("the TwisterForge plug-in is not loaded")
    else:
        note("plug-in loaded")
        if not plugin[1]:
            failures.append("Manage Plugins shows the plug-in without Auto Load")
        if not plugin[0].endswith(os.path.join("TwisterForge", "TwisterForge.so")):
            failures.append("the plug-in was loaded from %s" % plugin[0])
    for name in ("Tornado", "TornadoVelocity"):
        if not hasattr(simple, name):
            failures.append("paraview.simple has no %s" % name)
    action = describe("TwisterForgeApplyProfilePreset") if plugin else None
    note("Apply Profile Preset action: %s" % (action,))
    if action is None:
        failures.append("no QAction TwisterForgeApplyProfilePreset in the GUI")
    elif action[0] != "Apply Profile Preset" or "TwisterForge" not in action[1]:
        failures.append("the action is %r in %s, not Apply Profile Preset in the TwisterForge "
                        "toolbar" % action)
    if "PV_MACRO_PATH" in os.environ:
        failures.append("PV_MACRO_PATH is set")
    if failures:
        note("FAIL: " + "; ".join(failures))
    else:
        status = 0
        note("PASS")
except Exception:
    note("FAILED:\n" + traceback.format_exc())
os._exit(status)
