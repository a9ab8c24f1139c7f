#!/usr/bin/env python3
"""`bench --frames` at a tiny size (Documentation/performance.md): both lines come, one per
mode, each with its figures as finite numbers of the right sign. No timing is checked."""
import math
import subprocess
import sys


def main(argv):
    bench, swirl = argv[1], argv[2]
    cmd = [bench, "--frames", "2", "--particles", "40", "--error-particles", "8",
           "--threads", "2", "--swirl", swirl]
    result = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    if result.returncode != 0:
        print("FAIL: %s exited %d\n%s" % (" ".join(cmd), result.returncode, result.stderr))
        return 1
    lines = [l for l in result.stdout.splitlines() if l.startswith("bench_frames ")]
    modes = []
    failures = []
    for line in lines:
        fields = dict(f.split("=", 1) for f in line.split()[1:] if "=" in f)
        modes.append(fields.get("mode"))
        if fields.get("swirl") != swirl:
            failures.append("swirl %r, expected %r" % (fields.get("swirl"), swirl))
        for key in ("frame_ms", "frames_per_s", "realtime_factor", "particle_error_p95_m",
                    "particle_error_max_m", "substeps_mean", "particle_step_s", "density_ms",
                    "output_ms"):
            try:
                value = float(fields[key])
            except (KeyError, ValueError):
                failures.append("%s: %s missing or not a number in %r" % (fields.get("mode"), key, line))
                continue
            positive = key not in ("particle_error_p95_m", "particle_error_max_m")
            if not math.isfinite(value) or value < 0.0 or (positive and value <= 0.0):
                failures.append("%s: %s = %r out of range" % (fields.get("mode"), key, value))
        try:
            fps, ms = float(fields["frames_per_s"]), float(fields["frame_ms"])
            rf, interval = float(fields["realtime_factor"]), float(fields["frame_interval_s"])
            if abs(fps * ms - 1000.0) > 1e-2 * 1000.0:
                failures.append("frames_per_s %g is not 1000 / frame_ms %g" % (fps, ms))
            if abs(rf - interval * fps) > 1e-2 * max(rf, 1e-9):
                failures.append("realtime_factor %g is not frame_interval x frames_per_s" % rf)
            if float(fields["particle_error_p95_m"]) > float(fields["particle_error_max_m"]):
                failures.append("p95 above the max")
            if int(fields["particles"]) < 40 or int(fields["error_particles"]) < 1:
                failures.append("particles %s, error_particles %s" % (fields["particles"], fields["error_particles"]))
        except (KeyError, ValueError) as e:
            failures.append("%r in %r" % (e, line))
    if modes != ["adaptive", "fixed"]:
        failures.append("modes %r, expected adaptive then fixed" % modes)
    for f in failures:
        print("FAIL: " + f)
    if failures:
        print(result.stdout)
        return 1
    print("ok: " + " | ".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
