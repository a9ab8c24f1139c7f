#!/usr/bin/env bash
# The GPU path of theory.md §8.1 (>= 1e9 particle-steps/s on an H100 through OpenMP target offload):
#
#   scripts/gpu-check.sh [--build DIR] [--particles N] [--steps K] [--tolerance METRES]
#                        [--frame-particles "N1 N2 ..."] [--frames K]
#
#   1. configures and builds the engine with offload required (TWISTERFORGE_OFFLOAD=ON,
#      GCC's nvptx-none target, no ParaView: DIR, default build-gpu/) — possible without a GPU;
#   2. looks for an NVIDIA GPU (nvidia-smi) and an OpenMP offload device; without one it says
#      so and stops (exit status 3: nothing was checked);
#   3. GPU against CPU: the same particles advected on the device and on the host executor
#      (twisterforge-bench --compare-host), local and biot_savart swirl, must agree within
#      --tolerance (default 1e-9 m after K steps: the kernels use +, −, ×, ÷ and √ only, all
#      correctly rounded on both, with FMA contraction off, and fixed summation orders, so the
#      expected difference is 0; a larger one is reported as a failure with its size), and
#      TestParticlesOffload's device and host runs are compared bit for bit (reported);
#   4. the throughput bench on the device: 1e7 particles, 64 segments, both swirl modes
#      (kernel with resident positions; the per-step snapshot mapping is included);
#   5. the real frame loop on the device (twisterforge-bench --frames, the default scene's
#      core dynamics, emission, particle substeps and snapshot rebuilds, theory.md §8.1) at
#      --frame-particles (default 1.5e6 and 1.5e7), both swirl modes, with the end-point
#      error after 1 s against fixed 1/16 ms steps; target: 1.5e7 particles in real time
#      (realtime_factor >= 1).
# Exit status: 0 checks passed, 1 a check failed, 2 usage, 3 no GPU device present.
set -euo pipefail
TF_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$TF_ROOT/build-gpu"
particles=10000000
steps=10
tolerance=1e-9
frame_particles="1500000 15000000"
frames=4
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --particles) particles="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --tolerance) tolerance="$2"; shift 2 ;;
    --frame-particles) frame_particles="$2"; shift 2 ;;
    --frames) frames="$2"; shift 2 ;;
    -h|--help) sed -n '2,28p' "$0"; exit 0 ;;
    *) echo "gpu-check: unknown option $1" >&2; exit 2 ;;
  esac
done

echo "gpu-check: 1. building the offload kernels in $build (TWISTERFORGE_OFFLOAD=ON)"
mkdir -p "$build"
if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$TF_ROOT" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DTWISTERFORGE_OFFLOAD=ON -DTWISTERFORGE_ENABLE_PARAVIEW=OFF > "$build/gpu-check-configure.log" 2>&1 ||
    { cat "$build/gpu-check-configure.log"; echo "gpu-check: configure failed (is gcc-12-offload-nvptx installed?)"; exit 1; }
fi
grep -h "particle kernels" "$build/gpu-check-configure.log" 2>/dev/null || true
cmake --build "$build" --target twisterforge-bench TestParticlesOffload --parallel "$(nproc)" \
  > "$build/gpu-check-build.log" 2>&1 || { tail -30 "$build/gpu-check-build.log"; echo "gpu-check: build failed"; exit 1; }
bench="$build/bin/twisterforge-bench"
echo "gpu-check:    built $bench"

echo "gpu-check: 2. looking for an NVIDIA GPU"
if ! command -v nvidia-smi > /dev/null 2>&1 || ! nvidia-smi -L > /dev/null 2>&1; then
  echo "gpu-check: NO NVIDIA GPU DEVICE PRESENT on $(uname -n) (nvidia-smi missing or finds no"
  echo "gpu-check: device): the offload build is ready, but the GPU checks and the GPU"
  echo "gpu-check: throughput were NOT run. Run this script on a machine with an NVIDIA GPU."
  exit 3
fi
nvidia-smi -L
devices=$(OMP_TARGET_OFFLOAD=DEFAULT "$build/bin/TestParticlesOffload" 1 1 2>&1 >/dev/null |
          sed -n 's/.*devices: \([0-9]*\).*/\1/p')
if [ "${devices:-0}" -lt 1 ]; then
  echo "gpu-check: a GPU is present but the OpenMP runtime sees no offload device"
  echo "gpu-check: (omp_get_num_devices() = ${devices:-?}; libgomp-plugin-nvptx / the CUDA driver?)"
  exit 3
fi
echo "gpu-check:    OpenMP offload devices: $devices"

status=0
echo "gpu-check: 3. GPU against CPU (tolerance $tolerance m after $steps steps)"
for swirl in local biot_savart; do
  line=$(OMP_TARGET_OFFLOAD=MANDATORY "$bench" --device gpu --compare-host --particles 200000 \
         --steps "$steps" --warmup 1 --swirl "$swirl")
  echo "$line"
  diff=$(echo "$line" | sed -n 's/.*max_diff_vs_host_m=\([^ ]*\).*/\1/p')
  if python3 -c "import sys; sys.exit(0 if float('$diff') <= float('$tolerance') else 1)"; then
    echo "gpu-check:    $swirl: GPU = CPU within $tolerance m (largest difference $diff m)"
  else
    echo "gpu-check:    $swirl: FAILED: GPU and CPU differ by $diff m (> $tolerance m)"
    status=1
  fi
done
if OMP_TARGET_OFFLOAD=MANDATORY "$build/bin/TestParticlesOffload" 50 100 > "$build/gpu_particles.txt"; then
  echo "gpu-check:    TestParticlesOffload: device and host executors agree bit for bit"
else
  echo "gpu-check:    TestParticlesOffload: device and host executors differ (see $build/gpu_particles.txt)"
  status=1
fi

echo "gpu-check: 4. throughput on the device ($particles particles, 64 segments)"
for swirl in local biot_savart; do
  OMP_TARGET_OFFLOAD=MANDATORY "$bench" --device gpu --particles "$particles" --steps "$steps" \
    --warmup 2 --swirl "$swirl"
done
echo "gpu-check: target (theory.md §8.1): particle_steps_per_s >= 1e9"

echo "gpu-check: 5. frames on the device (the default scene's frame loop, $frames frames)"
for n in $frame_particles; do
  for swirl in local biot_savart; do
    OMP_TARGET_OFFLOAD=MANDATORY "$bench" --frames "$frames" --device gpu --particles "$n" \
      --swirl "$swirl" || status=1
  done
done
echo "gpu-check: target (theory.md §8.1): 1.5e7 particles in real time (realtime_factor >= 1)"
exit $status
