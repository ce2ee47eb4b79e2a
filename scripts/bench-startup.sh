#!/usr/bin/env bash
# Whole-process start-up figures of the groundwork executable (docs/install.md, "Start-up"):
#   help      groundwork --help
#   verify    groundwork verify of the sample plan against the perceived sample scene
#   perceive  groundwork perceive of the sample scene (the PCL mug frame)
# Each is run RUNS times (default 15); the script prints the median wall time and the median
# user+sys CPU time of the process (from wait4's rusage), in milliseconds. No figure is a pass or a
# fail: the machine's load moves them (the first line says what uptime reported).
#
# Usage: scripts/bench-startup.sh [--runs N] [BINARY [BASELINE_BINARY]]
#   BINARY defaults to build/app/groundwork (the front, which execs groundwork-headless beside it:
#   both are part of every figure but help's); BASELINE_BINARY (another build, e.g. a copy of an
#   older groundwork with what it execs beside it) is measured the same way, alternating run by
#   run with BINARY, so that both see the same load. The sample is the installed one when BINARY sits in P/bin with
#   P/share/groundwork/samples beside it, else resources/samples/ of this source tree.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
RUNS=15
if [ "${1:-}" = "--runs" ]; then RUNS="$2"; shift 2; fi
BIN="${1:-$ROOT/build/app/groundwork}"
BASE="${2:-}"
for b in "$BIN" $BASE; do
  [ -x "$b" ] || { echo "bench-startup: $b is not an executable" >&2; exit 2; }
done
BIN="$(cd "$(dirname "$BIN")" && pwd)/$(basename "$BIN")"
[ -z "$BASE" ] || BASE="$(cd "$(dirname "$BASE")" && pwd)/$(basename "$BASE")"

SAMPLES="$(dirname "$BIN")/../share/groundwork/samples"
[ -f "$SAMPLES/mug_scene.json" ] || SAMPLES="$ROOT/resources/samples"
SCENE="$SAMPLES/mug_scene.json"
PLAN="$SAMPLES/mug_plan.json"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
# The perceived scene that verify reads (made once, not timed).
"$BIN" perceive --scene "$SCENE" --out "$WORK/mug" >/dev/null 2>"$WORK/perceive.err" || {
  cat "$WORK/perceive.err" >&2; exit 1; }

echo "load: $(uptime)"
echo "runs: $RUNS per figure; milliseconds, median wall (median user+sys CPU)"
python3 - "$RUNS" "$WORK" "$SCENE" "$PLAN" "$BIN" $BASE <<'EOF'
import os, statistics, subprocess, sys, time
runs, work, scene, plan = int(sys.argv[1]), sys.argv[2], sys.argv[3], sys.argv[4]
binaries = sys.argv[5:]
cases = [
    ("help", ["--help"]),
    ("verify", ["verify", "--plan", plan, "--scene", os.path.join(work, "mug", "scene.json"),
                "--out", os.path.join(work, "verify.json")]),
    ("perceive", ["perceive", "--scene", scene, "--out", os.path.join(work, "perceived")]),
]
devnull = os.open(os.devnull, os.O_WRONLY)

def once(binary, args):
    start = time.perf_counter()
    pid = os.posix_spawn(binary, [binary] + args, os.environ,
                         file_actions=[(os.POSIX_SPAWN_DUP2, devnull, 1),
                                       (os.POSIX_SPAWN_DUP2, devnull, 2)])
    _, status, usage = os.wait4(pid, 0)
    wall = (time.perf_counter() - start) * 1000
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"bench-startup: {binary} {' '.join(args)} failed (exit {os.waitstatus_to_exitcode(status)})")
    return wall, (usage.ru_utime + usage.ru_stime) * 1000

names = ["groundwork"] + (["baseline"] if len(binaries) > 1 else [])
print(f"{'':10}" + "".join(f"{n:>22}" for n in names))
for label, args in cases:
    for b in binaries:
        once(b, args)  # warm the page cache
    walls = {b: [] for b in binaries}
    cpus = {b: [] for b in binaries}
    for _ in range(runs):
        for b in binaries:
            w, c = once(b, args)
            walls[b].append(w)
            cpus[b].append(c)
    cells = "".join(f"{statistics.median(walls[b]):>12.0f} ({statistics.median(cpus[b]):>5.0f} cpu)"
                    for b in binaries)
    print(f"{label:10}{cells}")
EOF
