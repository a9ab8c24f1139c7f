#!/usr/bin/env bash
# The demo: builds TwisterForge, runs a tornado scene through the command line and renders
# PNG frames and a movie of it with ParaView, in the one look (twisterforge.look).
#
#   scripts/demo.sh [--frames N] [--every K] [--size WxH] [SCENE.json [OUTDIR]]
#
#   SCENE.json   the scene to run (default: Data/scenes/default.json)
#   OUTDIR       where to write (default: ./output/<scene file name without .json>)
#   --frames N   run only the first N frames (default: the scene's time.frames)
#   --every K    render every K-th frame only (default 1: every frame; the last is always rendered)
#   --size WxH   image size of the frames and the movie (default 1280x720)
#
# Writes OUTDIR/tornado.pvd with OUTDIR/core_NNNN.vtp (the time series; open the .pvd in
# ParaView), OUTDIR/frame_NNNN.png (frame NNNN of the run) and the movie OUTDIR/tornado.ogv
# (Ogg Theora, 25 frames a second), rendered by pvbatch under xvfb-run with ParaView's
# animation writer (scripts/demo_render.py), then prints where they are.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

usage() {
  sed -n '5,12p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
}

every=1
size=1280x720
frames=()
positional=()
while [ $# -gt 0 ]; do
  case "$1" in
    --frames) [ $# -ge 2 ] || { usage >&2; exit 2; }; frames=(--frames "$2"); shift 2 ;;
    --frames=*) frames=(--frames "${1#--frames=}"); shift ;;
    --every) [ $# -ge 2 ] || { usage >&2; exit 2; }; every="$2"; shift 2 ;;
    --every=*) every="${1#--every=}"; shift ;;
    --size) [ $# -ge 2 ] || { usage >&2; exit 2; }; size="$2"; shift 2 ;;
    --size=*) size="${1#--size=}"; shift ;;
    -h|--help) usage; exit 0 ;;
    -*) echo "demo: unknown option $1" >&2; usage >&2; exit 2 ;;
    *) positional+=("$1"); shift ;;
  esac
done
if [ ${#positional[@]} -gt 2 ]; then usage >&2; exit 2; fi
case "$every" in ''|*[!0-9]*|0) echo "demo: --every must be a whole number >= 1" >&2; exit 2 ;; esac

scene="${positional[0]:-$TF_ROOT/Data/scenes/default.json}"
if [ ! -f "$scene" ]; then
  echo "demo: no scene file \"$scene\"" >&2
  exit 1
fi
scene="$(cd "$(dirname "$scene")" && pwd)/$(basename "$scene")"
name="$(basename "$scene" .json)"
out="${positional[1]:-$PWD/output/$name}"

started=$SECONDS
tf_build

# 1. The simulation, by the command line: it writes every frame into a staging folder and
#    moves them into OUTDIR only when the whole run succeeded (on an error it exits non-zero,
#    and this script stops, leaving OUTDIR as it was).
echo "demo: running $scene"
mkdir -p "$out"
# --overwrite: the demo's folder holds the previous demo run; the command line replaces it and,
# once the new run succeeded, removes the old frames this run did not write. The old pictures
# go too.
"$TF_BUILD/bin/twisterforge" run "$scene" --out "$out" --overwrite "${frames[@]}"
rm -f "$out"/frame_*.png "$out"/tornado.ogv

# 2. The pictures, by pvbatch from the written series (read back, not simulated again): they
#    show exactly the files left behind, the simulation runs once (in the command line, at
#    full speed), and the frames can be re-rendered without simulating again. The plug-in is
#    loaded for its look (twisterforge.look). Debian's pvbatch (its Python is
#    /usr/bin/python3), under a virtual X server.
echo "demo: rendering frames and the movie (every $every, $size)"
xvfb-run -a -s "-screen 0 1920x1080x24" /usr/bin/pvbatch "$TF_ROOT/scripts/demo_render.py" \
  --pvd "$out/tornado.pvd" --out "$out" --scene "$scene" --every "$every" --size "$size" \
  --plugin "$TF_BUILD/lib/paraview-plugins/TwisterForge/TwisterForge.so"

pngs=("$out"/frame_*.png)
echo
echo "demo: done in $((SECONDS - started)) s"
printf '  %-32s %s\n' "time series (open in ParaView):" "$out/tornado.pvd" \
  "rendered frames (${#pngs[@]} PNG):" "$out/frame_*.png" \
  "the last frame:" "${pngs[${#pngs[@]}-1]}" \
  "the movie:" "$out/tornado.ogv"
