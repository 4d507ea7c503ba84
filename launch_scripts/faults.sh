#!/usr/bin/env bash
# Process-level faults of the README fault matrix that the tests do not cover:
# a three-LAUV team (one lauv_sim process per vehicle, one imc_bridge process,
# formation_coordinator headless) flies a 70 m mission while this script
#
#   sim_killed          kills lauv_3's simulator (SIGKILL) 10 s into the mission (the vehicle is gone)
#   sim_restarted       the same, and restarts it 5 s later (a vehicle that comes back without its plan)
#   bridge_killed       kills the imc_bridge process 10 s into the mission, restarts it 3 s later
#   coordinator_killed  kills formation_coordinator 10 s into the mission (the bridges' watchdog must park)
#   vehicle_error       lauv_3 enters ERROR 10 s into the mission (formation_coordinator --simulate)
#   invalid_mission     formation_coordinator --mission with a broken mission file (two kinds)
#
# and prints one table row per fault: what the system did and what was lost.
# Everything is on loopback (127.0.0.1, DDS --localhost). As root, each fault runs
# in its own network namespace that has only a loopback interface (no port or DDS
# clash with anything else on the machine, nothing can leave it); otherwise on the
# host's loopback with a leased ROS_DOMAIN_ID (lib/dds_domain.sh) and TCP ports
# 16006-16008.
#
# Options:
#   --only NAME     run one fault (repeatable)
#   --log-dir DIR   logs (default log/faults/<UTC time>)
#   --no-build      use the binaries as they are (IMC_ROS2_BIN, else target/debug)
# The last line says PASSED (every fault handled as expected) or FAILED.
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=lib/team.sh
. "$ROOT/launch_scripts/lib/team.sh"

ONLY=()
LOG_DIR=$ROOT/log/faults/$(date -u +%Y%m%dT%H%M%SZ)
BUILD=1
usage() { sed -n '2,22p' "$0" | sed 's/^# \{0,1\}//'; }
while [ $# -gt 0 ]; do
  case "$1" in
  --only) ONLY+=("${2:?--only needs a fault name}"); shift 2 ;;
  --log-dir) LOG_DIR=${2:?--log-dir needs a folder}; shift 2 ;;
  --no-build) BUILD=0; shift ;;
  -h | --help) usage; exit 0 ;;
  *) echo "faults.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done
ALL=(sim_killed sim_restarted bridge_killed coordinator_killed vehicle_error invalid_mission)
[ ${#ONLY[@]} -gt 0 ] || ONLY=("${ALL[@]}")
for f in "${ONLY[@]}"; do
  [[ " ${ALL[*]} " == *" $f "* ]] || { echo "faults.sh: unknown fault $f (known: ${ALL[*]})" >&2; exit 2; }
done
command -v python3 >/dev/null || { echo "faults.sh: FAILED: python3 is needed to read the summaries"; exit 1; }

BIN=${IMC_ROS2_BIN:-$ROOT/target/debug}
if [ "$BUILD" = 1 ]; then
  echo "faults.sh: building"
  (cd "$ROOT" && cargo build -q --bin lauv_sim --bin imc_bridge --bin formation_coordinator) ||
    { echo "faults.sh: FAILED: cargo build failed"; exit 1; }
fi
mkdir -p "$LOG_DIR" || exit 1

NS=""
ISOLATE=0
if [ "$(id -u)" = 0 ] && command -v ip >/dev/null && ip netns add "fl$$probe" 2>/dev/null; then
  ip netns del "fl$$probe"
  ISOLATE=1
  PORT0=6006
  echo "faults.sh: each fault in its own network namespace (loopback only)"
else
  PORT0=16006
  # shellcheck source=lib/dds_domain.sh
  . "$ROOT/launch_scripts/lib/dds_domain.sh"
  dds_domain_lease faults.sh || exit 1
  echo "faults.sh: no network namespaces here (not root or no iproute2): host loopback, ROS domain $ROS_DOMAIN_ID"
fi

PIDS=()
run() { # LOG ARGS... : background, in the fault's namespace when isolated; sets LAST
  local log=$1
  shift
  if [ -n "$NS" ]; then
    ip netns exec "$NS" "$@" >"$log" 2>&1 &
  else
    "$@" >"$log" 2>&1 &
  fi
  LAST=$!
  PIDS+=("$LAST")
}
stop_all() {
  team_stop "${PIDS[@]}"
  PIDS=()
  if [ -n "$NS" ]; then ip netns del "$NS" 2>/dev/null || true; fi
  NS=""
}
trap stop_all EXIT
trap 'exit 130' INT TERM

# One vehicle per lauv_sim process, at its lead-in point; the same mission as hosts.sh
# (lib/team.sh), with members dropped after 10 s out of touch.
write_configs() { # DIR
  local d=$1 i
  for i in 1 2 3; do
    {
      echo "vehicles:"
      team_sim_entry "$i" $((PORT0 + i - 1))
    } >"$d/team_$i.yaml"
  done
  {
    echo "dds: { domain_id: null, localhost_only: true }"
    echo "vehicles:"
    for i in 1 2 3; do team_bridge_entry "$i" $((PORT0 + i - 1)); done
  } >"$d/vehicles.yaml"
  team_mission faults_three_lauvs 3 10.0 41.185 41.18531476 41.18562953 >"$d/mission.yaml"
}

new_ns() { # NAME
  [ "$ISOLATE" = 1 ] || return 0
  NS=fl$$$1
  ip netns add "$NS" && ip -n "$NS" link set lo up
}

SIM_PIDS=()
team_up() { # DIR : sims, bridges, coordinator
  local d=$1 i
  SIM_PIDS=()
  for i in 1 2 3; do
    run "$d/lauv_sim_$i.log" "$BIN/lauv_sim" --team "$d/team_$i.yaml"
    SIM_PIDS+=("$LAST")
  done
  sleep 1
  run "$d/imc_bridge.log" "$BIN/imc_bridge" --vehicles "$d/vehicles.yaml" --localhost-only
  BRIDGE_PID=$LAST
  run "$d/formation_coordinator.log" "$BIN/formation_coordinator" --localhost --mission "$d/mission.yaml" \
    --autostart --summary "$d/summary.json" --time-limit 150
  COORD_PID=$LAST
}

wait_running() { # DIR : until the coordinator logs "ready -> running" (90 s at most)
  local d=$1
  for _ in $(seq 450); do
    grep -q "ready -> running" "$d/formation_coordinator.log" 2>/dev/null && return 0
    sleep 0.2
  done
  echo "faults.sh: the mission never started running (see $d)" >&2
  return 1
}

wait_coordinator() { # : until it exits (the time limit is 150 s), sets COORD_STATUS
  local t=0
  while kill -0 "$COORD_PID" 2>/dev/null && [ $t -lt 240 ]; do sleep 1; t=$((t + 1)); done
  kill -INT "$COORD_PID" 2>/dev/null || true
  wait "$COORD_PID"
  COORD_STATUS=$?
}

ROWS=$LOG_DIR/rows.tsv
: >"$ROWS"
row() { printf '%s\t%s\t%s\t%s\t%s\n' "$@" >>"$ROWS"; } # fault ok did lost evidence

# Prints "OK<TAB>what it did<TAB>what was lost" from a summary, for a fault on VEHICLE.
judge() { # SUMMARY EXIT VEHICLE EXPECT
  python3 - "$@" <<'PY'
import json, sys
path, status, vehicle, expect = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
try:
    s = json.load(open(path))
except Exception as e:
    print(f"FAIL\tno summary ({e}), exit {status}\t?")
    sys.exit()
ev = s["events"]
kinds = lambda v: [e["kind"] + (":" + e["text"].split()[-1] if e["kind"] == "link" else "")
                   for e in ev if v in e["vehicles"] and e["kind"] not in ("arrived", "finished")]
q = s["requests"]
fin = [v["name"] for v in s["vehicles"] if v["finished"]]
active = [v["name"] for v in s["vehicles"] if v["active"]]
prog = ", ".join(f"{v['name']} {v['progress']:.0f} %" for v in s["vehicles"])
did = (f"outcome {s['outcome']} (exit {status}); {vehicle} events: {' '.join(kinds(vehicle)) or 'none'}; "
       f"requests {q['sent']} sent / {q['succeeded']} ok / {q['failed']} failed; active at the end: {', '.join(active)}")
lost_v = [v["name"] for v in s["vehicles"] if not v["finished"]]
lost = (f"not finished: {', '.join(lost_v)} ({prog})" if lost_v else f"nothing ({prog})")
answered = q["succeeded"] + q["failed"] == q["sent"]
ok = {"all_done": s["outcome"] == "done" and answered,
      "done_without": s["outcome"] == "done" and answered and vehicle not in active}[expect]
print(f"{'PASS' if ok else 'FAIL'}\t{did}\t{lost}")
PY
}

# ---- the faults -------------------------------------------------------------------
kill9() { # PID : SIGKILL and reap quietly
  kill -KILL "$1" 2>/dev/null
  wait "$1" 2>/dev/null
}

# A fault that hits the running team 10 s into its mission, judged from the summary:
# NAME (its log folder and evidence), NS (its namespace's suffix), ACTION (a function
# called with the log folder once the mission runs: the fault itself), then judge's
# VEHICLE and EXPECT, and the table row's description.
fault_mid_mission() { # NAME NS ACTION VEHICLE EXPECT DESCRIPTION
  local name=$1 ns=$2 action=$3 vehicle=$4 expect=$5 description=$6
  local d=$LOG_DIR/$name ok did lost
  mkdir -p "$d" && write_configs "$d" && new_ns "$ns" && team_up "$d"
  if wait_running "$d"; then
    sleep 10
    "$action" "$d"
  fi
  wait_coordinator
  IFS=$'\t' read -r ok did lost < <(judge "$d/summary.json" "$COORD_STATUS" "$vehicle" "$expect")
  row "$description" "$ok" "$did" "$lost" "faults.sh $name"
  stop_all
}

kill_sim_3() { # DIR
  kill9 "${SIM_PIDS[2]}"
  echo "faults.sh: sim_killed: lauv_3's lauv_sim killed"
}
fault_sim_killed() {
  fault_mid_mission sim_killed sk kill_sim_3 lauv_3 done_without \
    "simulator killed (slave lauv_3, SIGKILL mid-mission, not restarted)"
}

restart_sim_3() { # DIR
  kill9 "${SIM_PIDS[2]}"
  echo "faults.sh: sim_restarted: lauv_3's lauv_sim killed; restarting it in 5 s"
  sleep 5
  run "$1/lauv_sim_3_restarted.log" "$BIN/lauv_sim" --team "$1/team_3.yaml"
}
fault_sim_restarted() {
  fault_mid_mission sim_restarted sr restart_sim_3 lauv_3 done_without \
    "simulator killed and restarted 5 s later (slave lauv_3: back in SERVICE, without its plan)"
}

restart_bridge() { # DIR
  kill9 "$BRIDGE_PID"
  echo "faults.sh: bridge_killed: imc_bridge killed; restarting it in 3 s"
  sleep 3
  run "$1/imc_bridge_restarted.log" "$BIN/imc_bridge" --vehicles "$1/vehicles.yaml" --localhost-only
}
fault_bridge_killed() {
  fault_mid_mission bridge_killed bk restart_bridge lauv_2 all_done \
    "bridge killed (imc_bridge process of all 3, SIGKILL mid-mission, restarted 3 s later)"
}

fault_coordinator_killed() {
  local d=$LOG_DIR/coordinator_killed
  mkdir -p "$d" && write_configs "$d" && new_ns ck && team_up "$d"
  local ok=FAIL did="mission never ran" lost="?"
  if wait_running "$d"; then
    sleep 10
    kill9 "$COORD_PID"
    echo "faults.sh: coordinator_killed: formation_coordinator killed; waiting 12 s for the watchdog"
    sleep 12
    local log=$d/imc_bridge.log parked answered
    parked=$(grep -o "lauv_[0-9]: coordinator status [^ ]* silent for" "$log" | sort -u | wc -l)
    answered=$(grep -o "lauv_[0-9]: park request answered" "$log" | sort -u | wc -l)
    local how
    how=$(grep -o "silent for [0-9.]* s during its mission: [a-z ]*" "$log" | head -1 | sed 's/ at *$//')
    did="the bridges parked $parked of 3 vehicles (status ${how:-never silent}); $answered park requests acknowledged by the vehicles"
    lost="the rest of the mission (by design: vehicles wait on station for an operator)"
    [ "$parked" = 3 ] && [ "$answered" = 3 ] && ok=PASS
  fi
  row "coordinator killed (SIGKILL mid-mission)" "$ok" "$did" "$lost" "faults.sh coordinator_killed"
  stop_all
}

fault_vehicle_error() {
  local d=$LOG_DIR/vehicle_error
  mkdir -p "$d" && write_configs "$d" && new_ns ve
  {
    cat "$d/mission.yaml"
    echo "faults:"
    echo "  - { at_s: 10.0, vehicle: lauv_3, fault: { kind: error } }"
  } >"$d/mission_error.yaml"
  run "$d/formation_coordinator.log" "$BIN/formation_coordinator" --simulate --localhost \
    --mission "$d/mission_error.yaml" --autostart --summary "$d/summary.json" --time-limit 150
  COORD_PID=$LAST
  wait_coordinator
  IFS=$'\t' read -r ok did lost < <(judge "$d/summary.json" "$COORD_STATUS" lauv_3 done_without)
  row "vehicle in ERROR (slave lauv_3, 10 s into the mission; --simulate)" "$ok" "$did" "$lost" "faults.sh vehicle_error"
  stop_all
}

fault_invalid_mission() {
  local d=$LOG_DIR/invalid_mission
  mkdir -p "$d" && write_configs "$d"
  sed 's/^speed: 1.0/spede: 1.0/' "$d/mission.yaml" >"$d/unknown_key.yaml"
  sed 's/east: -20.0, north: -20.0/east: 2.0, north: 0.0/; s/lat: 41.18562953/lat: 141.18562953/' \
    "$d/mission.yaml" >"$d/bad_values.yaml"
  local ok=PASS did=""
  for m in unknown_key bad_values; do
    timeout 30 "$BIN/formation_coordinator" --localhost --mission "$d/$m.yaml" --autostart \
      --summary "$d/$m.summary.json" >"$d/$m.log" 2>&1
    local st=$?
    local msg
    msg=$(sed -n 's/^.*load_mission rejected: mission \(file: \)\{0,1\}//p' "$d/$m.log" | sed 's/\x1b\[[0-9;]*m//g' |
      cut -c1-110 | paste -sd ';' -)
    did+="$m: exit $st, \"${msg}\"; "
    { [ "$st" = 1 ] && [ ! -e "$d/$m.summary.json" ]; } || ok=FAIL
  done
  row "invalid mission (unknown key; slave 2 m from the master + latitude 141)" "$ok" "${did}every problem listed, no request sent" "nothing (refused before start)" "faults.sh invalid_mission"
}

for f in "${ONLY[@]}"; do
  echo "faults.sh: --- $f"
  "fault_$f"
done
trap - EXIT

echo
echo "| fault | result | what the system did | what was lost | evidence |"
echo "|---|---|---|---|---|"
while IFS=$'\t' read -r fault ok did lost ev; do
  echo "| $fault | $ok | $did | $lost | $ev |"
done <"$ROWS" | tee "$LOG_DIR/fault_matrix.md"
echo "faults.sh: logs in $LOG_DIR"
if grep -q $'\tFAIL\t' "$ROWS"; then
  echo "faults.sh: FAILED: a fault was not handled as expected (table above)"
  exit 1
fi
echo "faults.sh: PASSED: ${#ONLY[@]} faults handled"
