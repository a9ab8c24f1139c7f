#!/usr/bin/env bash
# The fuzz job (Documentation/reliability.md): builds Testing/Fuzz/FuzzScene with clang's
# libFuzzer + AddressSanitizer + UndefinedBehaviorSanitizer into build-fuzz/ and runs it for a
# bounded time on a copy of the seed corpus Testing/Fuzz/corpus/ (valid and broken scenes,
# binary curve/profile inputs). Any crash, sanitizer report, leak, timeout or out-of-memory
# fails the job; the input that caused it is kept in build-fuzz/artifacts/.
#   scripts/fuzz.sh [SECONDS]        default TF_FUZZ_SECONDS or 45 (at most 60 in CI)
set -euo pipefail
TF_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${TF_FUZZ_BUILD:-$TF_ROOT/build-fuzz}"
SECONDS_TO_RUN="${1:-${TF_FUZZ_SECONDS:-45}}"
bash "$TF_ROOT/scripts/setup.sh"
CXX_FUZZ="$(command -v clang++-14 || command -v clang++ || true)"
if [ -z "$CXX_FUZZ" ]; then
  echo "fuzz: clang++ not found (scripts/setup.sh installs clang-14 and libclang-rt-14-dev)" >&2
  exit 1
fi
if [ ! -f "$BUILD/build.ninja" ]; then
  cmake -S "$TF_ROOT/Testing/Fuzz" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_COMPILER="$CXX_FUZZ"
fi
cmake --build "$BUILD" --parallel "${TF_JOBS:-$(nproc)}"
# A scratch corpus: the seeds stay as committed, what the fuzzer finds stays in build-fuzz/.
rm -rf "$BUILD/corpus" "$BUILD/artifacts"
mkdir -p "$BUILD/corpus" "$BUILD/artifacts"
cp "$TF_ROOT"/Testing/Fuzz/corpus/* "$BUILD/corpus/"
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
echo "fuzz: FuzzScene for ${SECONDS_TO_RUN} s on $(ls "$BUILD/corpus" | wc -l) seeds"
set +e
"$BUILD/FuzzScene" -max_total_time="$SECONDS_TO_RUN" -timeout=10 -rss_limit_mb=2048 \
  -max_len=16384 -print_final_stats=1 -artifact_prefix="$BUILD/artifacts/" \
  -dict="$TF_ROOT/Testing/Fuzz/scene.dict" "$BUILD/corpus" 2>&1 | tee "$BUILD/fuzz.log" | grep -v "^#[0-9]*.*\(NEW\|REDUCE\|pulse\)"
rc=${PIPESTATUS[0]}
set -e
if [ "$rc" -ne 0 ]; then
  echo "fuzz: FAILED (exit $rc); the input is in $BUILD/artifacts/:" >&2
  ls -l "$BUILD/artifacts/" >&2
  exit 1
fi
echo "fuzz: passed ($(grep -o 'stat::number_of_executed_units: *[0-9]*' "$BUILD/fuzz.log" | grep -o '[0-9]*$') inputs, no failure)"
