"""Runs the ParaView GUI under xvfb on a driving script (the GUI tests).

run_gui(script, log, env) starts `xvfb-run -a paraview --dr --script=SCRIPT` with the plug-in
and output folder in its environment (plus `env`), the GUI bounded to 150 s: a GUI that does
not quit (a failed script leaves it open) is killed. xvfb-run -a picks a free display; when
several X servers start at once it can lose the race ("bad X server connection"), so the run is
tried up to 3 times, but only while the plug-in never loaded (the driving script writes
"plug-in loaded" to the log): once the GUI ran, its outcome is the test's. `fresh` lists the
files removed before each try. Returns (exit status or "timeout", the log's text).
"""
import os
import subprocess

import tftest

HERE = os.path.dirname(os.path.abspath(__file__))


def run_gui(script, log, env=None, fresh=()):
    full_env = dict(os.environ, TWISTERFORGE_PLUGIN=tftest.PLUGIN,
                    TWISTERFORGE_OUTPUT_DIR=tftest.OUTPUT_DIR, TWISTERFORGE_GUI_LOG=log,
                    **(env or {}))
    command = ["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", "paraview", "--dr",
               "--script=" + os.path.join(HERE, script)]
    rc, steps = None, ""
    for attempt in range(3):
        for f in (log,) + tuple(fresh):
            if os.path.exists(f):
                os.remove(f)
        try:
            rc = subprocess.run(command, env=full_env, timeout=150, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT).returncode
            output = ""
        except subprocess.TimeoutExpired as e:
            rc, output = "timeout", (e.output or b"").decode(errors="replace")[-3000:]
        steps = open(log).read() if os.path.exists(log) else ""
        print("attempt %d: paraview exit %s\n%s" % (attempt + 1, rc, steps), flush=True)
        if rc == 0 or "plug-in loaded" in steps:
            break  # the GUI ran: its outcome is the test's
        print(output, flush=True)
    return rc, steps
