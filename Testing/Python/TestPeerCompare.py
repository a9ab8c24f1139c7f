"""scripts/peer_compare.py --moving-core at a tiny size (no timing is checked).

Part 1, the run: 300 seeds, 3 frames of the default scene (0.12 s, the core moving), a 24-point
grid, 100 checked seeds, --self-check. It exits 0 and reports, for TwisterForge's frame loop
(adaptive and fixed steps) and for ParaView's route (Tornado Velocity resampled on the grid
every frame plus the Particle Tracer):
  - finite errors (median, p95, max) over the 100 checked seeds, none lost by our route;
  - ParaView's route resampling the grid once a frame (the frames after the first two);
  - our reference run again on 1 thread against the first on 2: error exactly 0 (the runs are
    the same bits on any thread count, Documentation/theory.md §4.4);
  - our fixed stepping (1 ms RK2, each step through the snapshot of its start: an error
    first order in dt, 4 mm at most measured) within 1 cm of the reference (1/16 ms steps, a
    snapshot every 1/8 ms) after 0.12 s, and ParaView's route on 49 m cells far from it
    (> 1 cm median), so the errors tell the routes apart.
Part 2, the accuracy computation can fail: the script's end_point_errors / error_stats on
made-up end points: a shift by (3, 4, 0) m is an error of exactly 5 m for every particle, a
lost particle counts as infinite (max inf, lost 1), and two swapped particles are their
distance apart.
"""
import json
import math
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import tftest  # noqa: E402
from tftest import check  # noqa: E402

SCRIPT = os.path.join(tftest.SOURCE_DIR, "scripts", "peer_compare.py")


def run_script():
    os.makedirs(tftest.OUTPUT_DIR, exist_ok=True)
    out = os.path.join(tftest.OUTPUT_DIR, "peer_moving.json")
    if os.path.exists(out):
        os.remove(out)
    pvpython = os.environ.get("PVPYTHON") or shutil.which("pvpython") or "/usr/bin/pvpython"
    cmd = [pvpython, SCRIPT, "--moving-core", "--seeds", "300", "--frames", "3", "--grid", "24",
           "--error-seeds", "100", "--self-check", "--swirl", "local", "--threads", "2",
           "--plugin", tftest.PLUGIN, "--cli", tftest.CLI, "--json", out]
    result = subprocess.run(cmd, capture_output=True, text=True, timeout=280)
    print(result.stdout[-3000:], flush=True)
    if not check(result.returncode == 0, "peer_compare exited %d:\n%s"
                 % (result.returncode, result.stderr[-3000:])):
        return None
    with open(out) as f:
        return json.load(f)


def test_run():
    report = run_script()
    if report is None:
        return
    results = report["results"]
    check(set(results) == {"TwisterForge adaptive", "TwisterForge fixed", "ParaView"},
          "routes reported: %r" % sorted(results))
    check(report["error_seeds"] == 100, "error seeds: %r" % report["error_seeds"])
    for name, r in results.items():
        e = r["error"]
        check(e["compared"] == 100, "%s: %d end points compared" % (name, e["compared"]))
        check(all(math.isfinite(e[k]) for k in ("median_m", "p95_m", "max_m")),
              "%s: errors not finite: %r" % (name, e))
        check(r["frame_ms"] > 0.0, "%s: frame time %r" % (name, r["frame_ms"]))
    for mode in ("adaptive", "fixed"):
        check(results["TwisterForge " + mode]["error"]["lost"] == 0,
              "TwisterForge %s lost particles" % mode)
    pv = results["ParaView"]
    check(len(pv["frames"]) == 4, "ParaView's route ran %d updates, expected 4" % len(pv["frames"]))
    check([f["resamplings"] for f in pv["frames"][2:]] == [1, 1],
          "ParaView's route resampled %r times in frames 2, 3 (expected once each)"
          % [f["resamplings"] for f in pv["frames"][2:]])
    self_error = report.get("reference_self_error", {})
    check(self_error.get("compared") == 100 and self_error.get("max_m") == 0.0,
          "the reference against itself on 1 thread: %r (expected exactly 0)" % self_error)
    fixed = results["TwisterForge fixed"]["error"]
    check(fixed["max_m"] < 1e-2, "fixed 1 ms steps: max error %.3g m after 0.12 s (> 1 cm)"
          % fixed["max_m"])
    check(pv["error"]["median_m"] > 1e-2,
          "ParaView on a %r grid: median error %.3g m, expected > 1 cm"
          % (pv["grid_dims"], pv["error"]["median_m"]))


def test_accuracy_computation():
    os.environ["VTK_SMP_BACKEND_IN_USE"] = "STDThread"  # import without re-running pvpython
    sys.path.insert(0, os.path.dirname(SCRIPT))
    import numpy as np
    import peer_compare
    rng = np.random.default_rng(3)
    reference = {i: rng.uniform(-100, 100, 3) for i in range(20)}
    shifted = {i: p + np.array([3.0, 4.0, 0.0]) for i, p in reference.items()}
    err = peer_compare.end_point_errors(shifted, reference)
    check(all(abs(e - 5.0) < 1e-12 for e in err.values()), "a (3, 4, 0) m shift: errors %r"
          % sorted(err.values())[:3])
    same = peer_compare.error_stats(peer_compare.end_point_errors(dict(reference), reference))
    check(same["max_m"] == 0.0 and same["lost"] == 0, "identical end points: %r" % same)
    lost = dict(reference)
    del lost[7]
    s = peer_compare.error_stats(peer_compare.end_point_errors(lost, reference))
    check(s["lost"] == 1 and s["max_m"] == math.inf and s["compared"] == 20,
          "one particle lost: %r" % s)
    swapped = dict(reference)
    swapped[2], swapped[5] = reference[5], reference[2]
    err = peer_compare.end_point_errors(swapped, reference)
    d = float(np.linalg.norm(reference[2] - reference[5]))
    check(abs(err[2] - d) < 1e-12 and abs(err[5] - d) < 1e-12 and
          all(err[i] == 0.0 for i in err if i not in (2, 5)),
          "two swapped particles: errors %r, expected %g for both" % ((err[2], err[5]), d))


if __name__ == "__main__":
    test_accuracy_computation()
    test_run()
    tftest.finish()
