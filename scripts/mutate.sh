#!/usr/bin/env bash
# Mutation check: do the tests catch plausible one-line bugs in the safety-critical units (the
# verifier's plan checks, the approvals and their ledger, the executors, the readers of outside
# input, the confidence and the evaluation metrics)? Not a CI step (a minute or so a mutant).
#
#   scripts/mutate.sh [--only ID_REGEX] [--stage STAGE] [--check] [--mutants FILE]
#
# The mutants are listed in scripts/mutants.json: {id, file, find, replace, tests, why}; `find`
# must occur exactly once in `file`, `tests` is a regex matched against whole ctest names. Each
# mutant is applied to a copy of its file in the scratch folder (build-mutate/), never to the
# source tree; see scripts/mutate.py for how the warm build is reused without being changed. The
# warm build (GW_BUILD, default build/) must be configured; its test targets are brought up to
# date first. Prints killed / survived / no-compile per mutant and per stage, and the score.
# --check only verifies that every mutant's text is found once. Runs at nice 10.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${GW_BUILD:-$root/build}"
scratch="${GW_MUTATE_DIR:-$root/build-mutate}"
mutants="$root/scripts/mutants.json"
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --only|--stage) args+=("$1" "$2"); shift ;;
    --mutants) mutants="$2"; shift ;;
    --check) args+=(--check) ;;
    *) echo "mutate.sh: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done
exec nice -n 10 python3 "$root/scripts/mutate.py" --root "$root" --build "$build" \
  --scratch "$scratch" --mutants "$mutants" "${args[@]}"
