#!/usr/bin/env bash
# Installs every Debian package TwisterForge needs to build, test and run its demo.
# Idempotent: when everything is present it only checks (a second or two).
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build pkg-config git
  # ParaView 5.11 with its own VTK (MPI build)
  paraview paraview-dev python3-paraview
  # what find_package(ParaView) needs on Debian beyond paraview-dev
  qtbase5-dev libutfcpp-dev qttools5-dev libqt5svg5-dev qtxmlpatterns5-dev-tools
  libqt5x11extras5-dev libhdf5-openmpi-dev libopenmpi-dev libboost-dev libexpat1-dev
  libeigen3-dev libavcodec-dev libavformat-dev libavutil-dev libswscale-dev libavdevice-dev
  libavfilter-dev libswresample-dev libfreetype-dev libgdal-dev libgl2ps-dev libglew-dev
  libjpeg-dev liblz4-dev liblzma-dev libxml2-dev libnetcdf-dev libgl-dev libpng-dev python3-dev
  libtheora-dev libogg-dev libtiff-dev libx11-dev zlib1g-dev libdouble-conversion-dev
  python3-mpi4py libxt-dev libqt5opengl5-dev python3-numpy
  # the engine's libraries
  libembree-dev libcgal-dev libglm-dev nlohmann-json3-dev
  # the command line's flag parser
  libcli11-dev
  # the rigid solids: Bullet, its double-precision build (bullet-float64)
  libbullet-dev
  # tests and benchmarks (openmpi-bin: mpirun, for the MPI tests of the distributed engine)
  libgtest-dev libbenchmark-dev openmpi-bin
  # the fuzz job (scripts/fuzz.sh): clang with libFuzzer and its sanitizers
  clang-14 libclang-rt-14-dev
  # rendering without a display, screenshots
  xvfb xauth imagemagick mesa-utils
  # driving the GUI for the user guide's screenshots (Documentation/make_screenshots.sh)
  xdotool
  # OpenMP target offload (GCC 12, NVPTX)
  gcc-12-offload-nvptx
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "setup: installing ${#missing[@]} packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "setup: done"
