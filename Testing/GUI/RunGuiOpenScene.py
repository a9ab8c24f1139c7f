"""GUI test of scene files opening like data and of the calm panel: the real ParaView GUI under
xvfb plays gui_open_scene.xml.in (ParaView's own test-script format, `--test-script`): File >
Open on Data/scenes/hourglass.json and Apply, the Properties panel shows the file's values;
Scene File changed to wedge.json in the panel and Apply, it shows wedge's; an advanced
setting is hidden until the gear is on, and then only the settings that apply are shown,
following Terrain Type at once. A check that fails makes ParaView exit 1.

The plug-in is loaded through PV_PLUGIN_PATH. Tried up to 3 times only when the GUI never
started playing (xvfb-run lost the race for a display). Run by pvpython.
"""
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "Python"))
import tftest  # noqa: E402
from tftest import check  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
out = tftest.OUTPUT_DIR
os.makedirs(out, exist_ok=True)
scenes = os.path.join(tftest.SOURCE_DIR, "Data", "scenes")
hourglass = tftest.load_scene(os.path.join(scenes, "hourglass.json"))
script = open(os.path.join(HERE, "gui_open_scene.xml.in")).read()
for name, value in (("HOURGLASS", os.path.join(scenes, "hourglass.json")),
                    ("WEDGE", os.path.join(scenes, "wedge.json")),
                    ("PER_STEP", hourglass["particles"]["per_step"]),
                    ("FRAMES", hourglass["time"]["frames"])):
    script = script.replace("@%s@" % name, str(value))
check(json.dumps(tftest.load_scene(os.path.join(scenes, "wedge.json"))["core"]["circulation"])
      == "80000.0" and hourglass["core"]["circulation"] == 40000.0,
      "the scenes no longer have the circulations the script expects (40000, 80000)")
played = os.path.join(out, "gui_open_scene.xml")
with open(played, "w") as f:
    f.write(script)

env = dict(os.environ, PV_PLUGIN_PATH=os.path.dirname(tftest.PLUGIN))
command = ["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", "paraview", "--dr",
           "--test-script=" + played, "--test-directory=" + out, "--exit"]
rc, text = None, ""
for attempt in range(3):
    try:
        run = subprocess.run(command, env=env, timeout=150, stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT)
        rc, text = run.returncode, run.stdout.decode(errors="replace")
    except subprocess.TimeoutExpired as e:
        rc, text = "timeout", (e.output or b"").decode(errors="replace")
    lines = [l for l in text.splitlines() if "critical" in l or "Success" in l or "Playing" in l]
    print("attempt %d: paraview exit %s\n%s" % (attempt + 1, rc, "\n".join(lines[-20:])), flush=True)
    if "Playing:" in text:
        break  # the GUI ran: its outcome is the test's
check(rc == 0 and "Success =  true" in text,
      "the GUI's File > Open / Scene File / panel checks failed (exit %s)" % rc)
tftest.finish()
