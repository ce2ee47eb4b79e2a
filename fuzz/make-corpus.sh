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
for t in action plan_json answer kitti_bin kitti_calib pcd ply scene settings ros_messages ros_status sse ndjson foxglove bag mcap message_codecs json_bounded \
    image_decode mask_images completion ollama http_headers sim_faults task_goal session approval operator_keys \
    eval_files archive feedback_cache recording_topics replan_plan workbench_session; do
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

# Intrinsics: Open3D JSON and ROS camera_info YAML, the shared data's and the samples'.
mkdir -p "$OUT/intrinsics" "$OUT/trajectory"
cp -f "$SEEDS"/scene_files/intrinsics.json "$OUT/intrinsics/"
prefix intrinsics camera_primesense.json "$DATA/redwood_livingroom/camera_primesense.json" 100000
prefix intrinsics tum_fr1_camera_info.yaml resources/samples/tum_fr1_camera_info.yaml 100000
for f in tests/sensors/data/*.yaml tests/sensors/data/*intrinsics*.json; do
  [ -f "$f" ] && seed intrinsics "test_$(basename "$f")" < "$f"
done
printf 'image_width: 4\nimage_height: 3\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [2, 0, 1.5, 0, 2, 1, 0, 0, 1]\ndistortion_model: rational_polynomial\ndistortion_coefficients:\n  rows: 1\n  cols: 8\n  data: [0.1, 0, 0, 0, 0, 0, 0, 0]\n' |
  seed intrinsics rational.yaml
# LiDAR-to-camera extrinsics of a fused frame: an object with a 4x4, a flat 3x4.
printf '{"lidar_to_camera": [[0, -1, 0, 0.02], [0, 0, -1, -0.05], [1, 0, 0, -0.08], [0, 0, 0, 1]]}' |
  seed intrinsics lidar_to_camera.json
printf '[0, -1, 0, 0.02, 0, 0, -1, -0.05, 1, 0, 0, -0.08]' | seed intrinsics lidar_to_camera_3x4.json
# Trajectories: Redwood .log and TUM text, prefixes of the real ones.
cp -f "$SEEDS"/scene_files/trajectory.log "$OUT/trajectory/"
prefix trajectory redwood_trajectory.log "$DATA/redwood_livingroom/trajectory.log" 2048
prefix trajectory redwood_odometry.log "$DATA/redwood_livingroom/odometry.log" 2048
prefix trajectory tum_trajectory.txt resources/samples/redwood_tum_trajectory.txt 2048
printf '# timestamp tx ty tz qx qy qz qw\n1305031102.175304 1.3 0.6 1.6 0.65 0.64 -0.29 -0.28\n1305031102.211214 1.3 0.6 1.6 0.65 0.64 -0.29 -0.28\n' |
  seed trajectory tum_two.txt
# Image decoding and masks: the committed small images, and the scene files' ones.
for f in rgb.png depth.png masks.png; do printf '\0' | cat - "$SEEDS/scene_files/$f" | seed image_decode "scene_$f"; done
for f in masks.png; do printf '\0' | cat - "$SEEDS/scene_files/$f" | seed mask_images "scene_$f"; done
printf '\3' | cat - resources/samples/mug_masks/mug.png | seed mask_images mug_640x480.png
# COCO masks: two size bytes, then the JSON (the samples'); compressed counts alone.
for f in resources/samples/*_masks.json tests/segmentation/data/*.json; do
  [ -f "$f" ] && printf '\x3f\x2f' | cat - "$f" | seed coco_masks "$(basename "$f")"
done
printf '\x09\x09{"annotations": [{"segmentation": {"size": [10, 10], "counts": "52203"}, "name": "mug"}, {"segmentation": [[1, 1, 8, 1, 8, 8]], "category_id": 2}], "categories": [{"id": 2, "name": "box"}]}' |
  seed coco_masks inline.json
printf '\x09\x09[{"segmentation": {"size": [10, 10], "counts": [5, 10, 85]}, "label": "a"}]' | seed coco_masks sam_list.json
# KITTI labels.
prefix kitti_labels label_2.txt "$DATA/kitti/000008/label_2.txt" 100000
printf 'Car 0.00 0 -1.57 599.41 156.40 629.75 189.25 2.85 2.63 12.34 0.47 1.49 69.44 -1.56\nDontCare -1 -1 -10 503.89 169.71 590.61 190.13 -1 -1 -1 -1000 -1000 -1000 -10\n' |
  seed kitti_labels two.txt
# The scene file on disk: the scene target's seeds, and perceived scenes whose cloud and object
# points name the fixture's cloud.pcd.
mkdir -p "$OUT/scene_file"
cp -f "$OUT"/scene/* "$OUT/scene_file/" 2>/dev/null || true
sed 's#"\(cloud\|object_points\)": *"[^"]*"#"\1": "cloud.pcd"#' "$SEEDS/approval_fixture/scene.json" | seed scene_file perceived.json
# Prompt template folders: the first byte picks the file the rest becomes (fuzz_prompt_template).
i=0
for f in direct.prompt iterative.prompt cot.prompt supervisor.prompt vlm_direct.schema.json \
    vlm_iterative.schema.json supervisor.schema.json vlm_cot.schema.json; do
  [ -f "prompts/$f" ] && { printf "\\$(printf '%03o' "$i")" | cat - "prompts/$f" | seed prompt_template "$f"; }
  i=$((i + 1))
done
# URDF: the first byte picks the chain (0: panda_link0 to panda_hand_tcp).
for b in 0 1 2; do printf "\\$b" | cat - resources/robots/panda.urdf | seed urdf "panda_$b.urdf"; done
# Eval files: the persona of the tests, beside the committed truth and trial records.
for f in tests/eval/data/*.json; do [ -f "$f" ] && seed eval_files "$(basename "$f")" < "$f"; done
# Sessions: plus a call with an error and one with a raw reply in base64.
printf '{"calls": [{"backend": "openai", "model": "m", "chat_request": {"user": "x"}, "request": {}, "parsed": null, "answer_error": "", "latency_ms": 1, "usage": {"prompt_tokens": 1, "completion_tokens": 1}, "raw_base64": "/w==", "error": "network error: refused"}]}' |
  seed session error_call.json

for t in "$OUT"/*/; do echo "corpus: $(basename "$t"): $(ls "$t" | wc -l) files"; done
