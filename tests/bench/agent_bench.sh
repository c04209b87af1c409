#!/usr/bin/env bash
# Agents over DDS (issue 5's performance figures), on this machine:
#  1. end-to-end latency: one blimp, one sblimp-agent, lockstep; the world
#     measures from writing the tick's SensorTick to the agent's
#     RotorCommand arriving (estimate + control included), p50 and p99;
#     next to it ddsperf's ping-pong round trip measured in the same rounds,
#     back to back and at the lockstep's own rate (goal: p50 within 2x of
#     ddsperf's);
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

# ddsperf's round trip. Its per-second lines ("... mean Xus min Xus 50% Xus
# ... cnt N") give HALF the round trip: ddsperf.c records
# update_roundtrip(..., (tnow - source_timestamp) / 2, ...), a one-way
# estimate. So the round trip is twice its p50 (median of the last three
# lines). Back to back, where each ping waits for the last pong, its own
# count checks that: N round trips in a second take 1e6 / N us each.
ddsperf_run() {  # ddsperf_run [PING ARGS...]: leaves the log in $TMP/ddsperf.log
  ddsperf -i "$DOMAIN" -D 6 pong >/dev/null 2>&1 &
  ddsperf -i "$DOMAIN" -D 5 -T KS ping "$@" >"$TMP/ddsperf.log" 2>&1 || true
  wait
}
ddsperf_field() {  # ddsperf_field PATTERN: the median of the last three lines' values
  grep -o "$1 *[0-9.]*" "$TMP/ddsperf.log" | tail -3 | sed "s/^$1//; s/[^0-9.]//g" | sort -n | sed -n 2p
}
ddsperf_rtt() {  # ddsperf_rtt [PING ARGS...]: the round trip's p50, us
  ddsperf_run "$@"
  awk -v h="$(ddsperf_field '50%')" 'BEGIN { if (h > 0) printf "%.3f", 2 * h }'
}
median() { printf '%s\n' "$@" | sort -n | sed -n "$(( ($# + 1) / 2 ))p"; }

# Three rounds, each one lockstep run and ddsperf twice: back to back (a
# ping the moment the pong is in, so neither core ever idles) and at the
# rate the lockstep run reached (one round trip per tick with the physics
# step between them, as the world does). On a VM an idle vCPU wakes
# slowly, so ddsperf at that rate is the like-for-like transport; both are
# printed, with the medians over the rounds.
P50S=() P99S=() D50S=() R50S=() RATES=() PERIODS=() MEANS=()
for round in 1 2 3; do
  run 1 60
  P50S+=("$(num "$TMP/s.json" answer_latency_p50_us)") P99S+=("$(num "$TMP/s.json" answer_latency_p99_us)")
  RATE=$(awk -v t="$(num "$TMP/s.json" ticks)" -v w="$(num "$TMP/s.json" wall_time_s)" \
    'BEGIN { printf "%d", t / w }')
  RATES+=("$RATE")
  D50S+=("$(ddsperf_rtt)")
  PERIODS+=("$(awk -v n="$(ddsperf_field cnt)" 'BEGIN { if (n > 0) printf "%.3f", 1e6 / n }')")
  MEANS+=("$(ddsperf_field mean)")
  R50S+=("$(ddsperf_rtt "${RATE}Hz")")
done
P50=$(median "${P50S[@]}") P99=$(median "${P99S[@]}") DP50=$(median "${D50S[@]}")
RP50=$(median "${R50S[@]}") RATE=$(median "${RATES[@]}")
printf "end-to-end (world SensorTick -> agent -> RotorCommand received), 1 blimp, lockstep at %s ticks/s:\n" "$RATE"
printf "  p50 %s us, p99 %s us (rounds: p50 %s)\n" "$P50" "$P99" "${P50S[*]}"
printf "ddsperf ping-pong round trip (twice the half-round-trip it prints), same rounds:\n"
printf "  back to back:          p50 %s us (rounds: %s)\n" "$DP50" "${D50S[*]}"
printf "    check: back to back a round trip took %s us (1e6 / its count per second), twice its printed mean is %s us\n" \
  "$(median "${PERIODS[@]}")" "$(awk -v m="$(median "${MEANS[@]}")" 'BEGIN { printf "%.3f", 2 * m }')"
printf "  at the lockstep's rate: p50 %s us (rounds: %s)\n" "$RP50" "${R50S[*]}"
awk -v a="$P50" -v b="${DP50:-0}" -v c="${RP50:-0}" 'BEGIN {
  if (b > 0 && c > 0)
    printf "ratio p50 (goal <= 2x): %.2fx ddsperf at the same rate, %.2fx ddsperf back to back\n", a / c, a / b }'

run "$N" 10
printf "%d blimps, %d agent processes (telemetry every %d ticks), lockstep: %.2fx real time (%s missed ticks)\n" "$N" "$N" "$TELEMETRY" \
  "$(num "$TMP/s.json" real_time_factor)" "$(num "$TMP/s.json" missed_ticks)"
