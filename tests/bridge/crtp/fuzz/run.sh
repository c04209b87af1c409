#!/usr/bin/env bash
# Builds the CRTP decoder's libFuzzer target with clang and fuzzes it for a
# fixed count of runs from a fixed seed, so every machine tries the same
# inputs. Usage: tests/bridge/crtp/fuzz/run.sh [RUNS] (default 10,000,000:
# about 20 s here; 10 minutes is a cap for hangs).
# Fails (non-zero) on any crash, sanitizer report or property violation.
set -euo pipefail
runs="${1:-10000000}"
root="$(cd "$(dirname "$0")/../../../.." && pwd)"
build="$root/build/fuzz"
cxx="$(command -v clang++-14 || command -v clang++)"

cmake -S "$root/tests/bridge/crtp/fuzz" -B "$build" -G Ninja -DCMAKE_CXX_COMPILER="$cxx" >/dev/null
cmake --build "$build" --target crtp_fuzz

# Seeds: one valid packet per port, direction byte first (0 to, 1 from the Crazyflie).
corpus="$build/corpus"
mkdir -p "$corpus"
seed() { printf "$2" >"$corpus/seed-$1"; }
seed velocity_world '\x00\x7c\x08\xcd\xcc\xcc\x3d\xcd\xcc\x4c\xbe\xcd\xcc\x4c\x3d\x00\x00\x20\x41'
seed extpose '\x00\x6d\x08\x00\x00\x80\x3f\x00\x00\x00\x40\x00\x00\x00\x3f\x00\x00\x00\x00\x00\x00\x00\x00\xf3\x04\x35\x3f\xf3\x04\x35\x3f'
seed packed '\x00\x6e\x01\xf4\x01\x06\xff\xe8\x03'
seed takeoff '\x00\x8c\x07\x00\x00\x00\x00\x3f\x00\x00\x00\x00\x00\x00\x00\x00\x40'
seed set_by_name '\x00\x2f\x00ab\x00cd\x00\x08\x05'
seed log_create '\x00\x5d\x06\x01\x77\x0c\x00'
seed log_toc_item '\x01\x50\x02\x2a\x00\x07ab\x00x\x00'
seed param_toc_item '\x01\x20\x02\x05\x00\x48pm\x00vbat\x00'
seed supervisor '\x01\x90\x8c\x1b\x00'
seed null '\x00\xff\x05\x01'

"$build/crtp_fuzz" -runs="$runs" -max_total_time=600 -seed=1 -print_final_stats=1 "$corpus"
