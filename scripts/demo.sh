#!/usr/bin/env bash
# Builds deltacast (the program and the libraries it links, nothing else) and renders the built-in
# volume on 4 ranks: out/frame.exr and out/frame.png, replaced when they exist.
# Usage: scripts/demo.sh [extra deltacast options...]
# DELTACAST_BUILD: the build folder (default build/); DELTACAST_DEMO_RANKS: the rank count (4).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${DELTACAST_BUILD:-"$here/build"}
"$here/scripts/setup.sh" --minimal --no-build
if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$here" -B "$build" -G Ninja
fi
cmake --build "$build" -j "$(nproc)" --target deltacast
cd "$here"
DELTACAST_BUILD=$build "$here/scripts/run.sh" -np "${DELTACAST_DEMO_RANKS:-4}" \
  --volume gaussian:128 --image 256x256 --output out/frame.exr --png out/frame.png --overwrite "$@"
