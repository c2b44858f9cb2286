#!/usr/bin/env bash
# Installs a built tree into a scratch prefix, then configures, builds and runs
# example/ (a project outside the tree) against the installed package.
#   install_test.sh BUILD_DIR SCRATCH_DIR [cmake generator]
set -euo pipefail
build=$1 scratch=$2 generator=${3:-Ninja}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
rm -rf "$scratch"
cmake --install "$build" --prefix "$scratch/prefix" > /dev/null
for header in options.h frame_loop.h sim_options.h; do
  if [ -e "$scratch/prefix/include/deltacast/$header" ]; then
    echo "install_test: the program's own header $header was installed" >&2
    exit 1
  fi
done
cmake -S "$here/example" -B "$scratch/build" -G "$generator" \
  -DCMAKE_PREFIX_PATH="$scratch/prefix" > /dev/null
cmake --build "$scratch/build" > /dev/null
"$scratch/build/render_and_route"
