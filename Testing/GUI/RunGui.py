"""Runs one GUI test: the ParaView GUI started as the README says (scripts/paraview.sh
--dr --script=SCRIPT, under xvfb, by guirun.py) on the driving script named by the first
argument (gui_launch_script.py, gui_apply_script.py, gui_preset_script.py); the test passes
when the GUI quit with status 0 and the script wrote PASS to its log. Run by pvpython.
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "Python"))
import tftest  # noqa: E402
from tftest import check  # noqa: E402
from guirun import run_gui  # noqa: E402

script = sys.argv[1]
out = tftest.OUTPUT_DIR
os.makedirs(out, exist_ok=True)
log = os.path.join(out, os.path.splitext(script)[0] + ".log")
rc, steps = run_gui(script, log)
check(rc == 0 and "PASS" in steps, "%s did not pass (exit %s)" % (script, rc))
tftest.finish()
