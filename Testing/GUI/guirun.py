"""Runs the ParaView GUI under xvfb on a driving script (the GUI tests).

run_gui(script, log, env) starts the GUI as the README does, through the launcher:
`xvfb-run -a scripts/paraview.sh --dr --script=SCRIPT` (the launcher loads the plug-in from the
build's plugins file; TF_BUILD names the build folder of this test run), with the output folder
and the log in its environment (plus `env`), the GUI bounded to `timeout` s (150 unless told):
a GUI that does not quit (a failed script leaves it open) is killed. xvfb-run -a picks a free display; when
several X servers start at once it can lose the race ("bad X server connection"), so the run is
tried up to 3 times, but only while the plug-in never loaded (the driving script writes
"plug-in loaded" to the log): once the GUI ran, its outcome is the test's. `fresh` lists the
files removed before each try. Returns (exit status or "timeout", the log's text).
"""
import os
import signal
import subprocess

import tftest

HERE = os.path.dirname(os.path.abspath(__file__))


def run_gui(script, log, env=None, fresh=(), timeout=150):
    full_env = dict(os.environ, TWISTERFORGE_PLUGIN=tftest.PLUGIN,
                    TWISTERFORGE_OUTPUT_DIR=tftest.OUTPUT_DIR, TWISTERFORGE_GUI_LOG=log,
                    **(env or {}))
    # The driving scripts import tfgui from here.
    full_env["PYTHONPATH"] = os.pathsep.join(p for p in (HERE, os.environ.get("PYTHONPATH"))
                                             if p)
    full_env.pop("PV_PLUGIN_PATH", None)  # the launcher alone loads the plug-in
    full_env.pop("PV_MACRO_PATH", None)
    full_env.setdefault("TF_BUILD", os.environ.get("TWISTERFORGE_BUILD_DIR", tftest.BUILD_DIR))
    launcher = os.path.join(tftest.SOURCE_DIR, "scripts", "paraview.sh")
    command = ["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", launcher, "--dr",
               "--script=" + os.path.join(HERE, script)]
    rc, steps = None, ""
    for attempt in range(3):
        for f in (log,) + tuple(fresh):
            if os.path.exists(f):
                os.remove(f)
        # Its own process group: on a timeout the GUI goes too, not only xvfb-run.
        process = subprocess.Popen(command, env=full_env, stdout=subprocess.PIPE,
                                   stderr=subprocess.STDOUT, start_new_session=True)
        try:
            output = process.communicate(timeout=timeout)[0]
            rc, output = process.returncode, ""
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            output = process.communicate()[0]
            rc, output = "timeout", (output or b"").decode(errors="replace")[-3000:]
        steps = open(log).read() if os.path.exists(log) else ""
        print("attempt %d: paraview exit %s\n%s" % (attempt + 1, rc, steps), flush=True)
        if rc == 0 or "plug-in loaded" in steps:
            break  # the GUI ran: its outcome is the test's
        print(output, flush=True)
    return rc, steps
