#!/usr/bin/env bash
# Fuzzes every parser of outside input (fuzz/): configures build-fuzz/ with clang, ASan and UBSan
# (-DGW_FUZZ=ON), builds the fuzz targets and only the pipeline stages they link, makes the seed
# corpora (fuzz/make-corpus.sh), then runs each target for SECONDS (default 60), one at a time.
# Prints per target the executions run and the crashes found; exits 1 when any target crashed.
# A crashing input is left in build-fuzz/crashes/<target>/; make it a regression test
# (fuzz/regressions/<target>/, see fuzz/README.md).
#
#   scripts/fuzz.sh [SECONDS]              explore: every target, a new random seed each run
#   GW_FUZZ_ONLY="action sse" scripts/fuzz.sh 300
#   scripts/fuzz.sh --smoke                CI: seed 1 and a fixed number of inputs per target
#                                          (the same inputs on every machine, so a CI run is
#                                          reproducible: exploring finds bugs, CI guards fixes)
set -euo pipefail
cd "$(dirname "$0")/.."
SMOKE=0
if [ "${1:-}" = "--smoke" ]; then SMOKE=1; shift; fi
SECONDS_PER_TARGET=${1:-60}
BUILD=build-fuzz
JOBS=${GW_FUZZ_JOBS:-$(nproc)}
ALL_TARGETS="action plan_json settings answer sse ndjson pcd ply kitti_bin kitti_calib scene ros_messages ros_status foxglove bag mcap message_codecs json_bounded"
TARGETS=${GW_FUZZ_ONLY:-$ALL_TARGETS}

# clang with libFuzzer's runtime: Debian's clang and libclang-rt-14-dev (install-deps.sh --fuzz).
if ! echo 'extern "C" int LLVMFuzzerTestOneInput(const char*, unsigned long) { return 0; }' |
    clang++ -x c++ -fsanitize=fuzzer,address,undefined -o /dev/null - >/dev/null 2>&1; then
  bash scripts/install-deps.sh --fuzz
fi

started=$(date +%s)
# File by file (no unity batches): the fuzz build compiles only the stages its targets link, with
# clang and the sanitizers; the unity batches are the gcc build's speed-up.
CC=clang CXX=clang++ cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGW_FUZZ=ON \
  -DGW_UNITY_BUILD=OFF >"$BUILD.configure.log" 2>&1 || { cat "$BUILD.configure.log"; exit 2; }
ninja -C "$BUILD" -j "$JOBS" $(for t in $TARGETS; do echo "fuzz_$t"; done)
echo "fuzz: configured and built in $(( $(date +%s) - started )) s"
# The smoke starts from the committed seeds alone (a fresh corpus), exploring from the grown one.
CORPUS=$BUILD/corpus
if [ "$SMOKE" = 1 ]; then CORPUS=$BUILD/corpus-smoke; rm -rf "$CORPUS"; fi
bash fuzz/make-corpus.sh "$CORPUS" >/dev/null

export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:allocator_may_return_null=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
crashed=0
printf '%-14s %12s %10s %8s\n' target executions exec/s crashes
for t in $TARGETS; do
  dict=""
  case $t in
    action) dict=fuzz/dicts/action.dict ;;
    pcd|ply) dict=fuzz/dicts/pcd.dict ;;
    ros_status) dict=fuzz/dicts/ros_status.dict ;;
    plan_json|settings|answer|scene|ros_messages) dict=fuzz/dicts/json.dict ;;
  esac
  mkdir -p "$BUILD/crashes/$t" "$CORPUS/$t" "$BUILD/logs"
  log="$BUILD/logs/$t.log"
  before=$(ls "$BUILD/crashes/$t" | wc -l)
  budget=(-max_total_time="$SECONDS_PER_TARGET")
  if [ "$SMOKE" = 1 ]; then
    # Inputs per target: the parsers that go through files (PCL, images) are about 50x slower.
    case $t in pcd|ply|scene) inputs=1500 ;; answer) inputs=5000 ;; *) inputs=30000 ;; esac
    budget=(-seed=1 -runs="$inputs" -max_total_time=600)
  fi
  rc=0
  "$BUILD/fuzz/fuzz_$t" "$CORPUS/$t" ${dict:+-dict=$dict} "${budget[@]}" \
    -artifact_prefix="$BUILD/crashes/$t/" -print_final_stats=1 -timeout=10 -rss_limit_mb=2560 \
    -max_len=65536 -close_fd_mask=1 >"$log" 2>&1 || rc=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  [ -n "$runs" ] || runs=$(grep -o '^#[0-9]*' "$log" | tail -1 | tr -d '#')
  secs=$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "$log" | tail -1)
  crashes=$(( $(ls "$BUILD/crashes/$t" | wc -l) - before ))
  [ "$rc" -ne 0 ] && [ "$crashes" -eq 0 ] && crashes=1
  printf '%-14s %12s %10s %8s\n' "$t" "${runs:-0}" "$(( ${runs:-0} / ( ${secs:-$SECONDS_PER_TARGET} > 0 ? ${secs:-$SECONDS_PER_TARGET} : 1 ) ))" "$crashes"
  if [ "$crashes" -ne 0 ]; then
    crashed=1
    grep -m1 -A12 'ERROR: \|runtime error\|deadly signal' "$log" || tail -20 "$log"
    ls "$BUILD/crashes/$t"
  fi
done
exit "$crashed"
