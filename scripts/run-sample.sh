#!/usr/bin/env bash
# Installs the dependencies, builds, and runs Groundwork on the bundled sample scene (the mug on a
# table from ../shared/data): perception, printing where the outputs went.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
OUT="${1:-out/sample}"
./build/app/groundwork perceive --scene resources/samples/mug_scene.json --out "$OUT"
