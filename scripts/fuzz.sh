#!/usr/bin/env bash
# Fuzzes every parser of outside input (fuzz/): configures build-fuzz/ with clang, ASan and UBSan
# (-DGW_FUZZ=ON), builds the fuzz targets and only the pipeline stages they link, makes the seed
# corpora (fuzz/make-corpus.sh), then runs each target. Prints per target the executions run,
# exec/s, wall seconds and the crashes found; exits 1 when any target crashed.
# A crashing input is left in build-fuzz/crashes/<target>/; make it a regression test
# (fuzz/regressions/<target>/, see fuzz/README.md).
#
#   scripts/fuzz.sh [SECONDS]              explore: every target for SECONDS (default 60), a new
#                                          random seed each run
#   scripts/fuzz.sh --runs 1000000         long run: every target until it has run that many inputs
#   GW_FUZZ_ONLY="action sse" scripts/fuzz.sh 300
#   GW_FUZZ_PARALLEL=2 scripts/fuzz.sh --runs 1000000   two targets at a time (default 1)
#   GW_FUZZ_RESULTS=DIR                    where the per-target result lines go (default
#                                          build-fuzz/results; two runs at once need two)
#   scripts/fuzz.sh --smoke                CI: seed 1 and a fixed number of inputs per target
#                                          (the same inputs on every machine, so a CI run is
#                                          reproducible: exploring finds bugs, CI guards fixes)
# The fuzzers run under nice -n 10 (GW_FUZZ_NICE); the build uses GW_FUZZ_JOBS cores (default all).
set -euo pipefail
cd "$(dirname "$0")/.."
SMOKE=0
RUNS=0
if [ "${1:-}" = "--smoke" ]; then SMOKE=1; shift; fi
if [ "${1:-}" = "--runs" ]; then RUNS=${2:?--runs needs a number}; shift 2; fi
SECONDS_PER_TARGET=${1:-60}
# The smoke runs two targets at a time where there are two cores (CI's runner has 2).
PARALLEL=${GW_FUZZ_PARALLEL:-$([ "$SMOKE" = 1 ] && [ "$(nproc)" -ge 2 ] && echo 2 || echo 1)}
NICE=${GW_FUZZ_NICE:-10}
BUILD=build-fuzz
JOBS=${GW_FUZZ_JOBS:-$(nproc)}
ALL_TARGETS="action plan_json settings answer sse ndjson pcd ply kitti_bin kitti_calib scene ros_messages ros_status
  foxglove bag mcap message_codecs json_bounded intrinsics trajectory image_decode coco_masks mask_images kitti_labels
  scene_file task_goal completion ollama http_headers session approval operator_keys urdf sim_faults archive
  feedback_cache eval_files prompt_template recording_topics replan_plan workbench_session"
TARGETS=${GW_FUZZ_ONLY:-$ALL_TARGETS}

# clang with libFuzzer's runtime: Debian's clang and libclang-rt-14-dev (install-deps.sh --fuzz).
if ! echo 'extern "C" int LLVMFuzzerTestOneInput(const char*, unsigned long) { return 0; }' |
    clang++ -x c++ -fsanitize=fuzzer,address,undefined -o /dev/null - >/dev/null 2>&1; then
  bash scripts/install-deps.sh --fuzz
fi

started=$(date +%s)
# File by file (no unity batches): the fuzz build compiles only the stages its targets link, with
# clang and the sanitizers; the unity batches are the gcc build's speed-up.
# GW_FUZZ_NO_BUILD=1 runs the targets as they are built (while another build of them goes on).
if [ "${GW_FUZZ_NO_BUILD:-0}" != 1 ]; then
  CC=clang CXX=clang++ cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGW_FUZZ=ON \
    -DGW_UNITY_BUILD=OFF >"$BUILD.configure.log" 2>&1 || { cat "$BUILD.configure.log"; exit 2; }
  ninja -C "$BUILD" -j "$JOBS" $(for t in $TARGETS; do echo "fuzz_$t"; done)
  echo "fuzz: configured and built in $(( $(date +%s) - started )) s"
fi
# The smoke starts from the committed seeds alone (a fresh corpus), exploring from the grown one.
CORPUS=$BUILD/corpus
if [ "$SMOKE" = 1 ]; then CORPUS=$BUILD/corpus-smoke; rm -rf "$CORPUS"; fi
bash fuzz/make-corpus.sh "$CORPUS" >/dev/null

ASAN_DEFAULT=abort_on_error=1:detect_leaks=1:allocator_may_return_null=1
# Long runs: a smaller quarantine, short allocation stacks and no fill of new blocks make ASan about
# 3x faster on these allocation-heavy parsers (reproducing a crash file runs with the defaults).
[ "$RUNS" -gt 0 ] && ASAN_DEFAULT=$ASAN_DEFAULT:quarantine_size_mb=16:malloc_context_size=2:max_malloc_fill_size=0
export ASAN_OPTIONS=${ASAN_OPTIONS:-$ASAN_DEFAULT}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
RESULTS=${GW_FUZZ_RESULTS:-$BUILD/results}
rm -rf "$RESULTS"
mkdir -p "$RESULTS" "$BUILD/logs"

dict_of() {
  case $1 in
    action) echo fuzz/dicts/action.dict ;;
    pcd|ply) echo fuzz/dicts/pcd.dict ;;
    ros_status) echo fuzz/dicts/ros_status.dict ;;
    intrinsics) echo fuzz/dicts/intrinsics.dict ;;
    task_goal) echo fuzz/dicts/task.dict ;;
    urdf) echo fuzz/dicts/urdf.dict ;;
    http_headers) echo fuzz/dicts/http.dict ;;
    prompt_template) echo fuzz/dicts/prompt.dict ;;
    plan_json|settings|answer|scene|scene_file|ros_messages|completion|ollama|session|approval|\
      sim_faults|eval_files|coco_masks|feedback_cache|archive|operator_keys|recording_topics|workbench_session)
      echo fuzz/dicts/json.dict ;;
    replan_plan) echo fuzz/dicts/replan.dict ;;
  esac
}
# Longest input per target: the loaders that go through files and third-party readers (PCL,
# rosbag, OpenCV) spend their time in writing and re-reading the file, so they get less room.
max_len_of() {
  case $1 in
    pcd|ply|image_decode|mask_images) echo 8192 ;;
    scene|scene_file|bag) echo 16384 ;;
    *) echo 65536 ;;
  esac
}

fuzz_one() {  # fuzz_one TARGET: runs it, writes "target runs exec/s seconds crashes" to RESULTS
  local t=$1 dict log before budget inputs rc=0 runs secs crashes t0 t1
  dict=$(dict_of "$t")
  [ -n "$dict" ] && [ ! -f "$dict" ] && dict=""
  mkdir -p "$BUILD/crashes/$t" "$CORPUS/$t"
  log="$BUILD/logs/$t.log"
  before=$(ls "$BUILD/crashes/$t" | wc -l)
  budget=(-max_total_time="$SECONDS_PER_TARGET")
  if [ "$SMOKE" = 1 ]; then
    # Inputs per target: the parsers that go through files (PCL, images) are about 50x slower.
    # The second round's targets (files, archives, templates) get fewer: the smoke guards the fixes,
    # the long runs (--runs) explore.
    case $t in
      pcd|ply|scene|scene_file) inputs=1500 ;;
      archive|prompt_template|session|mask_images|operator_keys|eval_files|image_decode) inputs=2000 ;;
      answer|intrinsics|trajectory|approval|urdf|feedback_cache|coco_masks|kitti_labels|recording_topics|task_goal|\
        replan_plan|workbench_session)
        inputs=5000 ;;
      completion|ollama|http_headers|sim_faults) inputs=10000 ;;
      *) inputs=30000 ;;
    esac
    budget=(-seed=1 -runs="$inputs" -max_total_time=600)
  elif [ "$RUNS" -gt 0 ]; then
    budget=(-runs="$RUNS")
  fi
  # urdfdom's parseURDF leaks the links of a URDF it refuses when the joints form a loop (a
  # shared_ptr cycle inside the library; the product reports the file as not a URDF): no leak
  # check for that target (see fuzz/README.md).
  local extra=() asan=$ASAN_OPTIONS
  # It also reports each refused file on stderr (console_bridge): closed for it (libFuzzer and
  # the sanitizers keep their own copy of stderr for their reports).
  if [ "$t" = urdf ]; then extra=(-detect_leaks=0 -close_fd_mask=3); asan=$asan:detect_leaks=0; fi
  t0=$(date +%s.%N)
  ASAN_OPTIONS=$asan nice -n "$NICE" "$BUILD/fuzz/fuzz_$t" "$CORPUS/$t" ${dict:+-dict=$dict} "${budget[@]}" \
    -artifact_prefix="$BUILD/crashes/$t/" -print_final_stats=1 -timeout=10 -rss_limit_mb=2560 \
    -max_len="$(max_len_of "$t")" -close_fd_mask=1 "${extra[@]}" >"$log" 2>&1 || rc=$?
  t1=$(date +%s.%N)
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  [ -n "$runs" ] || runs=$(grep -o '^#[0-9]*' "$log" | tail -1 | tr -d '#')
  secs=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.0f", b - a }')
  crashes=$(( $(ls "$BUILD/crashes/$t" | wc -l) - before ))
  [ "$rc" -ne 0 ] && [ "$crashes" -eq 0 ] && crashes=1
  echo "$t ${runs:-0} $(( ${runs:-0} / ( secs > 0 ? secs : 1 ) )) $secs $crashes" >"$RESULTS/$t"
  printf '%-16s %12s %10s %8s %8s\n' $(cat "$RESULTS/$t")
  if [ "$crashes" -ne 0 ]; then
    grep -m1 -A12 'ERROR: \|runtime error\|deadly signal' "$log" || tail -20 "$log"
    ls "$BUILD/crashes/$t"
  fi
}

printf '%-16s %12s %10s %8s %8s\n' target executions exec/s seconds crashes
for t in $TARGETS; do
  if [ "$PARALLEL" -gt 1 ]; then
    while [ "$(jobs -rp | wc -l)" -ge "$PARALLEL" ]; do wait -n || true; done
    fuzz_one "$t" &
  else
    fuzz_one "$t"
  fi
done
wait
crashed=0
total=0
for t in $TARGETS; do
  read -r _ runs _ _ crashes <"$RESULTS/$t"
  total=$((total + runs))
  [ "$crashes" -ne 0 ] && crashed=1
done
echo "fuzz: $(echo $TARGETS | wc -w) targets, $total executions, $(( $(date +%s) - started )) s in all"
exit "$crashed"
