#!/usr/bin/env bash
# Starts a simulated team: lauv_sim --team (every vehicle in one process, IMC on
# 127.0.0.1) and imc_bridge --vehicles for the same vehicles (one ROS node per
# vehicle), optionally formation_coordinator with a mission. Ctrl-C (or SIGTERM)
# stops everything cleanly; logs go to one folder.
#
#   launch_scripts/sim_team.sh                                  # config/team.yaml + config/vehicles.yaml
#   launch_scripts/sim_team.sh --mission config/missions/example.yaml
#   launch_scripts/sim_team.sh --team T.yaml --vehicles V.yaml --log-dir /tmp/run1
#
# Options:
#   --team FILE       lauv_sim team file (default config/team.yaml)
#   --vehicles FILE   imc_bridge team file, same vehicles (default config/vehicles.yaml)
#   --mission FILE    also start formation_coordinator --mission FILE
#   --autostart       with --mission: the coordinator prepares and starts the mission
#   --console ADDR    formation_console listen address (default 127.0.0.1:8080)
#   --no-console      do not start the operator console
#   --log-dir DIR     logs (default log/sim_team/<UTC time>): lauv_sim.log,
#                     imc_bridge.log, formation_coordinator.log,
#                     formation_console.log, lsf/ (the sims' DUNE-like logs), pids
#   --no-build        use the binaries as they are (IMC_ROS2_BIN, else target/debug)
#
# DDS stays on loopback unless ROS_AUTOMATIC_DISCOVERY_RANGE is set to something
# else than LOCALHOST by the caller. ROS_DOMAIN_ID and RUST_LOG are passed on.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)

TEAM=$ROOT/config/team.yaml
VEHICLES=$ROOT/config/vehicles.yaml
MISSION=""
AUTOSTART=0
LOG_DIR=$ROOT/log/sim_team/$(date -u +%Y%m%dT%H%M%SZ)
BUILD=1
CONSOLE=127.0.0.1:8080

usage() { sed -n '2,24p' "$0" | sed 's/^# \{0,1\}//'; }

while [ $# -gt 0 ]; do
  case "$1" in
  --team) TEAM=${2:?--team needs a file}; shift 2 ;;
  --vehicles) VEHICLES=${2:?--vehicles needs a file}; shift 2 ;;
  --mission) MISSION=${2:?--mission needs a file}; shift 2 ;;
  --autostart) AUTOSTART=1; shift ;;
  --console) CONSOLE=${2:?--console needs an address}; shift 2 ;;
  --no-console) CONSOLE=""; shift ;;
  --log-dir) LOG_DIR=${2:?--log-dir needs a folder}; shift 2 ;;
  --no-build) BUILD=0; shift ;;
  -h | --help) usage; exit 0 ;;
  *) echo "sim_team.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done

for f in "$TEAM" "$VEHICLES" ${MISSION:+"$MISSION"}; do
  [ -f "$f" ] || { echo "sim_team.sh: $f: no such file" >&2; exit 2; }
done

export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
LOCAL_FLAG=()
if [ "$ROS_AUTOMATIC_DISCOVERY_RANGE" = LOCALHOST ]; then LOCAL_FLAG=(--localhost-only); fi

BIN=${IMC_ROS2_BIN:-$ROOT/target/debug}
if [ "$BUILD" = 1 ]; then
  BINS=(--bin lauv_sim --bin imc_bridge)
  if [ -n "$CONSOLE" ]; then BINS+=(--bin formation_console); fi
  if [ -n "$MISSION" ]; then BINS+=(--bin formation_coordinator); fi
  echo "sim_team.sh: building ${BINS[*]}"
  (cd "$ROOT" && cargo build -q "${BINS[@]}")
fi
for b in lauv_sim imc_bridge ${MISSION:+formation_coordinator} ${CONSOLE:+formation_console}; do
  [ -x "$BIN/$b" ] || { echo "sim_team.sh: $BIN/$b not found (build it, or set IMC_ROS2_BIN)" >&2; exit 2; }
done

mkdir -p "$LOG_DIR/lsf"
: >"$LOG_DIR/pids"
PIDS=()

start() { # NAME ARGS... : runs NAME in the background, output to LOG_DIR/NAME.log
  local name=$1
  shift
  "$BIN/$name" "$@" >"$LOG_DIR/$name.log" 2>&1 &
  PIDS+=($!)
  echo "$name $!" >>"$LOG_DIR/pids"
  echo "sim_team.sh: started $name (pid $!), log $LOG_DIR/$name.log"
}

STOPPING=0
stop() {
  [ "$STOPPING" = 1 ] && return
  STOPPING=1
  echo "sim_team.sh: stopping"
  # Reverse order: the coordinator first, the simulated vehicles last. SIGINT is
  # what the executables handle (as Ctrl-C); SIGKILL after 10 s.
  local i
  for ((i = ${#PIDS[@]} - 1; i >= 0; i--)); do
    kill -INT "${PIDS[i]}" 2>/dev/null || true
  done
  # A deadline in wall-clock seconds, not a count of 0.1 s sleeps: on a loaded
  # machine each round takes longer than its sleep (seen: over 30 s for 100).
  local deadline=$((SECONDS + 10))
  while ((SECONDS < deadline)); do
    local alive=0
    for p in "${PIDS[@]}"; do
      if kill -0 "$p" 2>/dev/null; then alive=1; fi
    done
    [ "$alive" = 0 ] && break
    sleep 0.1
  done
  for p in "${PIDS[@]}"; do
    if kill -0 "$p" 2>/dev/null; then
      echo "sim_team.sh: pid $p did not stop, killing it" >&2
      kill -KILL "$p" 2>/dev/null || true
    fi
  done
  wait 2>/dev/null || true
  echo "sim_team.sh: stopped; logs in $LOG_DIR"
}
trap 'stop; exit 0' INT TERM

start lauv_sim --team "$TEAM" --log "$LOG_DIR/lsf"
sleep 1 # the sims' TCP servers are up before the bridges dial (they retry anyway)
start imc_bridge --vehicles "$VEHICLES" "${LOCAL_FLAG[@]}"
if [ -n "$MISSION" ]; then
  COORD=(--mission "$MISSION")
  if [ "$AUTOSTART" = 1 ]; then COORD+=(--autostart); fi
  if [ "$ROS_AUTOMATIC_DISCOVERY_RANGE" = LOCALHOST ]; then COORD+=(--localhost); fi
  start formation_coordinator "${COORD[@]}"
fi
if [ -n "$CONSOLE" ]; then
  CONSOLE_ARGS=(--listen "$CONSOLE")
  if [ "$ROS_AUTOMATIC_DISCOVERY_RANGE" = LOCALHOST ]; then CONSOLE_ARGS+=(--localhost); fi
  start formation_console "${CONSOLE_ARGS[@]}"
  url=""
  for _ in $(seq 50); do
    url=$(grep -m1 -o 'http://[^ ]*' "$LOG_DIR/formation_console.log" 2>/dev/null || true)
    [ -n "$url" ] && break
    sleep 0.2
  done
  echo "sim_team.sh: operator console: open ${url:-(not started yet, see $LOG_DIR/formation_console.log)}"
fi
echo "sim_team.sh: running (DDS range $ROS_AUTOMATIC_DISCOVERY_RANGE, domain ${ROS_DOMAIN_ID:-0}); Ctrl-C stops"

# Runs until Ctrl-C, or until one of the processes ends by itself (then the
# others are stopped too and its exit status is ours).
set +e
wait -n "${PIDS[@]}"
STATUS=$?
set -e
if [ "$STOPPING" = 0 ]; then
  echo "sim_team.sh: a process ended by itself (status $STATUS)" >&2
  stop
  exit "$STATUS"
fi
