#!/usr/bin/env bash
# Builds the config loaders' libFuzzer targets with clang and fuzzes each
# for a bounded time, seeded with every shipped swarm and world and the
# hand-made broken files of corpus/.
# Usage: tests/config/fuzz/run.sh [RUNS_EACH] (default 60000, about a
# minute each here). A fixed seed and a count of runs, not a time budget,
# so every machine tries the same inputs: a verdict that depends on how
# fast the machine was is no verdict. 10 minutes each is a cap for hangs.
# Fails (non-zero) on any crash, hang (an input over 10 s), sanitizer
# report or property violation.
set -euo pipefail
runs="${1:-60000}"
root="$(cd "$(dirname "$0")/../../.." && pwd)"
build="$root/build/fuzz-config"
cxx="$(command -v clang++-14 || command -v clang++)"

# ccache when present: the loaders' sources are most of core, config and physics.
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S "$root/tests/config/fuzz" -B "$build" -G Ninja -DCMAKE_CXX_COMPILER="$cxx" \
  "${launcher[@]}" >/dev/null
cmake --build "$build" --target swarm_config_fuzz world_config_fuzz

# The corpus libFuzzer grows (build/, not committed), seeded from the source tree.
seed() {  # seed NAME DIR...
  local out="$build/corpus-$1"; shift
  mkdir -p "$out"
  local dir f
  for dir in "$@"; do
    for f in "$root/$dir"/*.yaml; do cp "$f" "$out/${dir//\//_}_$(basename "$f")"; done
  done
}
seed swarm deploy/swarms tests/scenarios tests/bridge/node tests/bridge/natnet/swarms \
  tests/physics/sim/misfit tests/config/fuzz/corpus/swarm
seed world deploy/worlds tests/config/fuzz/corpus/world

for target in swarm world; do
  "$build/${target}_config_fuzz" -runs="$runs" -max_total_time=600 -timeout=10 -rss_limit_mb=2048 \
    -max_len=8192 -seed=1 -print_final_stats=1 "$build/corpus-$target"
done
