#!/usr/bin/env bash
# Builds TwisterForge and runs every test (engine, command line, pvpython, rendering).
#   scripts/test.sh [ctest arguments...]     e.g. scripts/test.sh -R Filament
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
tf_build
cd "$TF_BUILD"
ctest --output-on-failure --timeout 600 -j "$(nproc)" "$@"
