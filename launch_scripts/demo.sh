#!/usr/bin/env bash
# The imc_ros2 demo: three simulated LAUVs fly a formation mission with an
# induced fault, everything recorded.
#
#   launch_scripts/demo.sh [--headless] [--no-build] [OUT_DIR]
#
# Runs, all on this host (DDS on loopback, IMC on 127.0.0.1):
#   lauv_sim --team config/demo/team.yaml     three LAUVs; lauv-2 stops 15 s at t=40 s
#   imc_bridge --vehicles config/demo/vehicles.yaml   one process, three bridge nodes
#   imc_bag record --all                      started before the mission
#   formation_coordinator --mission config/missions/demo.yaml --autostart (headless)
#   team_view                                 live terminal view (--headless: plain log)
#   formation_console                         the operator console in the browser (URL printed)
# and writes OUT_DIR (default demo-out/<UTC timestamp>/):
#   bag/          rosbag2 bag (MCAP) of every topic of the run
#   figures/      SVG and PNG figures (imc_bag plot) and run_data.json
#   summary.json  the coordinator's mission summary
#   logs/         every process's log; lsf/ the simulators' IMC logs (Data.lsf)
# Ends in under 3 minutes (after the build); the last line is the verdict.
# Exit status: 0 when the mission succeeded and every output exists, 1 otherwise.
#
# Environment: ROS_DOMAIN_ID (default: one leased in 1-99, lib/dds_domain.sh, so
# parallel runs do not meet), DEMO_TIME_LIMIT (coordinator time limit, s, default 150),
# DEMO_PROFILE=debug (build and run the debug binaries: quicker to build),
# DEMO_CONSOLE (the console's listen address, default 127.0.0.1:8080; "off" = none).
set -uo pipefail
cd "$(dirname "$0")/.." || exit 1
ROOT=$(pwd)

HEADLESS=0
BUILD=1
OUT=""
for arg in "$@"; do
  case "$arg" in
    --headless) HEADLESS=1 ;;
    --no-build) BUILD=0 ;;
    -h|--help) sed -n '2,22p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "demo.sh: unknown option $arg (see --help)" >&2; exit 1 ;;
    *) [ -z "$OUT" ] || { echo "demo.sh: one OUT_DIR only" >&2; exit 1; }; OUT=$arg ;;
  esac
done
OUT=${OUT:-demo-out/$(date -u +%Y%m%dT%H%M%SZ)}
if [ -e "$OUT" ] && [ -n "$(ls -A "$OUT" 2>/dev/null)" ]; then
  echo "demo.sh: $OUT exists and is not empty" >&2
  exit 1
fi
mkdir -p "$OUT/logs" "$OUT/lsf" || exit 1
OUT=$(cd "$OUT" && pwd)

export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
# shellcheck source=lib/dds_domain.sh
. "$ROOT/launch_scripts/lib/dds_domain.sh"
dds_domain_lease demo.sh || exit 1
export RUST_LOG=${RUST_LOG:-info,rustdds=off,ros2_client=error}
TIME_LIMIT=${DEMO_TIME_LIMIT:-150}
PROFILE=${DEMO_PROFILE:-release}
case "$PROFILE" in
  release) BUILD_CMD=(cargo build --release --bins) ;;
  debug) BUILD_CMD=(cargo build --bins) ;;
  *) echo "demo.sh: DEMO_PROFILE must be release or debug" >&2; exit 1 ;;
esac
BIN=${CARGO_TARGET_DIR:-$ROOT/target}/$PROFILE

log() { echo "[demo $(date -u +%H:%M:%S)] $*"; }

if [ "$BUILD" = 1 ]; then
  log "building the $PROFILE binaries (${BUILD_CMD[*]}; the first time this takes several minutes on 2 cores)"
  t0=$(date +%s)
  if ! "${BUILD_CMD[@]}" >"$OUT/logs/build.log" 2>&1; then
    tail -30 "$OUT/logs/build.log"
    log "VERDICT: FAIL (build failed, see $OUT/logs/build.log)"
    exit 1
  fi
  log "build done in $(( $(date +%s) - t0 )) s"
fi
for b in lauv_sim imc_bridge imc_bag formation_coordinator team_view formation_console; do
  if [ ! -x "$BIN/$b" ]; then
    log "VERDICT: FAIL ($BIN/$b missing; build first)"
    exit 1
  fi
done

PIDS=()
VIEW_PID=""
cleanup() {
  trap - EXIT INT TERM
  [ -n "$VIEW_PID" ] && kill "$VIEW_PID" 2>/dev/null
  # Reverse start order; the recorder gets SIGINT so it finishes its bag.
  for ((i=${#PIDS[@]}-1; i>=0; i--)); do
    kill -INT "${PIDS[$i]}" 2>/dev/null
  done
  for p in "${PIDS[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null
  done
  [ "$HEADLESS" = 0 ] && printf '\033[?25h'
}
# shellcheck disable=SC2317  # called by the trap
on_signal() {
  echo
  log "interrupted: stopping every process"
  cleanup
  log "partial outputs in $OUT"
  log "VERDICT: FAIL (interrupted)"
  exit 130
}
trap cleanup EXIT
trap on_signal INT TERM

# A second demo (or any lauv_sim) on the demo's ports would make the bridges talk
# to the other run's vehicles: refuse to start instead.
while read -r port; do
  if (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; then
    log "VERDICT: FAIL (TCP port $port of config/demo/team.yaml is in use: is another demo or lauv_sim running?)"
    exit 1
  fi
done < <(grep -Eo 'tcp_port: *[0-9]+' config/demo/team.yaml | grep -Eo '[0-9]+')

start_t=$(date +%s)
log "ROS_DOMAIN_ID=$ROS_DOMAIN_ID, DDS on loopback; outputs in $OUT"

"$BIN/imc_bag" record --all --localhost -o "$OUT/bag" >"$OUT/logs/imc_bag_record.log" 2>&1 &
REC_PID=$!; PIDS+=("$REC_PID")
"$BIN/lauv_sim" --team config/demo/team.yaml --log "$OUT/lsf" >"$OUT/logs/lauv_sim.log" 2>&1 &
SIM_PID=$!; PIDS+=("$SIM_PID")
sleep 1
if ! kill -0 "$SIM_PID" 2>/dev/null; then
  grep -m1 -i 'error' "$OUT/logs/lauv_sim.log"
  log "VERDICT: FAIL (lauv_sim stopped at start, see $OUT/logs/lauv_sim.log)"
  exit 1
fi
"$BIN/imc_bridge" --vehicles config/demo/vehicles.yaml >"$OUT/logs/imc_bridge.log" 2>&1 &
PIDS+=($!)
CONSOLE=${DEMO_CONSOLE:-127.0.0.1:8080}
if [ "$CONSOLE" != off ]; then
  # The operator console watches the run; it is not part of the verdict (a busy
  # port only costs the console).
  "$BIN/formation_console" --localhost --listen "$CONSOLE" >"$OUT/logs/formation_console.log" 2>&1 &
  PIDS+=($!)
fi
sleep 1
if [ "$CONSOLE" != off ]; then
  url=$(grep -m1 -o 'http://[^ ]*' "$OUT/logs/formation_console.log" 2>/dev/null)
  if [ -n "$url" ]; then
    log "operator console: open $url"
  else
    log "operator console did not start (see $OUT/logs/formation_console.log)"
  fi
fi
log "lauv_sim (3 vehicles), imc_bridge (3 nodes) and the recorder are up; starting the coordinator (mission config/missions/demo.yaml, lauv-2 stops for 15 s at t=40 s)"
"$BIN/formation_coordinator" --mission config/missions/demo.yaml --autostart \
  --summary "$OUT/summary.json" --time-limit "$TIME_LIMIT" \
  >"$OUT/logs/formation_coordinator.log" 2>&1 &
COORD_PID=$!; PIDS+=("$COORD_PID")

if [ "$HEADLESS" = 1 ]; then
  "$BIN/team_view" --plain --interval 5 >"$OUT/logs/team_view.log" 2>&1 &
else
  printf '\033[?25l'
  "$BIN/team_view" 2>"$OUT/logs/team_view.log" &
fi
VIEW_PID=$!

wait "$COORD_PID"
COORD_RC=$?
# Let the last status/events reach the recorder, then stop the view.
sleep 2
kill "$VIEW_PID" 2>/dev/null; wait "$VIEW_PID" 2>/dev/null; VIEW_PID=""
[ "$HEADLESS" = 0 ] && printf '\033[?25h'
log "coordinator exited with status $COORD_RC after $(( $(date +%s) - start_t )) s"

kill -INT "$REC_PID" 2>/dev/null
for _ in $(seq 100); do kill -0 "$REC_PID" 2>/dev/null || break; sleep 0.1; done
wait "$REC_PID" 2>/dev/null
REC_RC=$?
log "recorder finished (status $REC_RC)"
cleanup
trap on_signal INT TERM

"$BIN/imc_bag" info "$OUT/bag" >"$OUT/bag_info.txt" 2>"$OUT/logs/imc_bag_info.log"
INFO_RC=$?
"$BIN/imc_bag" plot "$OUT/bag" -o "$OUT/figures" >"$OUT/logs/imc_bag_plot.log" 2>&1
PLOT_RC=$?

svgs=$(find "$OUT/figures" -maxdepth 1 -name '*.svg' 2>/dev/null | wc -l)
pngs=$(find "$OUT/figures" -maxdepth 1 -name '*.png' 2>/dev/null | wc -l)
msgs=$(grep -Eo '[0-9]+ messages' "$OUT/bag_info.txt" 2>/dev/null | head -1)
success=$(python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print(str(d.get("success") is True).lower())' "$OUT/summary.json" 2>/dev/null || echo missing)
# What the coordinator did about the fault: event kinds other than phase changes.
reaction=$(python3 -c '
import json, sys, collections
d = json.load(open(sys.argv[1]))
c = collections.Counter(e.get("kind", "?") for e in d.get("events", []) if e.get("kind") != "phase")
print(", ".join(f"{n} {k}" for k, n in sorted(c.items())) or "no events")' "$OUT/summary.json" 2>/dev/null || echo "no summary")

echo
log "outputs in $OUT:"
log "  bag:      $OUT/bag  (${msgs:-? messages}; imc_bag info: $OUT/bag_info.txt)"
log "  figures:  $OUT/figures  ($svgs SVG, $pngs PNG)"
log "  summary:  $OUT/summary.json  (success: $success; events: $reaction)"
log "  logs:     $OUT/logs"
log "  took $(( $(date +%s) - start_t )) s"

reasons=()
[ "$COORD_RC" = 0 ] || reasons+=("coordinator exit status $COORD_RC")
[ "$success" = true ] || reasons+=("summary success=$success")
[ "$INFO_RC" = 0 ] || reasons+=("bag unreadable")
[ "$PLOT_RC" = 0 ] && [ "$svgs" -gt 0 ] && [ "$pngs" -gt 0 ] || reasons+=("figures missing")
if [ ${#reasons[@]} = 0 ]; then
  log "VERDICT: PASS (mission done despite lauv-2's 15 s stop [$reaction]; bag, figures, summary, logs written)"
  exit 0
fi
log "VERDICT: FAIL ($(IFS=';'; echo "${reasons[*]}"))"
exit 1
