"""The Core Points widget's GUI test: the ParaView GUI under xvfb (guirun.py) runs
gui_core_spline_script.py, which checks that the curve the widget draws with its handles is the
engine's (the simulated core, a closed form for the polyline) before and after Apply, while a
handle is dragged (its log says which). Then the picture of the screen it took mid-drag must
show that curve: the widget's colour (255, 51, 217) near the logged pixels of the curve's
points. Run by pvpython (for vtkPNGReader and numpy).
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
log = os.path.join(out, "gui_core_spline.log")
picture = os.path.join(out, "gui_core_spline.png")
rc, steps = run_gui("gui_core_spline_script.py", log, fresh=(picture,), timeout=300)
check(rc == 0 and "PASS" in steps, "gui_core_spline_script.py did not pass (exit %s)" % rc)

if check(os.path.isfile(picture), "no picture " + picture):
    import numpy as np
    # (read_png's row 0 is the bottom: flipped to the screen's rows, in 0..255)
    image = np.rint(tftest.read_png(picture)[::-1] * 255.0).astype(int)
    colour = np.array((255, 51, 217))
    near = np.abs(image - colour).max(axis=2) <= 40
    pixels = [tuple(map(int, m)) for m in re.findall(r"curve pixel \d+: (-?\d+) (-?\d+)", steps)]
    hit = 0
    for x, y in pixels:
        block = near[max(0, y - 4):y + 5, max(0, x - 4):x + 5]
        hit += bool(block.any())
    print("%s: %dx%d, %d pixels of the curve's colour; %d of the %d curve points drawn there"
          % (os.path.basename(picture), image.shape[1], image.shape[0], int(near.sum()), hit,
             len(pixels)))
    check(len(pixels) >= 5, "the log gives the curve's pixels")
    check(hit >= 0.8 * len(pixels), "the picture does not show the engine's curve at its points "
          "(%d of %d)" % (hit, len(pixels)))
tftest.finish()
