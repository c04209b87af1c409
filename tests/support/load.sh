#!/usr/bin/env bash
# Keeps every core busy while a command runs: the suite must pass on a busy
# machine (tests that need the wall clock skip, saying so).
#   tests/support/load.sh [N] -- COMMAND...   N busy processes (default: one per core)
set -euo pipefail
N=$(nproc)
if [[ ${1:-} != "--" ]]; then N=$1; shift; fi
[[ ${1:-} == "--" ]] && shift
pids=()
for _ in $(seq "$N"); do
  bash -c 'while :; do :; done' &
  pids+=($!)
done
trap 'kill "${pids[@]}" 2>/dev/null || true' EXIT
echo "load.sh: $N busy processes on $(nproc) cores" >&2
"$@"
