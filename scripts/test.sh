#!/usr/bin/env bash
# Builds deltacast and runs its tests through ctest.
# Usage: scripts/test.sh [--normal] [--sanitize] [--fuzz] [--all] [ctest args...]
#   (no flag)   what CI runs: build-test with warnings as errors and every test (unit, MPI, the
#               fuzz corpora replayed), then --sanitize (the corpora replayed again under the
#               sanitizers); the libFuzzer run (--fuzz) only when asked, since a fresh clang build
#               of the libraries for 5 s of fuzzing per target cost 2m42s of the test command;
#               measured from a fresh clone on a 2-core machine, idle, no ccache, packages
#               already installed: 7m09s, every test passing (410 normal, 365 sanitizer unit and 32
#               sanitizer MPI tests; the last 84 s of it); on an earlier, slower machine of
#               the same kind: 13m33s and 15m57s, normal build 3m30s, sanitizer build 5m32s
#   --normal    the build-test suite only: every unit test, the MPI tests at their rank counts
#               (1 to 8), the bad-input matrix, determinism and signal tests at 1 and 4 ranks, the
#               fault test, the fuzz corpora replayed, and, with SimGrid installed, the SMPI
#               variant built in the same folder (its platform checks and an 8-rank run)
#   --sanitize  build-asan: address + undefined-behaviour sanitizers at -O1 with line tables only
#               (-g1: stack traces keep file and line; the default -O2 -g compiled 2.4x slower,
#               and this build was 19 of the test command's 42 minutes); every unit
#               test and MPI test, the bad-input matrix, determinism and signal tests at 4 ranks
#               only (every case runs there; the 1-rank copies re-test the same code and mpiexec's
#               process handling, which the normal suite covers), no SMPI variant; LeakSanitizer
#               on for every test but those labelled mpi
#   --fuzz      build-fuzz: clang + libFuzzer + sanitizers; each fuzz target for
#               DELTACAST_FUZZ_SECONDS (default 5) from its corpus (scripts/fuzz.sh runs longer)
#   --all       the normal suite, then --sanitize, then --fuzz (what CI ran before)
# Flags combine (--sanitize --fuzz runs both); ctest args go to every suite that runs.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

normal=0 sanitize=0 fuzz=0
while [ $# -gt 0 ]; do
  case "$1" in
    --normal) normal=1 ;;
    --sanitize) sanitize=1 ;;
    --fuzz) fuzz=1 ;;
    --all) normal=1 sanitize=1 fuzz=1 ;;
    *) break ;;
  esac
  shift
done
[ $normal -eq 0 ] && [ $sanitize -eq 0 ] && [ $fuzz -eq 0 ] && normal=1 sanitize=1

export OMPI_MCA_rmaps_base_oversubscribe=1
if [ "$(id -u)" -eq 0 ]; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi

# halt_on_error: a report fails the test instead of scrolling by.
asan_options=halt_on_error=1:detect_stack_use_after_return=1:check_initialization_order=1
sanitizer_env() {
  export ASAN_OPTIONS=detect_leaks=1:$asan_options
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
}
# Open MPI leaks allocations of its own at exit (from components it has dlclose'd by then, so the
# stacks end in "<unknown module>" after a frame or two and no suppression by library name can
# match them). Processes that call MPI_Init therefore run without LeakSanitizer; every other test,
# all of deltacast's libraries through the unit tests, keeps it.
mpi_sanitizer_env() {
  sanitizer_env
  export ASAN_OPTIONS=detect_leaks=0:$asan_options
}

if [ $normal -eq 1 ]; then
  build="$here/build-test"
  "$here/scripts/setup.sh" "$build" -DDELTACAST_WERROR=ON
  ctest --test-dir "$build" --output-on-failure -j 2 "$@"
fi

if [ $sanitize -eq 1 ]; then
  build="$here/build-asan"
  "$here/scripts/setup.sh" "$build" -DDELTACAST_WERROR=ON -DDELTACAST_SANITIZE=ON \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DDELTACAST_BUILD_BENCH=OFF
  (sanitizer_env && ctest --test-dir "$build" --output-on-failure -j 2 -LE mpi "$@")
  (mpi_sanitizer_env && ctest --test-dir "$build" --output-on-failure -j 2 -L mpi "$@")
fi

if [ $fuzz -eq 1 ]; then
  build="$here/build-fuzz"
  if ! command -v clang++ > /dev/null; then
    echo "deltacast test: the fuzz build needs clang (libFuzzer): apt-get install clang" >&2
    exit 1
  fi
  CC=clang CXX=clang++ cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DDELTACAST_FUZZ=ON -DDELTACAST_BUILD_BENCH=OFF -DDELTACAST_FUZZ_SECONDS="${DELTACAST_FUZZ_SECONDS:-5}"
  # Only the fuzz targets and their libraries: the rest of the tree is the sanitizer build's.
  cmake --build "$build" -j "$(nproc)" --target deltacast_fuzz_targets
  (sanitizer_env && ctest --test-dir "$build" --output-on-failure -j 2 -L fuzz "$@")
fi
