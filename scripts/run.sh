#!/usr/bin/env bash
# Runs deltacast on N ranks under Open MPI's mpirun, with what mpirun needs on a workstation:
# --allow-run-as-root when run as root, --oversubscribe (more ranks than cores) and --bind-to none
# (so that --threads can use the cores). Everything after -np N goes to deltacast unchanged.
#
#   scripts/run.sh -np N [deltacast options]
#
# The binary is $DELTACAST_BUILD/src/app/deltacast (DELTACAST_BUILD defaults to build/ next to
# the sources), else an installed deltacast on the PATH. DELTACAST_MPIRUN_FLAGS adds mpirun
# options (for example "--host a,b").
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${DELTACAST_BUILD:-"$here/build"}

die() {
  echo "run.sh: error: $*" >&2
  exit 2
}

[ $# -ge 2 ] && [ "$1" = "-np" ] || die "usage: scripts/run.sh -np N [deltacast options]"
ranks=$2
shift 2
[[ "$ranks" =~ ^[1-9][0-9]{0,5}$ ]] || die "-np '$ranks' is not a rank count (a whole number from 1)"

exe="$build/src/app/deltacast"
if [ ! -x "$exe" ]; then
  exe=$(command -v deltacast || true)
  [ -n "$exe" ] ||
    die "deltacast is not built: run scripts/setup.sh (or scripts/demo.sh), or install it (README, \"Installing\")"
fi
command -v mpirun > /dev/null || die "mpirun not found: run scripts/setup.sh (it installs openmpi-bin)"

mpi_flags=(--oversubscribe --bind-to none)
[ "$(id -u)" -eq 0 ] && mpi_flags+=(--allow-run-as-root)
# shellcheck disable=SC2086  # DELTACAST_MPIRUN_FLAGS is a list of words
exec mpirun "${mpi_flags[@]}" ${DELTACAST_MPIRUN_FLAGS:-} -np "$ranks" "$exe" "$@"
