#!/usr/bin/env bash
# Wall time of a scene on 1, 2, ... MPI ranks of pvbatch (Documentation/parallel.md).
#
#   scripts/bench-mpi.sh [--ranks "1 2"] [--frames F] [--per-step P] [--repeat R]
#
# The default scene (Data/scenes/default.json) with F frames (default 16) and P particles a
# step (default 200: 120 000 particles at frame 15), simulated frame by frame without writing
# (scripts/pvbatch_run.py --no-write), one OpenMP thread per rank, each configuration REPEAT
# times (default 3), interleaved; then the same with no particles (the part every rank
# repeats: the core, the funnel and glyph outputs). Prints the minimum and median wall time.
set -euo pipefail
TF_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
TF_BUILD="${TF_BUILD:-$TF_ROOT/build}"
ranks="1 2"
frames=16
per_step=200
repeat=3
while [ $# -gt 0 ]; do
  case "$1" in
    --ranks) ranks="$2"; shift 2 ;;
    --frames) frames="$2"; shift 2 ;;
    --per-step) per_step="$2"; shift 2 ;;
    --repeat) repeat="$2"; shift 2 ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) echo "bench-mpi.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
export TWISTERFORGE_PLUGIN="${TWISTERFORGE_PLUGIN:-$TF_BUILD/lib/paraview-plugins/TwisterForge/TwisterForge.so}"
[ -f "$TWISTERFORGE_PLUGIN" ] || { echo "bench-mpi.sh: no plug-in at $TWISTERFORGE_PLUGIN (build first)" >&2; exit 1; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
/usr/bin/python3 - "$TF_ROOT/Data/scenes/default.json" "$work" "$frames" "$per_step" <<'PY'
import json, sys
scene = json.load(open(sys.argv[1]))
scene["time"]["frames"] = int(sys.argv[3])
for name, per_step in (("particles", int(sys.argv[4])), ("core", 0)):
    scene["particles"]["per_step"] = per_step
    json.dump(scene, open("%s/%s.json" % (sys.argv[2], name), "w"))
PY
run() { # ranks scene → wall seconds
  OMP_NUM_THREADS=1 mpirun --allow-run-as-root --oversubscribe -np "$1" /usr/bin/pvbatch \
    "$TF_ROOT/scripts/pvbatch_run.py" --scene "$work/$2.json" --out "$work/out" --no-write 2>&1 |
    sed -n 's/^pvbatch_run: .* particles \([0-9]*\) wall \([0-9.]*\) s.*/\2 \1/p'
}
declare -A times
for ((r = 0; r < repeat; r++)); do
  for n in $ranks; do
    for scene in particles core; do
      read -r wall count < <(run "$n" "$scene")
      times[$n,$scene]+="$wall "
      echo "bench-mpi: ranks $n $scene: $wall s ($count particles at the last frame)"
    done
  done
done
stats() { tr ' ' '\n' <<< "$1" | sed '/^$/d' | sort -g | awk '{a[NR]=$1} END {printf "min %.2f s median %.2f s", a[1], a[int((NR+1)/2)]}'; }
echo "bench-mpi: $frames frames, $per_step particles a step, $repeat runs each, 1 OpenMP thread a rank ($(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg))"
for n in $ranks; do
  echo "bench-mpi: ranks $n: with particles $(stats "${times[$n,particles]}"); no particles $(stats "${times[$n,core]}")"
done
