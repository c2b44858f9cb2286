#!/usr/bin/env bash
# Runs deltacast on a simulated Delta: SimGrid's SMPI runs N ranks as N nodes of the virtual mesh,
# with every phase timed in simulated time (docs/ARCHITECTURE.md, "The simulated Delta").
#
#   scripts/delta.sh -np N [--whole-delta] [deltacast options]
#   scripts/delta.sh --build-only
#
# Builds the SMPI variant first when it is missing or stale: the targets deltacast_smpi,
# deltacast-platform and deltacast_simgrid_platform of the build folder $DELTACAST_SMPI_BUILD
# (default: build next to the sources, which scripts/setup.sh builds whole). Then it writes the
# network and hostfile for N ranks from the same options (deltacast-platform: --mesh, --topology,
# --link-mbps, --node-channel-mbps, --hop-latency-us, --message-overhead-us,
# --receive-overhead-us) and runs smpirun on the platform plugin that builds that network, with
# the --cfg options that go with them.
# --whole-delta puts the run's mesh in a corner of the Delta's whole 16 x 32 compute mesh.
# DELTACAST_SMPI_FLAGS adds smpirun options (for example "--cfg=smpi/display-timing:yes").
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${DELTACAST_SMPI_BUILD:-"$here/build"}

die() {
  echo "delta.sh: error: $*" >&2
  exit 2
}

ranks="" build_only=0 whole=()
while [ $# -gt 0 ]; do
  case "$1" in
    -np)
      [ $# -ge 2 ] || die "-np needs a rank count"
      ranks=$2
      shift 2
      ;;
    --build-only)
      build_only=1
      shift
      ;;
    --whole-delta)
      whole=(--whole-delta)
      shift
      ;;
    *) break ;;
  esac
done
if [ $build_only -eq 0 ] && [ -z "$ranks" ]; then
  die "give -np N (the simulated node count), then deltacast's options"
fi
command -v smpirun > /dev/null ||
  die "smpirun not found: install SimGrid (apt-get install libsimgrid-dev)"

if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$here" -B "$build" -G Ninja > "$build.configure.log" 2>&1 ||
    { cat "$build.configure.log" >&2; die "configuring the build in $build failed"; }
  rm -f "$build.configure.log"
fi
grep -q '^DELTACAST_HAVE_SMPI:INTERNAL=ON$' "$build/CMakeCache.txt" ||
  die "the build in $build has no SMPI variant (configured with DELTACAST_WITH_SMPI=OFF or" \
    "the sanitizers); give another folder in DELTACAST_SMPI_BUILD"
# A no-op when nothing changed.
cmake --build "$build" --target deltacast_smpi deltacast-platform deltacast_simgrid_platform \
  > "$build.build.log" 2>&1 ||
  { tail -n 30 "$build.build.log" >&2; die "building the SMPI variant in $build failed"; }
rm -f "$build.build.log"
[ $build_only -eq 1 ] && exit 0

work=$(mktemp -d "${TMPDIR:-/tmp}/deltacast-smpi.XXXXXX")
trap 'rm -rf "$work"' EXIT
# Checks deltacast's options for N ranks too: a bad one is reported here, once.
cfg=$("$build/src/app/deltacast-platform" -np "$ranks" --network "$work/network" \
  --hostfile "$work/hostfile" "${whole[@]}" "$@") || exit 2
cfg_flags=()
while IFS= read -r line; do cfg_flags+=("--cfg=$line"); done <<< "$cfg"
# shellcheck disable=SC2086  # DELTACAST_SMPI_FLAGS is a list of words
DELTACAST_SIMGRID_NETWORK="$work/network" smpirun -quiet -np "$ranks" \
  -platform "$build/src/mesh_map/libdeltacast_simgrid_platform.so" -hostfile "$work/hostfile" \
  "${cfg_flags[@]}" --log=root.thres:warning --log=smpi_kernel.thres:error \
  ${DELTACAST_SMPI_FLAGS:-} \
  "$build/src/app/smpi/deltacast" "$@"
