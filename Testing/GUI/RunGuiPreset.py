"""GUI test of the preset menu (issue 5): in the ParaView GUI under xvfb, picking a Profile
Preset and running the macro "Apply Profile Preset" (Plugin/Macros, found through
PV_MACRO_PATH as the Macros menu finds it) fills the Keyframes table with the preset's rows;
gui_preset_script.py checks them against the closed form of the cone.

Bounded like GUI.Smoke: the GUI gets 150 s, and the run is tried up to 3 times only when
xvfb-run lost the race for a display (the plug-in never loaded). Run by pvpython.
"""
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "Python"))
import tftest  # noqa: E402
from tftest import check  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
out = tftest.OUTPUT_DIR
os.makedirs(out, exist_ok=True)
log = os.path.join(out, "gui_preset.log")
macros = os.path.join(HERE, "..", "..", "Plugin", "Macros")
env = dict(os.environ, TWISTERFORGE_PLUGIN=tftest.PLUGIN, TWISTERFORGE_OUTPUT_DIR=out,
           TWISTERFORGE_GUI_LOG=log, PV_MACRO_PATH=os.path.abspath(macros))
command = ["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", "paraview", "--dr",
           "--script=" + os.path.join(HERE, "gui_preset_script.py")]

rc = None
for attempt in range(3):
    if os.path.exists(log):
        os.remove(log)
    try:
        rc = subprocess.run(command, env=env, timeout=150, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT).returncode
        output = ""
    except subprocess.TimeoutExpired as e:
        rc, output = "timeout", (e.output or b"").decode(errors="replace")[-3000:]
    steps = open(log).read() if os.path.exists(log) else ""
    print("attempt %d: paraview exit %s\n%s" % (attempt + 1, rc, steps), flush=True)
    if rc == 0 or "plug-in loaded" in steps:
        break
    print(output, flush=True)

check(rc == 0 and "PASS" in steps,
      "Apply Profile Preset did not fill the Keyframes table with the cone (exit %s)" % rc)
tftest.finish()
