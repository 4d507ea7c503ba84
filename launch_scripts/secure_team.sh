#!/usr/bin/env bash
# A short secured team run: DDS Security enforced on every process, with a
# keystore made fresh by `imc_tool keystore`.
#
#   launch_scripts/secure_team.sh [--no-build] [OUT_DIR]
#
# Builds with `--features security` (debug), creates a keystore (a CA, the
# governance, a bridge and a coordinator enclave), then runs on this host (DDS on
# loopback, IMC on 127.0.0.1): one lauv_sim process with two LAUVs, one
# imc_bridge process per vehicle in the bridge enclave, formation_coordinator headless in the
# coordinator enclave on a 60 m two-vehicle mission. The mission must end `done`
# (coordinator exit 0) and every DDS participant must have been secured (each log
# names its enclave). About a minute after the build; the last line is the verdict.
#
# Environment: ROS_DOMAIN_ID (default: one leased in 1-99, lib/dds_domain.sh), SECURE_TEAM_PORT0 (the
# first simulator's TCP port, default 16106; the second uses the next),
# IMC_ROS2_BIN (binaries built with --features security; default target/debug).
set -uo pipefail
cd "$(dirname "$0")/.." || exit 1
ROOT=$(pwd)
# shellcheck source=lib/team.sh
. "$ROOT/launch_scripts/lib/team.sh"

BUILD=1
OUT=""
for arg in "$@"; do
  case "$arg" in
    --no-build) BUILD=0 ;;
    -h|--help) sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "secure_team.sh: unknown option $arg (see --help)" >&2; exit 2 ;;
    *) OUT=$arg ;;
  esac
done
OUT=${OUT:-$(mktemp -d /tmp/secure_team.XXXXXX)}
if [ -e "$OUT/ks" ]; then
  echo "secure_team.sh: $OUT already holds a keystore" >&2
  exit 1
fi
mkdir -p "$OUT" || exit 1
OUT=$(cd "$OUT" && pwd)
BIN=${IMC_ROS2_BIN:-$ROOT/target/debug}
PORT0=${SECURE_TEAM_PORT0:-16106}
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
# shellcheck source=lib/dds_domain.sh
. "$ROOT/launch_scripts/lib/dds_domain.sh"
dds_domain_lease secure_team.sh || exit 1
export RUST_LOG=${RUST_LOG:-info,rustdds=off,ros2_client=error}

if [ "$BUILD" = 1 ]; then
  echo "secure_team.sh: building with --features security"
  (cd "$ROOT" && cargo build -q --features security --bin imc_tool --bin lauv_sim \
    --bin imc_bridge --bin formation_coordinator) ||
    { echo "secure_team.sh: FAILED: cargo build failed"; exit 1; }
fi

PIDS=()
stop_all() {
  local p
  for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null; done
  for p in "${PIDS[@]}"; do wait "$p" 2>/dev/null; done
}
trap stop_all EXIT
trap 'exit 130' INT TERM

fail() { echo "secure_team.sh: FAILED: $*"; exit 1; }

# The keystore, by the project's own command.
KS=$OUT/ks
"$BIN/imc_tool" keystore create "$KS" >"$OUT/keystore.log" 2>&1 || fail "keystore create (see $OUT/keystore.log)"
for e in bridge coordinator; do
  "$BIN/imc_tool" keystore enclave "$KS" /team/$e --role $e >>"$OUT/keystore.log" 2>&1 ||
    fail "keystore enclave /team/$e (see $OUT/keystore.log)"
done

# The first two vehicles of the scripted team (lib/team.sh), in one lauv_sim process.
{
  echo "vehicles:"
  for i in 1 2; do team_sim_entry "$i" $((PORT0 + i - 1)); done
} >"$OUT/team.yaml"
# One imc_bridge process per vehicle: under DDS Security, RustDDS 0.15.1 delivers
# a writer's samples to one reader per participant only (docs/security.md), and
# every bridge node reads /formation/status (its watchdog).
for i in 1 2; do
  {
    echo "dds: { domain_id: null, localhost_only: true }"
    echo "vehicles:"
    team_bridge_entry "$i" $((PORT0 + i - 1))
  } >"$OUT/vehicles_$i.yaml"
done
team_mission secure_two_lauvs 2 10.0 41.185 41.18554 >"$OUT/mission.yaml"

export ROS_SECURITY_ENABLE=true ROS_SECURITY_STRATEGY=Enforce ROS_SECURITY_KEYSTORE=$KS
echo "secure_team.sh: domain $ROS_DOMAIN_ID, keystore $KS, logs in $OUT"
"$BIN/lauv_sim" --team "$OUT/team.yaml" >"$OUT/lauv_sim.log" 2>&1 &
PIDS+=($!)
sleep 1
for i in 1 2; do
  ROS_SECURITY_ENCLAVE_OVERRIDE=/team/bridge "$BIN/imc_bridge" --vehicles "$OUT/vehicles_$i.yaml" \
    >"$OUT/imc_bridge_$i.log" 2>&1 &
  PIDS+=($!)
done
ROS_SECURITY_ENCLAVE_OVERRIDE=/team/coordinator "$BIN/formation_coordinator" --localhost \
  --mission "$OUT/mission.yaml" --autostart --summary "$OUT/summary.json" --time-limit 150 \
  >"$OUT/formation_coordinator.log" 2>&1 &
COORD=$!
wait "$COORD"
rc=$?

for p in imc_bridge_1 imc_bridge_2 formation_coordinator; do
  grep -q "DDS Security: enclave" "$OUT/$p.log" || fail "$p did not run secured (see $OUT/$p.log)"
done
if [ "$rc" != 0 ]; then
  # The likeliest cause first: a bridge that never finished its DDS set-up.
  for i in 1 2; do
    grep -q "imc_bridge /lauv_$i: started" "$OUT/imc_bridge_$i.log" ||
      fail "imc_bridge of lauv_$i never finished starting, so formation_coordinator exited $rc (see $OUT/imc_bridge_$i.log)"
  done
  fail "formation_coordinator exited $rc (see $OUT/formation_coordinator.log)"
fi
outcome=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1])).get("outcome"))' "$OUT/summary.json" 2>/dev/null)
[ "$outcome" = "done" ] || fail "mission outcome ${outcome:-unknown} (see $OUT/summary.json)"
echo "secure_team.sh: PASS: secured team (bridge and coordinator enclaves, Enforce), mission done"
