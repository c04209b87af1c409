#!/usr/bin/env bash
# Lockstep under packet loss (issue "A run tells the truth and loses
# nothing", item 6): tests/scenarios/three.yaml (3 blimps, 3 sblimp-agent
# processes, the recorder) through sblimp-launch --headless in lockstep, with
# Cyclone dropping this share of every process's outgoing packets
# (Internal/Test/XmitLossiness: data, heartbeats and ACKNACKs alike).
#   loss_bench.sh BUILD_DIR REPO_DIR [LOSS_PERCENT ...]      (default: 0 10 30)
# Per case: sim and wall seconds, real-time factor and its ratio to the 0 %
# figure of the same profile, missed ticks, the answer latency p50, the
# recording's gaps (rows of its gaps table / meta 'gaps'), CPU seconds of all
# processes per sim second, and whether the ground-truth digest equals the
# loss-free run's (lockstep: loss may cost time, never the result).
# Targets: 10 % keeps at least 1/4 of the 0 % real-time factor, 30 % at least
# 1/20, no gaps, and the tuned profile's 0 % figure within 10 % (speed and
# CPU) of the untuned one.
# Environment:
#   SBLIMP_BENCH_PROFILE   the Cyclone profile (default REPO_DIR/deploy/cyclonedds/loopback.xml)
#   SBLIMP_BENCH_BASELINE  a second profile to run the same cases with, for
#                          comparison (e.g. the untuned loopback.xml:
#                          git show a809160:deploy/cyclonedds/loopback.xml > /tmp/old.xml)
#   SBLIMP_BENCH_SIM_S     sim seconds per case (default 20); 30 % and more
#                          fly SBLIMP_BENCH_SIM_S_HIGH (default 10), the
#                          baseline's lossy cases SBLIMP_BENCH_BASELINE_SIM_S
#                          (default 2: untuned, 30 % runs at 0.02x real time)
#   SBLIMP_BENCH_RUNS      runs per case (default 1)
#   SBLIMP_BENCH_DOMAIN    DDS domain id (default 212)
#   SBLIMP_BENCH_KEEP      a folder to keep each case's run folder in (NAME-LOSS-RUN)
set -euo pipefail
BIN=$(realpath "$1") SRC=$(realpath "$2"); shift 2
LOSSES=${*:-0 10 30}
DOMAIN=${SBLIMP_BENCH_DOMAIN:-212}
SIM_S=${SBLIMP_BENCH_SIM_S:-20}
SIM_S_HIGH=${SBLIMP_BENCH_SIM_S_HIGH:-10}
BASELINE_SIM_S=${SBLIMP_BENCH_BASELINE_SIM_S:-2}
RUNS=${SBLIMP_BENCH_RUNS:-1}
PROFILE=$(realpath "${SBLIMP_BENCH_PROFILE:-$SRC/deploy/cyclonedds/loopback.xml}")
BASELINE=${SBLIMP_BENCH_BASELINE:-}
TMP=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$TMP"' EXIT
num() { sed -n "s/^  \"$2\": \"\\{0,1\\}\\([0-9a-fA-F.e+-]*\\)\"\\{0,1\\},\\{0,1\\}$/\\1/p" "$1"; }

lossy() {  # lossy PROFILE PERMILLE OUT: PROFILE with XmitLossiness added (Cyclone
  # merges a second Internal element into the first)
  sed "s#</Domain>#<Internal><Test><XmitLossiness>$2</XmitLossiness></Test></Internal></Domain>#" \
    "$1" >"$3"
  grep -q XmitLossiness "$3" || { echo "loss_bench: no </Domain> in $1" >&2; exit 1; }
}

gaps() {  # gaps RECORDING: "rows/meta" of the recorder's gaps
  python3 - "$1" <<'EOF'
import sqlite3, sys
db = sqlite3.connect("file:%s?mode=ro" % sys.argv[1], uri=True)
rows = db.execute("SELECT COUNT(*) FROM gaps").fetchone()[0]
meta = db.execute("SELECT value FROM meta WHERE key = 'gaps'").fetchone()
print("%d/%s" % (rows, meta[0] if meta else "-"))
EOF
}

printf "%-9s %5s %3s %6s %7s %7s %6s %7s %7s %7s %8s %7s %s\n" profile loss run sim_s wall_s \
  rtf "/0%" missed p50_us gaps cpu_s cpu/sim "digest verdict"
declare -A RTF0 DIGEST0
case_run() {  # case_run NAME PROFILE LOSS RUN
  local name=$1 profile=$2 loss=$3 run=$4 sim_s=$SIM_S
  (( loss >= 30 )) && sim_s=$SIM_S_HIGH
  [[ $name == baseline ]] && (( loss > 0 )) && sim_s=$BASELINE_SIM_S
  lossy "$profile" $(( loss * 10 )) "$TMP/cyclone.xml"
  rm -rf "$TMP/run"
  local t0 t1 cpu rc
  TIMEFORMAT='%U %S'
  t0=$(date +%s.%N)
  cpu=$( { time CYCLONEDDS_URI="file://$TMP/cyclone.xml" "$BIN/tools/launch/sblimp-launch" \
    "$SRC/tests/scenarios/three.yaml" --headless --duration "$sim_s" --domain "$DOMAIN" \
    --out "$TMP/run" >"$TMP/launch.log" 2>&1; } 2>&1 ) && rc=0 || rc=$?
  # 1 is a failed verdict (missed ticks, lost samples): its figures count too.
  (( rc <= 1 )) || { cat "$TMP/launch.log"; exit 1; }
  t1=$(date +%s.%N)
  local s="$TMP/run/sim_summary.json"
  local rtf missed p50 digest g
  rtf=$(num "$s" real_time_factor) missed=$(num "$s" missed_ticks)
  p50=$(num "$s" answer_latency_p50_us) digest=$(num "$s" truth_digest)
  g=$(gaps "$TMP/run/recording.sqlite")
  if [[ -n ${SBLIMP_BENCH_KEEP:-} ]]; then
    mkdir -p "$SBLIMP_BENCH_KEEP" && rm -rf "$SBLIMP_BENCH_KEEP/$name-$loss-$run"
    cp -r "$TMP/run" "$SBLIMP_BENCH_KEEP/$name-$loss-$run"
  fi
  local key="$name/$sim_s"
  if (( loss == 0 )) && [[ -z ${RTF0[$name]:-} ]]; then RTF0[$name]=$rtf; fi
  if (( loss == 0 )) && [[ -z ${DIGEST0[$key]:-} ]]; then DIGEST0[$key]=$digest; fi
  local same="-"
  [[ -n ${DIGEST0[$key]:-} ]] && { [[ $digest == "${DIGEST0[$key]}" ]] && same=same || same=DIFFERS; }
  awk -v n="$name" -v l="$loss" -v r="$run" -v s="$sim_s" -v w="$(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }')" \
    -v f="$rtf" -v f0="${RTF0[$name]:-0}" -v m="$missed" -v p="$p50" -v g="$g" -v c="$cpu" -v d="$same" -v v="$( ((rc == 0)) && echo clean || echo FAILED)" \
    'BEGIN { split(c, u, " "); cs = u[1] + u[2];
             printf "%-9s %4d%% %3d %6.1f %7.2f %6.2fx %6s %7d %7.0f %7s %8.2f %7.3f %-7s %s\n", n, l, r, s, w, f,
                    (f0 > 0 ? sprintf("%.3f", f / f0) : "-"), m, p, g, cs, cs / s, d, v }'
  # A failed verdict says why (the launcher's last line).
  if (( rc == 1 )); then grep '^verdict: ' "$TMP/launch.log" | tail -1 | sed 's/^/          /'; fi
}

for loss in $LOSSES; do
  for ((run = 1; run <= RUNS; run++)); do
    case_run tuned "$PROFILE" "$loss" "$run"
    [[ -n $BASELINE ]] && case_run baseline "$BASELINE" "$loss" "$run"
  done
done
# /0%: against the first loss-free run of the same profile; digest: against
# the first loss-free run of the same profile and length ("-": none).
