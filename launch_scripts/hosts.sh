#!/usr/bin/env bash
# The three-LAUV team split over three "hosts" made on this machine: Linux network
# namespaces joined by veth pairs, with private addresses that exist only inside
# them (no default route, no link to a real interface: nothing can leave the
# machine). The vehicle links pass through imc_tool relay, so they are slow and
# lossy like a long-range radio, and one of them is cut for 10 s mid-mission.
#
#   vehicles ns  10.77.1.1 --veth-- 10.77.1.2  bridges ns  10.77.2.1 --veth-- 10.77.2.2  coordinator ns
#   lauv_sim --team (3 LAUVs)                  imc_bridge --vehicles        formation_coordinator
#   imc_tool relay x3 (the vehicles' radios)   (one DDS participant)        --mission --autostart
#                                              DDS (RTPS multicast 239.255.0.1 + unicast) over the veth
#
#   lauv_1  tcp via relay  100 ms +- 50 ms, stalls (1 s), a few flipped bits
#   lauv_2  tcp via relay  100 ms +- 50 ms, stalls (1 s), cut for 10 s at --cut-at s
#   lauv_3  udp via relay  100 ms +- 50 ms, 5 % loss, 5 % duplicated, 5 % reordered
#
# Then it checks, from the coordinator's summary and the relays' counters: the
# mission completes; every request was acknowledged or reported failed; the
# duplicated/reordered datagrams did not cause a wrong decision (each phase once,
# in order; each member finished once; no abort); the cut was detected (link
# down) and recovered (link up, member still in the team). The table is printed;
# the last line says PASSED, FAILED or NOT RUN.
#
# Needs root (ip netns) and iproute2 (apt-get install iproute2).
#
# Options:
#   --cut-at S      when lauv_2's 10 s cut starts, s after the relays start (default 45)
#   --seed N        relay seed (default 1): the same seed gives the same impairments
#   --time-limit S  coordinator --time-limit (default 300)
#   --log-dir DIR   logs (default log/hosts/<UTC time>)
#   --no-build      use the binaries as they are (IMC_ROS2_BIN, else target/debug)
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=lib/team.sh
. "$ROOT/launch_scripts/lib/team.sh"

CUT_AT=45
SEED=1
TIME_LIMIT=300
LOG_DIR=$ROOT/log/hosts/$(date -u +%Y%m%dT%H%M%SZ)
BUILD=1

usage() { sed -n '2,31p' "$0" | sed 's/^# \{0,1\}//'; }
not_run() { echo "hosts.sh: NOT RUN: $*"; exit 3; }
failed() { echo "hosts.sh: FAILED: $*"; exit 1; }

while [ $# -gt 0 ]; do
  case "$1" in
  --cut-at) CUT_AT=${2:?--cut-at needs seconds}; shift 2 ;;
  --seed) SEED=${2:?--seed needs a number}; shift 2 ;;
  --time-limit) TIME_LIMIT=${2:?--time-limit needs seconds}; shift 2 ;;
  --log-dir) LOG_DIR=${2:?--log-dir needs a folder}; shift 2 ;;
  --no-build) BUILD=0; shift ;;
  -h | --help) usage; exit 0 ;;
  *) echo "hosts.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done

# ---- can we make hosts here? ----------------------------------------------------
[ "$(id -u)" = 0 ] || not_run "network namespaces need root (ip netns add); run as root"
command -v ip >/dev/null || not_run "no ip command: install iproute2 (apt-get install iproute2)"
command -v python3 >/dev/null || not_run "python3 is needed to read the summary"

P=ih$$ # short: interface names have at most 15 characters
NS_VEH=${P}veh NS_BRG=${P}brg NS_CRD=${P}crd
IF_VB=${P}vb IF_BV=${P}bv IF_BC=${P}bc IF_CB=${P}cb
PIDS=()
NAMES=()

cleanup() {
  # Last started first: the coordinator, then the bridge, the simulator, the relays.
  local i reversed=()
  for ((i = ${#PIDS[@]} - 1; i >= 0; i--)); do reversed+=("${PIDS[i]}"); done
  team_stop "${reversed[@]}"
  PIDS=()
  # Deleting a namespace deletes its veth ends (and so both ends of each pair).
  for ns in "$NS_VEH" "$NS_BRG" "$NS_CRD"; do
    ip netns del "$ns" 2>/dev/null || true
  done
}
trap cleanup EXIT
trap 'exit 130' INT TERM

if ! err=$(ip netns add "$NS_VEH" 2>&1); then
  not_run "cannot create a network namespace here (ip netns add: $err)"
fi
{ ip netns add "$NS_BRG" && ip netns add "$NS_CRD"; } || not_run "ip netns add failed"

nsx() { local ns=$1; shift; ip netns exec "$ns" "$@"; }
setup() {
  # Both ends are created directly inside their namespaces.
  ip link add "$IF_VB" netns "$NS_VEH" type veth peer name "$IF_BV" netns "$NS_BRG" &&
    ip link add "$IF_BC" netns "$NS_BRG" type veth peer name "$IF_CB" netns "$NS_CRD" &&
    ip -n "$NS_VEH" addr add 10.77.1.1/24 dev "$IF_VB" &&
    ip -n "$NS_BRG" addr add 10.77.1.2/24 dev "$IF_BV" &&
    ip -n "$NS_BRG" addr add 10.77.2.1/24 dev "$IF_BC" &&
    ip -n "$NS_CRD" addr add 10.77.2.2/24 dev "$IF_CB" &&
    for ns in "$NS_VEH" "$NS_BRG" "$NS_CRD"; do ip -n "$ns" link set lo up || return 1; done &&
    ip -n "$NS_VEH" link set "$IF_VB" up multicast on &&
    ip -n "$NS_BRG" link set "$IF_BV" up multicast on &&
    ip -n "$NS_BRG" link set "$IF_BC" up multicast on &&
    ip -n "$NS_CRD" link set "$IF_CB" up multicast on &&
    # DDS discovery multicast (239.255.0.1) between the bridges and the coordinator.
    ip -n "$NS_BRG" route add 224.0.0.0/4 dev "$IF_BC" &&
    ip -n "$NS_CRD" route add 224.0.0.0/4 dev "$IF_CB"
}
setup || not_run "namespaces were created but the veth links could not be set up"

# Nothing can leave: no default route, and only lo and our veth ends in each namespace.
for ns in "$NS_VEH" "$NS_BRG" "$NS_CRD"; do
  [ -z "$(ip -n "$ns" route show default)" ] || failed "$ns has a default route"
  extra=$(ip -n "$ns" -o link show | awk -F': ' '{print $2}' | sed 's/@.*//' |
    grep -v -x -e lo -e "$IF_VB" -e "$IF_BV" -e "$IF_BC" -e "$IF_CB" || true)
  [ -z "$extra" ] || failed "$ns has unexpected interfaces: $extra"
done
echo "hosts.sh: hosts (network namespaces; no default route, no link to a real interface):"
for ns in "$NS_VEH" "$NS_BRG" "$NS_CRD"; do
  echo "  $ns: $(ip -n "$ns" -br -4 addr show | awk '{printf "%s %s  ", $1, $3}')"
done
# Routes: bridges reach both neighbours; the coordinator has no route to the vehicles.
ip -n "$NS_BRG" route get 10.77.1.1 >/dev/null 2>&1 || failed "bridges have no route to the vehicles (10.77.1.1)"
ip -n "$NS_BRG" route get 10.77.2.2 >/dev/null 2>&1 || failed "bridges have no route to the coordinator (10.77.2.2)"
ip -n "$NS_CRD" route get 10.77.1.1 >/dev/null 2>&1 && failed "the coordinator has a route to the vehicles (expected none)"
ip -n "$NS_VEH" route get 192.0.2.1 >/dev/null 2>&1 && failed "the vehicles namespace routes to the outside"

# ---- binaries and configuration --------------------------------------------------
BIN=${IMC_ROS2_BIN:-$ROOT/target/debug}
if [ "$BUILD" = 1 ]; then
  echo "hosts.sh: building"
  (cd "$ROOT" && cargo build -q --bin lauv_sim --bin imc_bridge --bin formation_coordinator --bin imc_tool) ||
    failed "cargo build failed"
fi
for b in lauv_sim imc_bridge formation_coordinator imc_tool; do
  [ -x "$BIN/$b" ] || failed "$BIN/$b not found (build it, or set IMC_ROS2_BIN)"
done
mkdir -p "$LOG_DIR/lsf" || failed "cannot create $LOG_DIR"

# Each vehicle starts at its lead-in point (lib/team.sh), on the vehicles' address:
# TCP 6006-6008, UDP 6002-6004, discovery 30100-30102.
{
  echo "vehicles:"
  for i in 1 2 3; do
    read -r lat lon < <(team_lead_in "$i")
    echo "  - { name: lauv-$i, imc_id: 0x00D$i, lat_deg: $lat, lon_deg: $lon, bind: 10.77.1.1,"
    echo "      tcp_port: $((6005 + i)), udp_port: $((6001 + i)), discovery_port: $((30099 + i)) }"
  done
} >"$LOG_DIR/team.yaml"
# lauv_3 over UDP: announce the relay's socket, so the vehicle answers through it.
cat >"$LOG_DIR/vehicles.yaml" <<'EOF'
dds: { domain_id: null, localhost_only: false }
bridge:
  link: { rx_timeout_s: 3.0, request_retry_period_s: 1.0, request_deadline_s: 10.0 }
vehicles:
  - { name: lauv_1, link: "tcp://10.77.1.1:7006", bridge_imc_id: 0x4001, vehicle_imc_id: 0x00D1 }
  - { name: lauv_2, link: "tcp://10.77.1.1:7007", bridge_imc_id: 0x4002, vehicle_imc_id: 0x00D2 }
  - { name: lauv_3, link: "udp://10.77.1.1:7004?discovery=30102&announce=10.77.1.1:7004",
      bridge_imc_id: 0x4003, vehicle_imc_id: 0x00D3 }
EOF
# "Slave B falls behind" without its fault (two 35 m legs north); a member may be
# out of touch for 30 s before it is dropped, so the 10 s cut is ridden out.
team_mission hosts_three_lauvs 3 30.0 41.185 41.18531476 41.18562953 >"$LOG_DIR/mission.yaml"

start() { # NS NAME LOG ARGS... : runs ARGS in namespace NS, output to LOG_DIR/LOG
  local ns=$1 name=$2 log=$3
  shift 3
  ip netns exec "$ns" "$@" >"$LOG_DIR/$log" 2>&1 &
  PIDS+=($!)
  NAMES+=("$name")
  echo "hosts.sh: $ns: started $name (pid $!), log $LOG_DIR/$log"
}

COMMON=(--delay 100ms --jitter 50ms --seed "$SEED" --stats-every 10)
RELAY_T0=$(date +%s.%N)
start "$NS_VEH" relay_lauv_1 relay_lauv_1.log "$BIN/imc_tool" relay "${COMMON[@]}" \
  --listen tcp://10.77.1.1:7006 --to tcp://10.77.1.1:6006 --stall 0.002 --stall-for 1s --corrupt 0.00002
start "$NS_VEH" relay_lauv_2 relay_lauv_2.log "$BIN/imc_tool" relay "${COMMON[@]}" \
  --listen tcp://10.77.1.1:7007 --to tcp://10.77.1.1:6007 --stall 0.002 --stall-for 1s --cut "${CUT_AT}s+10s"
start "$NS_VEH" relay_lauv_3 relay_lauv_3.log "$BIN/imc_tool" relay "${COMMON[@]}" \
  --listen udp://10.77.1.1:7004 --to udp://10.77.1.1:6004 --loss 0.05 --duplicate 0.05 --reorder 0.05
start "$NS_VEH" lauv_sim lauv_sim.log "$BIN/lauv_sim" --team "$LOG_DIR/team.yaml" --log "$LOG_DIR/lsf"
sleep 1
# DDS on every interface of the namespace (lo and the veth ends): that is all there is.
start "$NS_BRG" imc_bridge imc_bridge.log env ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET \
  "$BIN/imc_bridge" --vehicles "$LOG_DIR/vehicles.yaml"
start "$NS_CRD" formation_coordinator formation_coordinator.log env ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET \
  "$BIN/formation_coordinator" --mission "$LOG_DIR/mission.yaml" --autostart \
  --summary "$LOG_DIR/summary.json" --time-limit "$TIME_LIMIT"
COORD_PID=${PIDS[-1]}

echo "hosts.sh: running (the coordinator ends the run; limit ${TIME_LIMIT} s)"
deadline=$(($(date +%s) + TIME_LIMIT + 120))
while kill -0 "$COORD_PID" 2>/dev/null; do
  if [ "$(date +%s)" -gt "$deadline" ]; then
    echo "hosts.sh: the coordinator did not end in time, stopping it" >&2
    kill -INT "$COORD_PID" 2>/dev/null || true
    break
  fi
  for i in "${!PIDS[@]}"; do
    if ! kill -0 "${PIDS[i]}" 2>/dev/null && [ "${PIDS[i]}" != "$COORD_PID" ]; then
      echo "hosts.sh: ${NAMES[i]} ended early (see $LOG_DIR)" >&2
    fi
  done
  sleep 2
done
wait "$COORD_PID"
COORD_STATUS=$?
echo "hosts.sh: formation_coordinator exited with status $COORD_STATUS"
cleanup # the relays print their summary lines on SIGINT
trap - EXIT

[ -s "$LOG_DIR/summary.json" ] || failed "no summary written (exit $COORD_STATUS; see $LOG_DIR/formation_coordinator.log)"

# ---- the verdict -----------------------------------------------------------------
python3 - "$LOG_DIR" "$COORD_STATUS" "$RELAY_T0" "$CUT_AT" <<'PY'
import json, re, sys
log, status, relay_t0, cut_at = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
s = json.load(open(f"{log}/summary.json"))
ev = s["events"]
checks = []  # (ok, what, evidence)

def relay(name):
    text = open(f"{log}/relay_{name}.log").read()
    m = re.findall(r"relay summary: up: (.*) \| down: (.*) \| connections (\d+), cut connections (\d+)", text)
    if not m:
        return None
    up, down, conns, cuts = m[-1]
    def parse(t):
        d = {}
        for k, v in re.findall(r"(forwarded|dropped|duplicated|reordered|corrupted|stalls|cut) (\d+)", t):
            d[k] = int(v)
        return d
    return {"up": parse(up), "down": parse(down), "connections": int(conns), "cut_connections": int(cuts)}

r = {n: relay(n) for n in ("lauv_1", "lauv_2", "lauv_3")}
print("\nRelay counters (up = bridge to vehicle, down = vehicle to bridge):")
print("| link | forwarded up/down | dropped | duplicated | reordered | corrupted B | stalls | connections (cut) |")
print("|---|---|---|---|---|---|---|---|")
for n, c in r.items():
    if c is None:
        print(f"| {n} | no summary line |")
        continue
    u, d = c["up"], c["down"]
    f = lambda k: f"{u.get(k, 0)}/{d.get(k, 0)}"
    print(f"| {n} | {f('forwarded')} | {f('dropped')} | {f('duplicated')} | {f('reordered')} | "
          f"{f('corrupted')} | {f('stalls')} | {c['connections']} ({c['cut_connections']}) |")

# 1. The mission completes.
checks.append((s["outcome"] == "done" and status == 0, "mission completes",
               f"outcome {s['outcome']}, exit {status}, mission time {s.get('mission_time_s') or 0:.1f} s, "
               f"team progress {s['team_progress']:.0f} %"))
# 2. Every request acknowledged or reported failed.
q = s["requests"]
checks.append((q["sent"] > 0 and q["succeeded"] + q["failed"] == q["sent"],
               "every request acknowledged or reported failed",
               f"sent {q['sent']}, succeeded {q['succeeded']}, failed {q['failed']}"))
# 3. Duplicates and reordering: no wrong decision.
u3 = r["lauv_3"]
dup = (u3["up"].get("duplicated", 0) + u3["down"].get("duplicated", 0)) if u3 else 0
reo = (u3["up"].get("reordered", 0) + u3["down"].get("reordered", 0)) if u3 else 0
lost = (u3["up"].get("dropped", 0) + u3["down"].get("dropped", 0)) if u3 else 0
finished = {}
for e in ev:
    if e["kind"] == "finished":
        for v in e["vehicles"]:
            finished[v] = finished.get(v, 0) + 1
bad_kinds = sorted({e["kind"] for e in ev if e["kind"] in ("aborted", "infeasible", "detached")})
v3 = next((v for v in s["vehicles"] if v["name"] == "lauv_3"), None)
times = s["phase_times"]
monotonic = all(times.get(a, -1) <= times.get(b, 1e18) for a, b in
                zip(["loaded", "preparing", "ready", "running"], ["preparing", "ready", "running", "done"]))
dec_ok = (dup > 0 and reo > 0 and not bad_kinds and monotonic and "aborted" not in times
          and all(finished.get(v["name"], 0) == 1 for v in s["vehicles"])
          and v3 is not None and v3["active"] and v3["finished"])
checks.append((dec_ok, "duplicated/reordered datagrams cause no wrong decision",
               f"lauv_3 link: {dup} duplicated, {reo} reordered, {lost} lost; phases in order "
               f"{'/'.join(k for k in ['loaded','preparing','ready','running','done'] if k in times)}; "
               f"finished once each {finished}; abort/infeasible/detach events: {bad_kinds or 'none'}"))
# 4. The cut is detected and recovered.
links2 = [(e["t"], e["text"]) for e in ev if e["kind"] == "link" and "lauv_2" in e["vehicles"]]
down = [t for t, x in links2 if x.endswith("down")]
up_after = [t for t, x in links2 if x.endswith("up") and down and t > down[0]]
v2 = next((v for v in s["vehicles"] if v["name"] == "lauv_2"), None)
cut_rel = relay_t0 + cut_at - s["loaded_at_epoch_s"]  # s since load
order = ["loaded", "preparing", "ready", "running", "done", "aborted"]
in_phase = ([k for k in order if k in times and times[k] <= cut_rel] or ["before load"])[-1]
c2 = r["lauv_2"]
cut_ok = (bool(down) and bool(up_after) and v2 is not None and v2["active"] and v2["finished"]
          and c2 is not None and c2["cut_connections"] >= 1)
checks.append((cut_ok, "10 s cut detected and recovered",
               f"cut at {cut_rel:.1f} s after load (phase {in_phase}); lauv_2 link down at "
               f"{f'{down[0]:.1f}' if down else '-'} s, up again at {f'{up_after[0]:.1f}' if up_after else '-'} s; "
               f"still in the team and finished: {bool(v2 and v2['active'] and v2['finished'])}"))

print("\nSummary events by kind:", {k: sum(1 for e in ev if e["kind"] == k) for k in sorted({e['kind'] for e in ev})})
print("Phase times (s since load):", {k: round(v, 1) for k, v in times.items()})
print("\n| check | result | evidence |\n|---|---|---|")
for ok, what, evidence in checks:
    print(f"| {what} | {'PASS' if ok else 'FAIL'} | {evidence} |")
sys.exit(0 if all(ok for ok, _, _ in checks) else 1)
PY
VERDICT=$?
echo "hosts.sh: logs and summary in $LOG_DIR"
[ "$VERDICT" = 0 ] || failed "a check did not pass (table above)"
echo "hosts.sh: PASSED: the mission completed across three network namespaces over impaired links"
