#!/usr/bin/env bash
# Builds deltacast and renders the built-in volume on 4 ranks: out/frame.exr and out/frame.png.
# Usage: scripts/demo.sh [extra deltacast options...]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/scripts/setup.sh" "$here/build"
ranks=${DELTACAST_DEMO_RANKS:-4}
mpi_flags=(--oversubscribe)
[ "$(id -u)" -eq 0 ] && mpi_flags+=(--allow-run-as-root)
cd "$here"
mpirun "${mpi_flags[@]}" -np "$ranks" build/src/app/deltacast \
  --volume gaussian:128 --image 256x256 --output out/frame.exr --png out/frame.png "$@"
echo "deltacast demo: wrote $here/out/frame.exr and $here/out/frame.png"
