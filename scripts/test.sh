#!/usr/bin/env bash
# Builds deltacast with warnings as errors and runs every test (unit and MPI) through ctest.
# Usage: scripts/test.sh [ctest args...]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="$here/build-test"
"$here/scripts/setup.sh" "$build" -DDELTACAST_WERROR=ON
export OMPI_MCA_rmaps_base_oversubscribe=1
if [ "$(id -u)" -eq 0 ]; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi
ctest --test-dir "$build" --output-on-failure -j 2 "$@"
