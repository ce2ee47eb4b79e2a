#!/usr/bin/env bash
# Configures and builds Groundwork into build/ (Ninja, optimised, warnings as errors when CI=true).
set -euo pipefail
cd "$(dirname "$0")/.."
WERROR=OFF
if [ "${CI:-}" = "true" ] || [ "${GW_WERROR:-}" = "1" ]; then WERROR=ON; fi
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGW_WARNINGS_AS_ERRORS="$WERROR" \
  -U GW_STAGE_FOLDERS >/dev/null
cmake --build build -j "$(nproc)"
