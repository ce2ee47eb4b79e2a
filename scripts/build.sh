#!/usr/bin/env bash
# Configures and builds Groundwork into build/ (Ninja, optimised, warnings as errors).
# Usage: scripts/build.sh [TARGET ...]   (no target: everything, tests included)
# The flags are the same for every caller (run-sample.sh builds only the app, test.sh everything
# else), so one command never rebuilds what the other built. GW_WERROR=0 turns -Werror off for a
# compiler other than Debian 12's.
set -euo pipefail
cd "$(dirname "$0")/.."
WERROR=ON
if [ "${GW_WERROR:-1}" = "0" ]; then WERROR=OFF; fi
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGW_WARNINGS_AS_ERRORS="$WERROR" >/dev/null
if [ "$#" -eq 0 ]; then
  cmake --build build -j "$(nproc)"
else
  cmake --build build -j "$(nproc)" --target "$@"
fi
