#!/usr/bin/env bash
# Builds Groundwork and runs every test (CTest) under a virtual X display, since the 3D view's
# tests render with VTK through GLX. Expects scripts/install-deps.sh to have run once.
# Under CI (CI set to anything but empty, 0 or false: the rule of tests/support/under_ci.h) a test
# that ctest reports Skipped fails the run too, whatever made it skip.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
export QT_QPA_PLATFORM=offscreen
log=$(mktemp)
trap 'rm -f "$log"' EXIT
set +e
# Two tests a core: most of a test's time is waiting on its peers (the npm servers, rosbridge, the
# executable it runs), so on 2 cores -j 4 takes about half the wall time of -j 2 for the same CPU.
jobs=${GW_TEST_JOBS:-$(( 2 * $(nproc) ))}
# -noreset: an X server resets when its last client leaves, and refuses connections while it does;
# with tests starting and ending side by side that moment comes, and a test's connection failed
# there (2 to 7 of 200 connections from 4 loops of xdpyinfo, none with -noreset).
xvfb-run -a -s "-noreset -screen 0 1600x1200x24" ctest --test-dir build --output-on-failure -j "$jobs" "$@" 2>&1 | tee "$log"
status=${PIPESTATUS[0]}
set -e
ci=$(printf '%s' "${CI:-}" | tr '[:upper:]' '[:lower:]' | tr -d '[:space:]')
if [ -n "$ci" ] && [ "$ci" != 0 ] && [ "$ci" != false ] && grep -q '(Skipped)$' "$log"; then
  echo "test.sh: under CI no test may skip; skipped:" >&2
  grep '(Skipped)$' "$log" >&2
  exit 1
fi
exit "$status"
