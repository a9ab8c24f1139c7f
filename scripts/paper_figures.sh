#!/usr/bin/env bash
# The user guide's pictures beside the paper's figures ("Side by side with the paper"): for
# each of the paper's Figs 1, 7-12, the matching scene of Data/scenes run by the command line
# up to the chosen time and its frame at that time rendered in the one look
# (twisterforge.look, through scripts/demo_render.py --time).
#
#   scripts/paper_figures.sh [--size WxH] [OUTDIR]
#
#   OUTDIR      where the pictures go (default: Documentation/images): paper_fig<N>.png, and
#               the user guide's scene pictures waterspout_sea.png, multivortex_wedge.png,
#               multivortex_wedge_core.png
#   --size WxH  picture size (default 960x540)
#
# The runs go to build/paper/<scene>/ (kept: a run already there up to the time is not run
# again; re-render one with demo_render.py --time).
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

size=960x540
if [ "${1:-}" = "--size" ]; then size="$2"; shift 2; fi
out="${1:-$TF_ROOT/Documentation/images}"
mkdir -p "$out"
tf_build >/dev/null

# picture                 scene                   time (s)  ground  extra options of demo_render.py
figures=(
  "paper_fig1              debris_cloud            4.0       land"
  "paper_fig7              waterspout_static       4.0       sea"
  "paper_fig8              curved_dynamic          4.0       land"
  "paper_fig9              expanding_funnel        4.0       land"
  "paper_fig10             life_cycle              4.0       land"
  "paper_fig11a            house_wedge             0.8       land    --close-up"
  "paper_fig11b            house_hourglass         0.8       land    --close-up"
  "paper_fig12             rough_terrain           5.0       land"
  "paper_fig14             fire_whirl              2.96      land"
  # The scene pictures of the user guide beside the paper's ("A waterspout over a moving
  # sea", "Suction vortices").
  "waterspout_sea          waterspout_sea          4.0       sea"
  "multivortex_wedge       multivortex_wedge       2.0       land"
  "multivortex_wedge_core  multivortex_wedge       2.0       land    --core-only"
)
plugin="$TF_BUILD/lib/paraview-plugins/TwisterForge/TwisterForge.so"
for line in "${figures[@]}"; do
  read -r picture scene time ground extra <<<"$line"
  json="$TF_ROOT/Data/scenes/$scene.json"
  run="$TF_BUILD/paper/$scene"
  # The frames up to `time` (frame k is at k times the scene's time.frame_interval).
  frames=$(python3 -c "import json, math; d = json.load(open('$json')).get('time', {}).get('frame_interval', 0.04); print(int(math.floor($time / d + 1e-9)) + 1)")
  echo "paper_figures: $picture: $scene to t = $time s ($frames frames)"
  if [ "$(ls "$run"/core_*.vtp 2>/dev/null | wc -l)" != "$frames" ]; then
    "$TF_BUILD/bin/twisterforge" run "$json" --out "$run" --overwrite --frames "$frames" \
      --quiet
  fi
  xvfb-run -a -s "-screen 0 1920x1080x24" /usr/bin/pvbatch "$TF_ROOT/scripts/demo_render.py" \
    --pvd "$run/tornado.pvd" --out "$run" --scene "$json" --size "$size" --time "$time" --ground "$ground" ${extra:-} \
    --plugin "$plugin" 2>&1 | grep -v "WARN\|^$" || true
  cp "$run/frame.png" "$out/$picture.png"
done
echo "paper_figures: the pictures are in $out"
