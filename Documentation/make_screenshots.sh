#!/usr/bin/env bash
# Takes the user guide's screenshots from the real ParaView GUI under xvfb:
#   Documentation/images/gui_overview.png   the whole window: pipeline, Properties, views
#   Documentation/images/gui_core_points.png the Properties panel: Scene and the core's spline
#   Documentation/images/gui_funnel.png      the Properties panel: Funnel (keyframes, preset)
# Usage: Documentation/make_screenshots.sh [BUILD_DIR]   (needs xvfb-run, xdotool, imagemagick)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${1:-$ROOT/build}"
IMAGES="$ROOT/Documentation/images"
TMP="$(mktemp -d)"
export TWISTERFORGE_SOURCE_DIR="$ROOT"
export TWISTERFORGE_PLUGIN="$BUILD/lib/paraview-plugins/TwisterForge/TwisterForge.so"

cat > "$TMP/drive.sh" <<DRIVE
set -x
sleep 75                                   # the GUI starts and computes frame 10
xdotool mousemove 292 700 mousedown 1 mousemove 350 700 sleep 0.3 mousemove 430 700 sleep 0.3 mouseup 1
sleep 2
xdotool mousemove 75 196 click 1           # select the Tornado in the Pipeline Browser
sleep 2
xdotool mousemove 800 600 click 1          # make the render view active (and render it)
sleep 2
xdotool mousemove 18 747 click 1           # Show Spline: the core's handles in the view
sleep 8
import -window root "$TMP/overview.png"
xdotool mousemove 150 800 click 5 click 5
sleep 1
import -window root "$TMP/core.png"
for i in \$(seq 12); do xdotool click 5; sleep 0.1; done
sleep 1
import -window root "$TMP/funnel.png"
kill \$(pgrep -n -x paraview) || true
DRIVE

timeout 400 xvfb-run -a -s "-screen 0 1600x1000x24" bash -c \
  "paraview --dr -geometry 1600x1000+0+0 --script='$ROOT/Documentation/screenshots_gui.py' & bash '$TMP/drive.sh'; wait" \
  > "$TMP/log" 2>&1 || true
cp "$TMP/overview.png" "$IMAGES/gui_overview.png"
convert "$TMP/core.png" -crop 440x600+0+400 +repage "$IMAGES/gui_core_points.png"
convert "$TMP/funnel.png" -crop 440x600+0+400 +repage "$IMAGES/gui_funnel.png"
ls -la "$IMAGES"/gui_*.png
