#!/usr/bin/env bash
# Builds the seed corpora of the fuzz targets into OUT/<target>/ (default build-fuzz/corpus):
# the small seeds committed in fuzz/seeds/, the test cases (tests/plan/cases, tests/models/data,
# the action texts of the test suite) and short prefixes of the real sensor files in ../shared/data.
# Files the fuzzer added to OUT earlier are kept: the corpus grows from run to run.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-build-fuzz/corpus}
DATA=${GW_DATA_DIR:-../shared/data}
SEEDS=fuzz/seeds
mkdir -p "$OUT"

seed() {  # seed TARGET NAME < bytes
  mkdir -p "$OUT/$1"
  cat > "$OUT/$1/$2"
}
copy_seeds() {  # copy_seeds TARGET [FOLDER]: every committed seed of FOLDER (default TARGET)
  local from="$SEEDS/${2:-$1}"
  mkdir -p "$OUT/$1"
  [ -d "$from" ] && cp -f "$from"/* "$OUT/$1/" || true
}
prefix() {  # prefix TARGET NAME FILE BYTES: the first BYTES of FILE, when FILE exists
  [ -f "$3" ] && head -c "$4" "$3" | seed "$1" "$2" || true
}
for t in pcd ply scene settings ros_messages ros_status sse ndjson foxglove bag mcap message_codecs json_bounded; do
  copy_seeds "$t"
done
prefix bag sample_prefix resources/samples/redwood_livingroom.bag 8192

# Plan grammar: every action text the plan cases use, and the accepted forms of the action test.
n=0
for plan in tests/plan/cases/*/plan.json; do
  while IFS= read -r action; do
    n=$((n + 1))
    printf '%s' "$action" | seed action "case_$n"
  done < <(grep -o '"\(action\|command\)": *"[^"]*"' "$plan" | sed 's/^"[a-z]*": *"//; s/"$//')
done
if [ -f tests/plan/action_test.cpp ]; then
  while IFS= read -r action; do
    n=$((n + 1))
    printf '%b' "$action" | seed action "test_$n"
  done < <(grep -o '^ *row("[^"]*", "\([^"\\]\|\\.\)*"' tests/plan/action_test.cpp |
             sed 's/^ *row("[^"]*", "//; s/"$//; s/\\"/"/g')
fi

# Plan JSON and the scene.json the verifier reads: the plan cases.
for dir in tests/plan/cases/*/; do
  name=$(basename "$dir")
  [ -f "$dir/plan.json" ] && seed plan_json "$name.json" < "$dir/plan.json"
  [ -f "$dir/scene.json" ] && seed scene "case_$name.json" < "$dir/scene.json"
done
for f in tests/models/data/*.json resources/samples/*.json; do
  [ -f "$f" ] && sed 's#"pcd": *"[^"]*"#"pcd": "cloud.pcd"#' "$f" | seed scene "$(basename "$f")"
done
# Settings: the "settings" the verifier cases give (one object per line after a join).
for f in tests/plan/cases/*/expected.json; do
  tr -d '\n' < "$f" | grep -o '"settings": *{[^}]*}[^}]*}' | sed 's/^"settings": *//' |
    seed settings "case_$(basename "$(dirname "$f")").json" || true
done
find "$OUT/settings" -empty -delete

# Model answers: each plan bare, fenced, in prose, after a <think> block and cut in half; the
# first byte picks the schema (0: none, 1: direct, 2: iterative, 3: supervisor) and the limits.
for plan in tests/plan/cases/*/plan.json; do
  name=$(basename "$(dirname "$plan")")
  body=$(cat "$plan")
  printf '\x01%s' "$body" | seed answer "$name.bare"
  printf '\x02```json\n%s\n```\n' "$body" | seed answer "$name.fenced"
  printf '\x00Sure! Here is the plan you asked for:\n%s\nLet me know if {anything} else.' "$body" | seed answer "$name.prose"
  printf '\x01<think>The mug is {fragile}.</think>\n```\n%s\n```' "$body" | seed answer "$name.think"
  printf '\x11%s' "${body:0:$(( ${#body} / 2 ))}" | seed answer "$name.partial"
done
printf '\x03{"Executability": {"Value": 0.8}, "Prompt for VLM": "again", "flag": "1"}' | seed answer supervisor
printf '\x00no json here at all' | seed answer prose_only

# Sensor files: short prefixes of the real data (headers and the first points).
for f in "$DATA"/pcd/*.pcd; do prefix pcd "shared_$(basename "$f")" "$f" 4096; done
prefix kitti_bin velodyne_64 "$DATA/kitti/000008/velodyne.bin" 1024
prefix kitti_bin velodyne_1 "$DATA/kitti/000008/velodyne.bin" 16
prefix kitti_bin velodyne_cut "$DATA/kitti/000008/velodyne.bin" 37
prefix kitti_calib calib.txt "$DATA/kitti/000008/calib.txt" 100000
[ -f "$DATA/kitti/000008/calib.txt" ] &&
  grep -E '^(P2|R0_rect|Tr_velo_to_cam):' "$DATA/kitti/000008/calib.txt" | seed kitti_calib calib_needed.txt
printf 'P2: 700 0 600 40\nR0_rect: 1 0 0 0 1 0 0 0 1\nTr_velo_to_cam: 0 -1 0 0 0 0 -1 0 1 0 0 0\n' | seed kitti_calib short.txt
printf '525,525,319.5,239.5' | seed kitti_calib intrinsics.txt
cp -f "$SEEDS"/scene_files/calib.txt "$OUT/kitti_calib/" 2>/dev/null || true

for t in "$OUT"/*/; do echo "corpus: $(basename "$t"): $(ls "$t" | wc -l) files"; done
