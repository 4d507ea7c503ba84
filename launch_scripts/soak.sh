#!/usr/bin/env bash
# Scale soak: for each team size N, N simulated LAUVs in one lauv_sim process,
# their bridges in one imc_bridge process (team file), and one
# formation_coordinator running the N-vehicle formation at 10 Hz; a probe
# (examples/soak_probe.rs) listens to every /<vehicle>/imc/estimated_state.
# Prints one table row per team size: EstimatedStates sent (simulator logs) vs
# received on the ROS side, latency p50/p99/max, coordinator tick time, CPU and
# RSS per process. Everything on loopback, on a leased ROS_DOMAIN_ID (lib/dds_domain.sh).
#
#   launch_scripts/soak.sh                               # 3, 10 and 50 vehicles
#   launch_scripts/soak.sh --vehicles 50 --duration 120
#   launch_scripts/soak.sh --vehicles "3 10" --duration 20 --no-build
#
# Options:
#   --vehicles "N ..."  team sizes, one run each (default "3 10 50")
#   --duration S        measurement window per run, s (default 120 for 50 or
#                       more vehicles, 60 below)
#   --settle S          wait once the formation runs, before measuring (default 10)
#   --log-dir DIR       everything of the runs (default log/soak/<UTC time>):
#                       n<N>/ with the YAML files, logs, probe.json, summary.json;
#                       table.md
#   --no-build          use the binaries as they are (IMC_ROS2_BIN, else
#                       target/release; soak_probe in its examples/)
#
# Bounded: every run ends within duration + settle + 10 min (each step has a
# timeout). Exit status 0 when every run lost nothing, 3 when EstimatedStates
# were lost, 1 on errors.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)

SIZES="3 10 50"
DURATION=""
SETTLE=10
LOG_DIR=$ROOT/log/soak/$(date -u +%Y%m%dT%H%M%SZ)
BUILD=1

usage() { sed -n '2,28p' "$0" | sed 's/^# \{0,1\}//'; }

number() { [[ $2 =~ ^[0-9]+([.][0-9]+)?$ ]] || { echo "soak.sh: $1 needs a number, got '$2'" >&2; exit 2; }; }

while [ $# -gt 0 ]; do
  case "$1" in
  --vehicles) SIZES=${2:?--vehicles needs team sizes}; shift 2 ;;
  --duration) DURATION=${2:?--duration needs seconds}; number --duration "$DURATION"; shift 2 ;;
  --settle) SETTLE=${2:?--settle needs seconds}; number --settle "$SETTLE"; shift 2 ;;
  --log-dir) LOG_DIR=${2:?--log-dir needs a folder}; shift 2 ;;
  --no-build) BUILD=0; shift ;;
  -h | --help) usage; exit 0 ;;
  *) echo "soak.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done
for n in $SIZES; do
  if ! [[ $n =~ ^[0-9]+$ ]] || [ "$n" -lt 2 ] || [ "$n" -gt 200 ]; then
    echo "soak.sh: team size '$n' is not 2..200" >&2
    exit 2
  fi
done

BIN=${IMC_ROS2_BIN:-$ROOT/target/release}
if [ "$BUILD" = 1 ]; then
  echo "soak.sh: building (release) lauv_sim imc_bridge formation_coordinator soak_probe"
  (cd "$ROOT" && cargo build -q --release --bin lauv_sim --bin imc_bridge \
    --bin formation_coordinator --example soak_probe)
fi
PROBE=$BIN/examples/soak_probe
for b in "$BIN/lauv_sim" "$BIN/imc_bridge" "$BIN/formation_coordinator" "$PROBE"; do
  [ -x "$b" ] || { echo "soak.sh: $b not found (build it, or set IMC_ROS2_BIN)" >&2; exit 2; }
done

# DDS on loopback only, on a domain of its own.
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
# shellcheck source=lib/dds_domain.sh
. "$ROOT/launch_scripts/lib/dds_domain.sh"
dds_domain_lease soak.sh || exit 1
export RUST_LOG=${RUST_LOG:-warn,rustdds=off,ros2_client=error}
mkdir -p "$LOG_DIR"

PIDS=()
stop_all() { # SIGINT in reverse start order (what the executables handle), SIGKILL after 15 s
  local i p
  for ((i = ${#PIDS[@]} - 1; i >= 0; i--)); do
    kill -INT "${PIDS[i]}" 2>/dev/null || true
    for _ in $(seq 150); do
      kill -0 "${PIDS[i]}" 2>/dev/null || break
      sleep 0.1
    done
  done
  for p in "${PIDS[@]}"; do
    if kill -0 "$p" 2>/dev/null; then
      echo "soak.sh: pid $p did not stop, killing it" >&2
      kill -KILL "$p" 2>/dev/null || true
    fi
    wait "$p" 2>/dev/null || true
  done
  PIDS=()
}
trap 'stop_all; exit 1' INT TERM

TABLE=$LOG_DIR/table.md
"$PROBE" report --header >"$TABLE"
STATUS=0
echo "soak.sh: DDS loopback only, domain $ROS_DOMAIN_ID; logs in $LOG_DIR"
for n in $SIZES; do
  d=${DURATION:-$([ "$n" -ge 50 ] && echo 120 || echo 60)}
  run=$LOG_DIR/n$n
  mkdir -p "$run/lsf"
  echo "soak.sh: $n vehicles, ${d} s window (load average $(cut -d' ' -f1-3 /proc/loadavg))"
  "$PROBE" team --vehicles "$n" --dir "$run"

  "$BIN/lauv_sim" --team "$run/team.yaml" --log "$run/lsf" >"$run/lauv_sim.log" 2>&1 &
  SIM=$!
  PIDS+=("$SIM")
  if ! "$PROBE" bridges --vehicles "$n" --sim-output "$run/lauv_sim.log" \
    --out "$run/vehicles.yaml" --wait 60; then
    echo "soak.sh: lauv_sim did not list its $n vehicles (see $run/lauv_sim.log)" >&2
    stop_all
    exit 1
  fi
  "$BIN/imc_bridge" --vehicles "$run/vehicles.yaml" --localhost-only >"$run/imc_bridge.log" 2>&1 &
  BRIDGE=$!
  PIDS+=("$BRIDGE")
  limit=$(awk -v d="$d" -v s="$SETTLE" 'BEGIN { print d + s + 400 }')
  "$BIN/formation_coordinator" --mission "$run/mission.yaml" --autostart --localhost \
    --rate 10 --summary "$run/summary.json" --time-limit "$limit" \
    --ready-timeout 180 --prepare-timeout 180 >"$run/formation_coordinator.log" 2>&1 &
  COORD=$!
  PIDS+=("$COORD")

  probe_limit=$(awk -v d="$d" -v s="$SETTLE" 'BEGIN { print int(d + s + 420) }')
  if ! timeout "$probe_limit" "$PROBE" probe --vehicles "$n" --duration "$d" --settle "$SETTLE" \
    --ready-timeout 180 --wait-running --localhost --out "$run/probe.json" \
    --pid "lauv_sim=$SIM" --pid "imc_bridge=$BRIDGE" --pid "formation_coordinator=$COORD" \
    2>"$run/probe.log"; then
    echo "soak.sh: the probe failed for $n vehicles: $(tail -n 1 "$run/probe.log")" >&2
    stop_all
    exit 1
  fi
  stop_all # the coordinator writes its summary, lauv_sim closes its logs
  set +e
  "$PROBE" report --probe "$run/probe.json" --lsf "$run/lsf" --summary "$run/summary.json" >>"$TABLE"
  rc=$?
  set -e
  if [ "$rc" = 3 ]; then STATUS=3; elif [ "$rc" != 0 ]; then
    echo "soak.sh: no report for $n vehicles" >&2
    exit 1
  fi
  tail -n 1 "$TABLE"
done
echo
cat "$TABLE"
echo
echo "soak.sh: load average at the end $(cut -d' ' -f1-3 /proc/loadavg); logs in $LOG_DIR"
if [ "$STATUS" = 3 ]; then echo "soak.sh: EstimatedStates were LOST (see the table)" >&2; fi
exit "$STATUS"
