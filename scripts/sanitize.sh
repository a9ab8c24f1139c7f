#!/usr/bin/env bash
# The sanitizer job (Documentation/reliability.md): the engine and its tests built with
# AddressSanitizer (LeakSanitizer included) and UndefinedBehaviorSanitizer into build-asan/,
# then its ctest. Any sanitizer report fails the test that triggered it, and so this script.
#   scripts/sanitize.sh [ctest arguments...]
# TF_JOBS=N sets the build's parallelism (default: all cores); TF_ASAN_BUILD the folder.
# The ParaView layer (filters, plug-in, command line) is not built here: a sanitized build of
# a program linked against Debian's uninstrumented ParaView/VTK only checks our own code and
# takes much longer to build; the CLI is covered by the main build's tests.
set -euo pipefail
TF_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${TF_ASAN_BUILD:-$TF_ROOT/build-asan}"
JOBS="${TF_JOBS:-$(nproc)}"
bash "$TF_ROOT/scripts/setup.sh"
if [ ! -f "$BUILD/build.ninja" ]; then
  cmake -S "$TF_ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DTWISTERFORGE_ENABLE_PARAVIEW=OFF -DTWISTERFORGE_SANITIZE=ON -DTWISTERFORGE_OFFLOAD=OFF
fi
cmake --build "$BUILD" --parallel "$JOBS"
# halt on the first report; leaks are checked at exit (LeakSanitizer, part of ASan on Linux).
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-2}"
cd "$BUILD"
ctest --output-on-failure --timeout 900 -j "$JOBS" "$@"
