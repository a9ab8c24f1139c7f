#!/usr/bin/env bash
# Takes the user guide's screenshots from the real ParaView GUI under Xvfb, started the README's
# way (scripts/paraview.sh) after the README's steps (Sources > TwisterForge > Tornado, Apply;
# the animation at t = 2 s), Documentation/screenshots_gui.py doing the clicks:
#   Documentation/images/gui_overview.png    the whole window: pipeline, Properties, views
#   Documentation/images/gui_core_points.png the Properties panel's first view (Core, Funnel, ...)
# Usage: Documentation/make_screenshots.sh   (needs Xvfb and imagemagick: scripts/setup.sh)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
IMAGES="$ROOT/Documentation/images"
TMP="$(mktemp -d)"
DISPLAY_NUMBER=$((300 + RANDOM % 500))
Xvfb ":$DISPLAY_NUMBER" -screen 0 1600x1000x24 -nolisten tcp > "$TMP/xvfb.log" 2>&1 &
XVFB=$!
trap 'kill $XVFB 2>/dev/null || true; rm -rf "$TMP"' EXIT
sleep 2
export DISPLAY=":$DISPLAY_NUMBER" TWISTERFORGE_SOURCE_DIR="$ROOT" TWISTERFORGE_GUI_LOG="$TMP/gui.log"
"$ROOT/scripts/paraview.sh" --dr -geometry 1600x1000+0+0 \
  --script="$ROOT/Documentation/screenshots_gui.py" > "$TMP/paraview.log" 2>&1 &
PARAVIEW=$!
for _ in $(seq 600); do
  grep -q "ready" "$TMP/gui.log" 2>/dev/null && break
  kill -0 $PARAVIEW 2>/dev/null || { cat "$TMP/paraview.log" "$TMP/gui.log"; exit 1; }
  sleep 1
done
grep -q "ready" "$TMP/gui.log" || { echo "the GUI did not get ready" >&2; exit 1; }
sleep 8   # the views paint
import -window root "$TMP/overview.png"
kill $PARAVIEW 2>/dev/null || true
cp "$TMP/overview.png" "$IMAGES/gui_overview.png"
convert "$TMP/overview.png" -crop 300x560+0+430 +repage "$IMAGES/gui_core_points.png"
ls -la "$IMAGES"/gui_overview.png "$IMAGES"/gui_core_points.png
