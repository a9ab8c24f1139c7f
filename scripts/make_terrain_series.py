#!/usr/bin/python3
"""Generates the terrain series of the examples (run by hand; the outputs are committed).
Needs /usr/bin/python3 with ParaView's VTK (python3-paraview).

  Data/terrains/rising_mound.vti.series   ParaView's file-series description (JSON) of
  Data/terrains/rising_mound_NNN.vti       five frames at t = 0, 2, 4, 6, 8 s: 64 x 64 samples
                                           every 8 m over x in [-200, 304], y in [-252, 252],
                                           point array "elevation" (float32); a mound that
                                           rises from the flat ground z = 0 to 14 m and drifts
                                           towards +x, across the path of
                                           Data/scenes/rising_mound.json's tornado

The scene reads it with "terrain": {"type": "heightfield", "file": "../terrains/rising_mound.vti.series"};
ParaView opens the same .series as a time series (Documentation/user-guide.md, "A terrain that moves").

    /usr/bin/python3 scripts/make_terrain_series.py
"""
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from make_terrains import image, write_image  # noqa: E402  (the same image and writer)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
N, X0, Y0, H = 64, -200.0, -252.0, 8.0
TIMES = [0.0, 2.0, 4.0, 6.0, 8.0]


def mound(x, y, t):
    """A Gaussian mound of height 14 t / 8 m and radius 55 m whose centre drifts from
    (60, 30) at 3 m/s towards +x (0 everywhere at t = 0)."""
    a = 14.0 * t / TIMES[-1]
    xc, yc = 60.0 + 3.0 * t, 30.0
    return a * math.exp(-((x - xc) ** 2 + (y - yc) ** 2) / 55.0 ** 2)


def write_frame(path, t):
    values = [mound(X0 + i * H, Y0 + j * H, t) for j in range(N) for i in range(N)]
    write_image(image(N, N, (X0, Y0), (H, H), "elevation", values), path)


def main():
    folder = os.path.join(ROOT, "Data", "terrains")
    os.makedirs(folder, exist_ok=True)
    files = []
    for k, t in enumerate(TIMES):
        name = "rising_mound_%03d.vti" % k
        write_frame(os.path.join(folder, name), t)
        files.append({"name": name, "time": t})
    series = os.path.join(folder, "rising_mound.vti.series")
    with open(series, "w") as f:
        json.dump({"file-series-version": "1.0", "files": files}, f, indent=2)
        f.write("\n")
    print("wrote %s" % os.path.relpath(series, ROOT))


if __name__ == "__main__":
    main()
