#!/usr/bin/env bash
# The benchmark lines of theory.md §8 (the targets of §8.1), side by side in one run (the machine
# may be shared: every configuration is run REPEAT times, interleaved, and the medians are printed
# at the end).
#
#   scripts/bench.sh [--repeat R] [--threads T] [--steps K] [--gbench] [--no-build]
#
#   1. particle step, 1.5e5 particles, 64 segments, "local" and "biot_savart", with the
#      accelerations and without them (--no-accel: the plain loops), T threads (default 2);
#      "local" also with the core moving between steps (--moving-core) and without the
#      persistent hints (--no-hints);
#   2. the core step for 64 and 1000 segments (printed by the same lines: core_step_ms);
#   3. with --gbench, the Google Benchmark suite (Testing/Benchmark/BenchKernels.cpp).
# Documentation/performance.md explains the fields and records the figures.
set -euo pipefail
TF_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
TF_BUILD="${TF_BUILD:-$TF_ROOT/build}"

repeat=3
threads=2
steps=20
gbench=0
build=1
while [ $# -gt 0 ]; do
  case "$1" in
    --repeat) repeat="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --gbench) gbench=1; shift ;;
    --no-build) build=0; shift ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) echo "bench.sh: unknown option $1" >&2; exit 2 ;;
  esac
done

if [ "$build" = 1 ]; then
  source "$TF_ROOT/scripts/common.sh"
  tf_build > /dev/null
fi

bench="$TF_BUILD/bin/twisterforge"
[ -x "$bench" ] || bench="$TF_BUILD/bin/twisterforge-bench"
if [ "$(basename "$bench")" = twisterforge ]; then sub=bench; else sub=; fi
[ -x "$bench" ] || { echo "bench.sh: no twisterforge or twisterforge-bench in $TF_BUILD/bin" >&2; exit 1; }

echo "# $(date -u +%FT%TZ) $(uname -n): $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
echo "# load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
log="$(mktemp)"
configs=(
  "--swirl local"
  "--swirl local --moving-core"
  "--swirl local --no-hints"
  "--swirl local --no-accel"
  "--swirl biot_savart"
  "--swirl biot_savart --no-accel"
  "--swirl local --segments 1000 --particles 20000"
)
for ((r = 1; r <= repeat; ++r)); do
  for c in "${configs[@]}"; do
    # shellcheck disable=SC2086
    line=$("$bench" $sub --particles 150000 --segments 64 --steps "$steps" --warmup 2 \
           --threads "$threads" $c)
    echo "$line" | tee -a "$log"
  done
done
echo "# load average after: $(cut -d' ' -f1-3 /proc/loadavg)"

python3 - "$log" <<'EOF'
import sys, statistics, collections
rows = collections.OrderedDict()
for line in open(sys.argv[1]):
    kv = dict(f.split("=", 1) for f in line.split()[1:] if "=" in f)
    key = (kv["swirl"], kv["accel"], kv["segments"], kv["particles"], kv.get("hints", "on"),
           kv.get("core", "static"))
    rows.setdefault(key, []).append(kv)
print("# medians over repeats (step_min, core_min: the fastest step seen)")
print("%-12s %-5s %-5s %-7s %5s %7s %9s %9s %12s %14s %9s %9s" % ("swirl", "accel", "hints",
      "core", "M", "N", "step_ms", "step_min", "cpu_ms/step", "steps/s(wall)", "core_ms",
      "core_min"))
for (swirl, accel, m, n, hints, core), kvs in rows.items():
    med = lambda k: statistics.median(float(x[k]) for x in kvs)
    low = lambda k: min(float(x[k]) for x in kvs)
    print("%-12s %-5s %-5s %-7s %5s %7s %9.1f %9.1f %12.1f %14.3g %9.3f %9.3f" % (swirl, accel,
          hints, core, m, n,
          med("step_ms"), low("step_min_ms"), med("cpu_ms_per_step"), med("particle_steps_per_s"),
          med("core_step_ms"), low("core_step_min_ms")))
EOF
rm -f "$log"

if [ "$gbench" = 1 ]; then
  if [ -x "$TF_BUILD/bin/TwisterForgeBenchmarks" ]; then
    OMP_NUM_THREADS="$threads" "$TF_BUILD/bin/TwisterForgeBenchmarks" --benchmark_min_time=0.2
  else
    echo "bench.sh: TwisterForgeBenchmarks was not built (Google Benchmark missing?)" >&2
  fi
fi
