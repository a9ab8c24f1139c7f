#!/usr/bin/env bash
# Regenerates the key tables of Documentation/scene-file.md from the engine's key table
# (Kernels/Scene/SceneKeys.cpp) with twisterforge-keys. Run after adding or changing a key;
# the test Python.SceneKeys fails while the document is out of date.
#   scripts/update-scene-keys.sh [BUILD_DIR]      (default build/)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
keys="$build/bin/twisterforge-keys"
[ -x "$keys" ] || { echo "update-scene-keys: build first ($keys not found)" >&2; exit 1; }
python3 - "$keys" "$root/Documentation/scene-file.md" <<'PY'
import subprocess, sys
keys, doc = sys.argv[1], sys.argv[2]
table = subprocess.run([keys, "markdown"], check=True, capture_output=True, text=True).stdout
text = open(doc, encoding="utf-8").read()
begin, end = "<!-- BEGIN SCENE KEYS -->\n", "<!-- END SCENE KEYS -->"
a, b = text.index(begin) + len(begin), text.index(end)
open(doc, "w", encoding="utf-8").write(text[:a] + table + text[b:])
print("update-scene-keys: %s updated" % doc)
PY
