#!/usr/bin/env bash
# Agents over DDS (issue 5's performance figures), on this machine:
#  1. end-to-end latency: one blimp, one sblimp-agent, lockstep; the world
#     measures from writing the tick's sensor samples to holding the
#     agent's RotorCommand (estimate + control included), p50 and p99; next
#     to it ddsperf's ping-pong round trip measured in the same run (goal:
#     p50 within 2x of ddsperf's);
#  2. N blimps with N sblimp-agent processes in lockstep (default 50):
#     the real-time factor (target: at least 1x on 2 cores).
#   agent_bench.sh BIN_DIR SOURCE_DIR [N]
set -euo pipefail
BIN=$(realpath "$1") SRC=$(realpath "$2") N=${3:-50}
DOMAIN=${SBLIMP_BENCH_DOMAIN:-215}
# Telemetry (estimate and setpoints) every this many ticks; 1 as launched.
TELEMETRY=${SBLIMP_BENCH_TELEMETRY_EVERY:-1}
export CYCLONEDDS_URI=${CYCLONEDDS_URI:-file://$SRC/deploy/cyclonedds/loopback.xml}
TMP=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$TMP"' EXIT
num() { sed -n "s/^  \"$2\": \\([0-9.e+-]*\\),\\{0,1\\}$/\\1/p" "$1"; }

swarm() {  # swarm COUNT: hovering blimps in the pillars' free rows
  echo "world: $SRC/deploy/worlds/pillars.yaml"
  echo "geofence: {min_W_m: [-5.5, -4.5, 0.3], max_W_m: [5.5, 4.5, 2.7]}"
  echo "vehicles:"
  for ((i = 0; i < $1; i++)); do
    x=$(( (i % 10) - 5 )); y=$(( 2 * ((i / 10) % 5) - 4 )); z=$(( 1 + (i / 50) ))
    echo "  - {id: $((i + 1)), start: {p_W_m: [$x.5, $y.0, $z.0]}}"
  done
}

run() {  # run COUNT SIM_S: COUNT agents and the world in lockstep
  swarm "$1" >"$TMP/swarm.yaml"
  for ((i = 1; i <= $1; i++)); do
    "$BIN/agents/sblimp-agent" --vehicle $i --swarm "$TMP/swarm.yaml" --domain "$DOMAIN" \
      --idle-exit 2 --telemetry-every "$TELEMETRY" >/dev/null 2>&1 &
  done
  "$BIN/physics/sblimp-sim" --swarm "$TMP/swarm.yaml" --duration "$2" --domain "$DOMAIN" \
    --summary "$TMP/s.json" --ready-timeout 60 >/dev/null 2>"$TMP/log" || { cat "$TMP/log"; exit 1; }
  wait
}

run 1 20
P50=$(num "$TMP/s.json" answer_latency_p50_us) P99=$(num "$TMP/s.json" answer_latency_p99_us)
ddsperf -i "$DOMAIN" -D 6 pong >/dev/null 2>&1 &
ddsperf -i "$DOMAIN" -D 5 -T KS ping >"$TMP/ddsperf.log" 2>&1 || true
wait
# ddsperf prints per-second lines "... rtt mean Xus min Xus 50% Xus 90% Xus 99% Xus ..."
DP50=$(grep -o '50% *[0-9.]*us' "$TMP/ddsperf.log" | tail -3 | sed 's/[^0-9.]//g; s/^50//' | sort -n | sed -n 2p)
DP99=$(grep -o '99% *[0-9.]*us' "$TMP/ddsperf.log" | tail -3 | sed 's/[^0-9.]//g; s/^99//' | sort -n | sed -n 2p)
printf "end-to-end (world sample -> agent -> RotorCommand), 1 blimp: p50 %s us, p99 %s us\n" "$P50" "$P99"
printf "ddsperf ping-pong round trip, same run:                    p50 %s us, p99 %s us\n" "${DP50:-?}" "${DP99:-?}"
awk -v a="$P50" -v b="${DP50:-0}" 'BEGIN { if (b > 0) printf "ratio p50: %.2fx ddsperf (goal <= 2x)\n", a / b }'
# Context, not the goal: ddsperf answers on Cyclone's receive thread (a
# listener) at both ends; the world waits for its answers on a waitset,
# which costs one more thread wake per round trip. ddsperf in waitset mode
# shows that wake's price on this machine.
ddsperf -i "$DOMAIN" -D 6 pong >/dev/null 2>&1 &
ddsperf -i "$DOMAIN" -D 5 -T KS ping waitset >"$TMP/ddsperf_ws.log" 2>&1 || true
wait
DW50=$(grep -o '50% *[0-9.]*us' "$TMP/ddsperf_ws.log" | tail -3 | sed 's/[^0-9.]//g; s/^50//' | sort -n | sed -n 2p)
printf "context: ddsperf round trip with the ping side on a waitset: p50 %s us\n" "${DW50:-?}"

run "$N" 10
printf "%d blimps, %d agent processes (telemetry every %d ticks), lockstep: %.2fx real time (%s missed ticks)\n" "$N" "$N" "$TELEMETRY" \
  "$(num "$TMP/s.json" real_time_factor)" "$(num "$TMP/s.json" missed_ticks)"
