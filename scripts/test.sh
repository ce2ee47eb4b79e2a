#!/usr/bin/env bash
# Builds Groundwork and runs every test (CTest) under a virtual X display, since the 3D view's
# tests render with VTK through GLX. Expects scripts/install-deps.sh to have run once.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
export QT_QPA_PLATFORM=offscreen
xvfb-run -a -s "-screen 0 1600x1200x24" ctest --test-dir build --output-on-failure -j 2 "$@"
