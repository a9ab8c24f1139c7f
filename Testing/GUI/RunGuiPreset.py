"""GUI test of the preset menu: in the ParaView GUI under xvfb, picking a Profile
Preset and running the macro "Apply Profile Preset" (Plugin/Macros, found through
PV_MACRO_PATH as the Macros menu finds it) fills the Keyframes table with the preset's rows;
gui_preset_script.py checks them against the closed form of the cone.

Bounded like GUI.Smoke: the GUI gets 150 s, and the run is tried up to 3 times only when
xvfb-run lost the race for a display (the plug-in never loaded). Run by pvpython.
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "Python"))
import tftest  # noqa: E402
from tftest import check  # noqa: E402
from guirun import run_gui  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
out = tftest.OUTPUT_DIR
os.makedirs(out, exist_ok=True)
log = os.path.join(out, "gui_preset.log")
macros = os.path.join(HERE, "..", "..", "Plugin", "Macros")
rc, steps = run_gui("gui_preset_script.py", log, {"PV_MACRO_PATH": os.path.abspath(macros)})

check(rc == 0 and "PASS" in steps,
      "Apply Profile Preset did not fill the Keyframes table with the cone (exit %s)" % rc)
tftest.finish()
