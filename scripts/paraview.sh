#!/usr/bin/env bash
# Starts the ParaView GUI with the TwisterForge plug-in loaded: scripts/paraview.sh [PARAVIEW
# OPTIONS...], e.g. scripts/paraview.sh --script=my.py or scripts/paraview.sh --dr.
#
# Builds first when build/ has no plug-in yet (scripts/common.sh: installs what is missing,
# configures, builds), else brings the plug-in up to date (an incremental build: nothing to do
# when nothing changed). The plug-in is loaded through the plugins file the build writes,
# build/lib/paraview-plugins/TwisterForge.plugins.xml (PV_PLUGIN_CONFIG_FILE): it then shows
# in Tools > Manage Plugins as loaded, Auto Load ticked, with its toolbar (TwisterForge: Apply
# Profile Preset) and its Sources > TwisterForge menu. (ParaView 5.11 has no --plugin-load
# option and ignores unknown options without a word.) TF_BUILD=DIR uses another build folder.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

plugins_file="$TF_BUILD/lib/paraview-plugins/TwisterForge.plugins.xml"
plugin="$TF_BUILD/lib/paraview-plugins/TwisterForge/TwisterForge.so"
if [ ! -f "$plugins_file" ] || [ ! -f "$plugin" ] || [ ! -f "$TF_BUILD/build.ninja" ]; then
  tf_build >&2
else
  cmake --build "$TF_BUILD" --target TwisterForge >&2
fi

export PV_PLUGIN_CONFIG_FILE="$plugins_file${PV_PLUGIN_CONFIG_FILE:+:$PV_PLUGIN_CONFIG_FILE}"
exec paraview "$@"
