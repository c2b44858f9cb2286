#!/usr/bin/env bash
# Installs what deltacast needs on a Debian machine (only what is missing), then configures and
# builds everything (tests and benchmarks included).
#
#   scripts/setup.sh [--minimal] [--no-build] [BUILD_DIR] [extra cmake args...]
#
#   --minimal   only the packages that build and run deltacast (what scripts/demo.sh needs):
#               no SimGrid, Google Benchmark, clang (the fuzz build), clang-format or Python plots
#   --no-build  install only
# BUILD_DIR defaults to build/ next to the sources. apt-get waits up to 10 minutes for a lock held
# by another apt (a fresh machine's unattended upgrades) instead of failing at once.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

minimal=0 build_it=1
while [ $# -gt 0 ]; do
  case "$1" in
    --minimal) minimal=1 ;;
    --no-build) build_it=0 ;;
    *) break ;;
  esac
  shift
done
build=${1:-"$here/build"}
shift || true

packages=(cmake ninja-build g++ pkg-config python3
          libopenmpi-dev openmpi-bin
          libopenexr-dev libglm-dev libcli11-dev nlohmann-json3-dev
          libgtest-dev libpng-dev zlib1g-dev)
if [ $minimal -eq 0 ]; then
  packages+=(libbenchmark-dev                  # bench/
             libsimgrid-dev                    # SimGrid SMPI: the simulated Delta (scripts/delta.sh)
             clang libclang-rt-14-dev          # clang and its runtimes: the libFuzzer build (test.sh)
             clang-format-14                   # the C++ style of .clang-format, run before each commit
             python3-numpy python3-matplotlib) # the experiment drivers' tables and plots (scripts/)
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "deltacast setup: installing ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  apt_flags=(-o DPkg::Lock::Timeout=600)
  "${sudo_cmd[@]}" apt-get "${apt_flags[@]}" update -qq
  "${sudo_cmd[@]}" apt-get "${apt_flags[@]}" install -y -qq --no-install-recommends "${missing[@]}"
fi

[ $build_it -eq 1 ] || exit 0
cmake -S "$here" -B "$build" -G Ninja "$@"
cmake --build "$build" -j "$(nproc)"
