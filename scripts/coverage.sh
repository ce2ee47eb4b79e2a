#!/usr/bin/env bash
# Line and branch coverage per stage (pipeline/<stage>), measured with gcovr (Debian's gcovr,
# scripts/install-deps.sh). Not a CI step: a second build and a run of the tests.
#
#   scripts/coverage.sh [--tests REGEX] [--gui] [--full] [--build-only] [--report-only] [--no-reset]
#
# build-cov holds the stage libraries compiled with --coverage at -O0 (its own configure, the
# hot stages keep their -O3). By default the tests are not compiled again: the objects of the warm
# build (build/, brought up to date first) are relinked against build-cov's libraries, since only
# the code under pipeline/ is measured. --full builds and runs the tests inside build-cov instead
# (the whole test build again, an hour or more of CPU). --tests limits the run to a ctest regex;
# the _gui_tests run only with --gui (under Xvfb); --no-reset adds a run's counts to the last
# run's (two runs over two regexes give one report). Environment: GW_BUILD (default build),
# GW_COV_BUILD (default build-cov), JOBS (default 2), all at nice 15.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${GW_BUILD:-$root/build}"
cov="${GW_COV_BUILD:-$root/build-cov}"
jobs="${JOBS:-2}"
build_only=0; full=0; pass=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build-only) build_only=1 ;;
    --full) full=1; pass+=(--full) ;;
    --gui|--report-only|--no-reset) pass+=("$1") ;;
    --tests) pass+=(--tests "$2"); shift ;;
    *) echo "coverage.sh: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done

if [ ! -f "$cov/build.ninja" ]; then
  nice -n 15 cmake -S "$root" -B "$cov" -G Ninja -DCMAKE_BUILD_TYPE=None \
    "-DCMAKE_CXX_FLAGS=-O0 --coverage" "-DCMAKE_C_FLAGS=-O0 --coverage" \
    -DCMAKE_EXE_LINKER_FLAGS=--coverage -DGW_WARNINGS_AS_ERRORS=OFF -DGW_TEST_DEBUG_INFO=-g0
fi
# Every folder of pipeline/ with a CMakeLists.txt is a stage (cmake/stages.cmake).
stages=$(for f in "$root"/pipeline/*/CMakeLists.txt; do basename "$(dirname "$f")"; done)
targets=()
for s in $stages; do targets+=("gw_$s"); done
start=$(date +%s)
if [ "$full" = 1 ]; then
  nice -n 15 cmake --build "$cov" -j "$jobs"
else
  nice -n 15 cmake --build "$cov" -j "$jobs" --target "${targets[@]}"
fi
echo "coverage build: $(( $(date +%s) - start )) s"
[ "$build_only" = 1 ] && exit 0
nice -n 15 python3 "$root/scripts/coverage.py" --root "$root" --build "$build" --cov "$cov" \
  --jobs "$jobs" "${pass[@]}"
