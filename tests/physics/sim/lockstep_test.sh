#!/usr/bin/env bash
# sblimp-sim over DDS, driven as processes: lockstep with three responder
# processes is bit-identical run after run (and differs with another seed);
# a killed agent is counted as missed ticks, not a hang; a bad file exits 2.
# (Real time, which needs the wall clock, is realtime_test.sh.)
#   lockstep_test.sh BIN_DIR SOURCE_DIR DOMAIN
set -euo pipefail
BIN=$1 SRC=$2 DOMAIN=$3
SIM=$BIN/physics/sblimp-sim
RESPONDER=$BIN/physics/sblimp-responder
SWARM=$SRC/deploy/swarms/room_demo.yaml
export CYCLONEDDS_URI=${CYCLONEDDS_URI:-file://$SRC/deploy/cyclonedds/loopback.xml}
TMP=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
field() { sed -n "s/^  \"$2\": \"\\{0,1\\}\\([^\",]*\\)\"\\{0,1\\},\\{0,1\\}$/\\1/p" "$1"; }

run() {  # run SEED OUT: three responder processes answer two vehicles each
  "$RESPONDER" --vehicles 1-2 --domain "$DOMAIN" --idle 3 >/dev/null &
  "$RESPONDER" --vehicles 3-4 --domain "$DOMAIN" --idle 3 >/dev/null &
  "$RESPONDER" --vehicles 5-6 --domain "$DOMAIN" --idle 3 >/dev/null &
  "$SIM" --swarm "$SWARM" --seed "$1" --duration 10 --domain "$DOMAIN" --summary "$2" \
    --ready-timeout 20 >"$TMP/sim.log" 2>&1 || { cat "$TMP/sim.log"; fail "sim exited $?"; }
  wait
  [ "$(field "$2" missed_ticks)" = 0 ] || fail "missed ticks in a determinism run: $(cat "$2")"
  grep -q '"late_join": true' "$2" && fail "an agent joined late: $(cat "$2")"
  [ "$(grep -c '"commands": 1000' "$2")" = 6 ] || fail "not every tick answered: $(cat "$2")"
}

run 5 "$TMP/a.json"
run 5 "$TMP/b.json"
run 6 "$TMP/c.json"
A=$(field "$TMP/a.json" truth_digest) B=$(field "$TMP/b.json" truth_digest)
C=$(field "$TMP/c.json" truth_digest)
echo "digests: seed 5 $A, again $B, seed 6 $C"
[ -n "$A" ] && [ "$A" = "$B" ] || fail "same seed, different ground truth"
[ "$A" != "$C" ] || fail "another seed gave the same ground truth"

# An agent killed mid-run: its ticks are missed (each after the timeout)
# until its lease ends, then it is no longer waited for; the run finishes.
"$RESPONDER" --vehicles 1-5 --domain "$DOMAIN" --idle 3 >/dev/null &
"$RESPONDER" --vehicles 6 --domain "$DOMAIN" --idle 30 >/dev/null &
VICTIM=$!
"$SIM" --swarm "$SWARM" --duration 60 --domain "$DOMAIN" --summary "$TMP/d.json" \
  --mode lockstep --tick-timeout-ms 100 --ready-timeout 20 >"$TMP/sim.log" 2>&1 &
SIMPID=$!
# Killed once the world has it ready (it starts later than the responders:
# a world started alone looks for another run on its domain first).
for _ in $(seq 600); do grep -q "vehicle 6 ready" "$TMP/sim.log" && break; sleep 0.1; done
sleep 0.5
kill -KILL $VICTIM
wait $SIMPID || { cat "$TMP/sim.log"; fail "sim failed after an agent died"; }
wait
MISSED=$(field "$TMP/d.json" missed_ticks)
echo "killed agent: $MISSED missed ticks"
[ "$MISSED" -gt 0 ] || fail "a dead agent's ticks were not counted as missed"
grep -q '"id": 6, .*"ready_at_end": false' "$TMP/d.json" || fail "dead agent still ready: $(cat "$TMP/d.json")"

# SIGINT ends an open-ended free run with its summary and exit code 0.
"$SIM" --swarm "$SWARM" --mode freerun --domain "$DOMAIN" --summary "$TMP/int.json" >"$TMP/int.log" 2>&1 &
SIMPID=$!
sleep 1
kill -INT $SIMPID
wait $SIMPID || fail "SIGINT did not end the run cleanly"
[ "$(field "$TMP/int.json" interrupted)" = true ] || fail "no interrupted summary: $(cat "$TMP/int.json")"
grep -q "(interrupted)" "$TMP/int.log" || fail "no summary printed on SIGINT"

# Bad files: exit 2 with the file, line and key.
printf 'name: t\nobstacles:\n  - tree: {}\n' >"$TMP/bad_world.yaml"
set +e
"$SIM" --world "$TMP/bad_world.yaml" --swarm "$SWARM" --duration 1 2>"$TMP/err"; CODE=$?
set -e
[ $CODE = 2 ] || fail "bad world exited $CODE"
grep -q "bad_world.yaml:3:5: obstacles\[0\].tree: unknown obstacle" "$TMP/err" || fail "$(cat "$TMP/err")"
printf 'world: %s\ngeofence: {min_W_m: [0, 0, 0], max_W_m: [1, 1, 1]}\nvehicles:\n  - {id: 1, start: {p_W_m: [0, 0, nan]}}\n' \
  "$SRC/deploy/worlds/empty.yaml" >"$TMP/bad_swarm.yaml"
set +e
"$SIM" --swarm "$TMP/bad_swarm.yaml" --duration 1 2>"$TMP/err"; CODE=$?
set -e
[ $CODE = 2 ] || fail "bad swarm exited $CODE: $(cat "$TMP/err")"
grep -q "bad_swarm.yaml:4" "$TMP/err" || fail "$(cat "$TMP/err")"
echo "PASS"
