# Sourced by demo.sh and test.sh: installs what is missing, then configures and builds the
# project into build/ (incrementally: a second run only rebuilds what changed).
set -euo pipefail

TF_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
TF_BUILD="${TF_BUILD:-$TF_ROOT/build}"

tf_build() {
  bash "$TF_ROOT/scripts/setup.sh"
  # ParaView's Python is Debian's: make sure CMake finds /usr/bin/python3, not another one
  # earlier on PATH.
  local python=/usr/bin/python3
  if [ ! -f "$TF_BUILD/build.ninja" ]; then
    cmake -S "$TF_ROOT" -B "$TF_BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DPython3_EXECUTABLE="$python" "$@"
  fi
  cmake --build "$TF_BUILD" --parallel "$(nproc)"
}
