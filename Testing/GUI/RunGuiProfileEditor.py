"""The profile editor's GUI test: the ParaView GUI under xvfb (guirun.py) runs
gui_profile_editor_script.py, which drives the editor with synthesized mouse and key events and
checks the Keyframes property and the saved scene after each step (its log says which). Then
the pictures it saved must show the editor: the editor's picture and the whole GUI's, in which
the editor's rectangle holds the keyframe curve's blue (31, 119, 180) and the blend's orange
(230, 120, 20). Run by pvpython (for vtkPNGReader and numpy).
"""
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "Python"))
import tftest  # noqa: E402
from tftest import check  # noqa: E402
from guirun import run_gui  # noqa: E402

out = tftest.OUTPUT_DIR
os.makedirs(out, exist_ok=True)
log = os.path.join(out, "gui_profile_editor.log")
pictures = [os.path.join(out, n) for n in ("editor_cone.png", "editor_keyframes.png",
                                            "gui_profile_editor.png")]
# Some 30 Applies and a run to t = 1.5 s: more than the other GUI tests' 150 s on a busy machine.
rc, steps = run_gui("gui_profile_editor_script.py", log, fresh=tuple(pictures), timeout=400)
check(rc == 0 and "PASS" in steps, "gui_profile_editor_script.py did not pass (exit %s)" % rc)


def pixels(path):
    from vtkmodules.vtkIOImage import vtkPNGReader
    from vtkmodules.util.numpy_support import vtk_to_numpy
    reader = vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    w, h, _ = image.GetDimensions()
    data = vtk_to_numpy(image.GetPointData().GetScalars())
    # VTK's rows run bottom to top: flip to the screen's.
    return data.reshape(h, w, -1)[::-1, :, :3].astype(int)


def has_colour(block, rgb, tolerance=12, least=30):
    import numpy as np
    near = (np.abs(block - np.array(rgb)).max(axis=2) <= tolerance).sum()
    return near >= least, int(near)


for path in pictures:
    if check(os.path.isfile(path), "no picture " + path):
        image = pixels(path)
        block = image
        if path.endswith("gui_profile_editor.png"):
            m = re.search(r"geometry of TwisterForgeProfilePlot: "
                          r"\(\((-?\d+), (-?\d+), (\d+), (\d+)\), True\)", steps)
            if check(m is not None, "the log gives no shown plot geometry"):
                x, y, w, h = map(int, m.groups())
                check(x >= 0 and y >= 0 and x + w <= image.shape[1] and y + h <= image.shape[0],
                      "the plot is not wholly in the GUI picture: %s" % [x, y, w, h])
                x, y = max(x, 0), max(y, 0)
                block = image[y:y + h, x:x + w]
                print("the plot's rectangle in the GUI picture: %s" % [x, y, w, h])
        blue, nb = has_colour(block, (31, 119, 180))
        print("%s: %dx%d, %d keyframe-blue pixels" % (os.path.basename(path), image.shape[1],
                                                     image.shape[0], nb))
        check(blue, "%s does not show the keyframe curve (%d blue pixels)" % (path, nb))
        if not path.endswith("editor_cone.png"):
            orange, no = has_colour(block, (230, 120, 20))
            check(orange, "%s does not show the blend (%d orange pixels)" % (path, no))
tftest.finish()
