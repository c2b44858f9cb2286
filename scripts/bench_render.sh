#!/usr/bin/env bash
# Render speed table: ms per frame and samples per second of the block ray caster for the built-in
# Gaussian field at 64^3 .. 256^3, 256^2 image, default perspective view, step 0.5 voxel, iso,
# dvr and shaded dvr, each acceleration off and on, 1 and 2 threads. One rank (the whole volume as one block).
#
#   scripts/bench_render.sh [BUILD_DIR] [render_bench --table options...]
#   e.g. scripts/bench_render.sh build --sizes 128,192 --frames 10
#
# Whole frames of the real program (render + redistribution + composite + gather at 1..8 ranks)
# are timed by scripts/bench_frames.py. Builds render_bench in BUILD_DIR (default: build) if needed. Wall-clock numbers: run it on an
# otherwise idle machine, since other processes on the same cores inflate them.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"
[[ $# -gt 0 ]] && shift
if [[ ! -f "$build/build.ninja" && ! -f "$build/Makefile" ]]; then
  cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "$build" --target render_bench -j2 >/dev/null
exe="$build/bench/render_bench"
[[ -x "$exe" ]] || { echo "render_bench was not built (is Google Benchmark installed?)" >&2; exit 1; }
echo "# $(uname -m), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
"$exe" --table "$@"
