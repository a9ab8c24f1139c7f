"""GUI smoke test: the ParaView GUI under xvfb, with the plug-in loaded, creates a
Tornado, renders it and saves a screenshot, driven by gui_smoke_script.py; the screenshot must
exist and not be blank (its pixel values vary: standard deviation above 2 grey levels in some
channel, and more than 50 distinct colours), and Save Scene must have written a scene file that
reads as JSON with the Tornado's circulation.

Bounded: the GUI gets 150 s; a GUI that does not quit (a failed script leaves it open) is
killed and the test fails. xvfb-run -a picks a free display; when several X servers start at
once it can lose the race ("bad X server connection"), so the run is tried up to 3 times.
Run by pvpython (for vtkPNGReader and numpy).
"""
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "Python"))
import tftest  # noqa: E402
from tftest import check  # noqa: E402
from guirun import run_gui  # noqa: E402

out = tftest.OUTPUT_DIR
os.makedirs(out, exist_ok=True)
shot = os.path.join(out, "gui_smoke.png")
log = os.path.join(out, "gui.log")
rc, steps = run_gui("gui_smoke_script.py", log, fresh=(shot,))

check(rc == 0, "the ParaView GUI did not finish the script (exit %s)" % rc)
if check(os.path.isfile(shot), "no screenshot written: " + shot):
    from vtkmodules.vtkIOImage import vtkPNGReader
    from vtkmodules.util.numpy_support import vtk_to_numpy
    import numpy as np
    reader = vtkPNGReader()
    reader.SetFileName(shot)
    reader.Update()
    image = reader.GetOutput()
    pixels = vtk_to_numpy(image.GetPointData().GetScalars()).astype(float)
    dims = image.GetDimensions()
    check(dims[0] == 800 and dims[1] == 600, "screenshot is %dx%d, expected 800x600" % dims[:2])
    std = pixels.std(axis=0)
    colours = len(np.unique(pixels[:, :3], axis=0))
    print("screenshot %dx%d, standard deviation per channel %s, %d colours"
          % (dims[0], dims[1], np.round(std, 1).tolist(), colours))
    check(std[:3].max() > 2.0, "the screenshot is blank (std %s)" % std.tolist())
    check(colours > 50, "the screenshot has only %d colours" % colours)
saved = os.path.join(out, "gui_saved.json")
if check(os.path.isfile(saved), "Save Scene in the GUI wrote no file"):
    check(json.load(open(saved))["core"]["circulation"] == 20000.0,  # default.json's
          "the scene saved in the GUI lacks the Tornado's circulation")
tftest.finish()
