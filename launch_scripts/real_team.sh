#!/usr/bin/env bash
# Bridges for a real team of LAUVs (no simulator): imc_bridge --vehicles
# VEHICLES_YAML, one ROS node per vehicle in one process. Prints which vehicle
# it connects to over which link first. Ctrl-C stops it.
#
#   launch_scripts/real_team.sh config/vehicles.yaml
#   launch_scripts/real_team.sh my_lauvs.yaml --log-dir /data/run3 --no-build
#
# Options (after the file):
#   --log-dir DIR   log folder (default log/real_team/<UTC time>): imc_bridge.log
#   --no-build      use the binary as it is (IMC_ROS2_BIN, else target/debug)
#
# DDS: the file's dds section decides (localhost_only), and the environment
# (ROS_DOMAIN_ID, ROS_AUTOMATIC_DISCOVERY_RANGE) as for any ROS node: bridges on
# a shore computer and a coordinator elsewhere need the network, not loopback.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)

usage() { sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; }

if [ $# -lt 1 ] || [ "$1" = -h ] || [ "$1" = --help ]; then
  usage
  [ $# -ge 1 ] && exit 0
  exit 2
fi
VEHICLES=$1
shift
LOG_DIR=$ROOT/log/real_team/$(date -u +%Y%m%dT%H%M%SZ)
BUILD=1
while [ $# -gt 0 ]; do
  case "$1" in
  --log-dir) LOG_DIR=${2:?--log-dir needs a folder}; shift 2 ;;
  --no-build) BUILD=0; shift ;;
  *) echo "real_team.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done
[ -f "$VEHICLES" ] || { echo "real_team.sh: $VEHICLES: no such file" >&2; exit 2; }

BIN=${IMC_ROS2_BIN:-$ROOT/target/debug}
if [ "$BUILD" = 1 ]; then
  (cd "$ROOT" && cargo build -q --bin imc_bridge)
fi
[ -x "$BIN/imc_bridge" ] || { echo "real_team.sh: $BIN/imc_bridge not found" >&2; exit 2; }

# What the bridges will dial: "name -> link" of every vehicle entry (a quick
# look at the YAML; imc_bridge itself validates the file and refuses bad ones).
echo "real_team.sh: $VEHICLES:"
awk '
  /^[[:space:]]*-[[:space:]]*name:/ { sub(/.*name:[[:space:]]*/, ""); name = $0 }
  /^[[:space:]]*link:/ && name != "" { sub(/.*link:[[:space:]]*/, ""); sub(/[[:space:]]*#.*/, ""); printf "  /%s/imc_bridge -> %s\n", name, $0; name = "" }
' "$VEHICLES"
echo "  DDS domain ${ROS_DOMAIN_ID:-0}, discovery range ${ROS_AUTOMATIC_DISCOVERY_RANGE:-SUBNET (unless the file says localhost_only)}"

mkdir -p "$LOG_DIR"
echo "real_team.sh: log $LOG_DIR/imc_bridge.log; Ctrl-C stops"
"$BIN/imc_bridge" --vehicles "$VEHICLES" > >(tee "$LOG_DIR/imc_bridge.log") 2>&1 &
PID=$!
trap 'kill -INT "$PID" 2>/dev/null || true' INT TERM
set +e
wait "$PID"
STATUS=$?
# A trapped signal interrupts the first wait; the second waits for the exit.
if kill -0 "$PID" 2>/dev/null; then
  wait "$PID"
  STATUS=$?
fi
exit "$STATUS"
