#!/usr/bin/env bash
# Installs the dependencies, builds, and runs Groundwork on the bundled sample scene (the mug on a
# table from ../shared/data): perception, printing where the outputs went, then the workbench on
# the same scene with the offline planner: the window when a display is there ($DISPLAY), else a
# screenshot of it rendered under xvfb-run into out/sample.png.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh groundwork-all  # the four executables (docs/install.md); test.sh builds the rest
OUT="${1:-out/sample}"
SCENE=resources/samples/mug_scene.json
TASK="pick up the mug and place it 20 cm to the left"
./build/app/groundwork perceive --scene "$SCENE" --out "$OUT"
if [ -n "${DISPLAY:-}" ]; then
  exec ./build/app/groundwork gui "$SCENE" --task "$TASK" --backend offline --run
fi
mkdir -p out
QT_QPA_PLATFORM=offscreen xvfb-run -a -s "-noreset -screen 0 1920x1200x24" \
  ./build/app/groundwork screenshot --scene "$SCENE" --task "$TASK" --backend offline \
  --size 1600x1000 --out out/sample.png
echo "out/sample.png"
