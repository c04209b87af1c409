#!/usr/bin/env bash
# sblimp-sim in real time paces the world to the wall clock (no agents: it
# never waits). It needs the CPU to keep time: on a machine too busy for
# real time it says so and exits 77, which ctest reports as a skip.
#   realtime_test.sh BIN_DIR SOURCE_DIR DOMAIN
set -euo pipefail
BIN=$1 SRC=$2 DOMAIN=$3
SIM=$BIN/physics/sblimp-sim
SWARM=$SRC/deploy/swarms/room_demo.yaml
export CYCLONEDDS_URI=${CYCLONEDDS_URI:-file://$SRC/deploy/cyclonedds/loopback.xml}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
field() { sed -n "s/^  \"$2\": \"\\{0,1\\}\\([^\",]*\\)\"\\{0,1\\},\\{0,1\\}$/\\1/p" "$1"; }

"$BIN/tests/support/sblimp-cpu-share" --check || exit $?
"$SIM" --swarm "$SWARM" --mode realtime --duration 2 --domain "$DOMAIN" --summary "$TMP/rt.json" \
  >/dev/null 2>&1 || fail "realtime run failed"
RTF=$(field "$TMP/rt.json" real_time_factor)
echo "realtime: ${RTF}x"
awk -v r="$RTF" 'BEGIN { exit !(r > 0.85 && r < 1.1) }' || fail "realtime ran at ${RTF}x"
echo "PASS"
