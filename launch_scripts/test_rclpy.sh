#!/usr/bin/env bash
# Runs the rclpy test suite (tests/python/) against the Rust code: CDR byte
# equality for every message, a live imc_bridge + lauv_sim seen from rclpy, and a
# formation team driven through the coordinator's services (test_coordinator), the
# execute_plan and run_mission actions from rclpy's ActionClient (test_actions), and
# the TF tree, markers and shipped RViz/Foxglove views of a live team (test_viz).
#
#   launch_scripts/test_rclpy.sh            # all modules, one at a time (RCLPY_JOBS=N: N at once)
#   launch_scripts/test_rclpy.sh test_cdr   # one module (test_cdr, test_bridge, test_params, test_coordinator, test_actions, test_viz)
#   launch_scripts/test_rclpy.sh --jobs 2   # all modules, two at a time
#
# Installs/refreshes the venv (launch_scripts/setup_rclpy.sh) when needed, builds
# the Rust binaries, keeps DDS on loopback on a random domain. Exits non-zero on
# failure; the last line is "N passed, N failed".
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
export VENV=${VENV:-$ROOT/.venv-ros}

# Rebuild the interface package whenever msg/ changed since the last build.
HASH=$(find msg launch_scripts/rclpy_deps launch_scripts/setup_rclpy.sh -type f | LC_ALL=C sort | xargs cat | sha256sum | cut -d' ' -f1)
if [ ! -f "$VENV/.imc_ros_msgs.hash" ] || [ "$(cat "$VENV/.imc_ros_msgs.hash")" != "$HASH" ] ||
  ! "$VENV/bin/python" -c 'import rclpy, imc_ros_msgs.msg' >/dev/null 2>&1; then
  launch_scripts/setup_rclpy.sh
  echo "$HASH" >"$VENV/.imc_ros_msgs.hash"
fi

echo "== building the Rust side"
BINS=(--example ros_cdr_samples)
for b in imc_bridge lauv_sim formation_coordinator; do
  if [ -f "src/bin/$b.rs" ]; then BINS+=(--bin "$b"); fi
done
cargo build -q "${BINS[@]}"

# Loopback only, and a domain of our own so parallel runs do not meet.
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
# The domain is leased like the Rust tests' (lib/dds_domain.sh); the python this
# script execs inherits the lock.
# shellcheck source=lib/dds_domain.sh
. launch_scripts/lib/dds_domain.sh
dds_domain_lease test_rclpy.sh || exit 1
echo "== rclpy suite (loopback only; each module leases a DDS domain of its own in 1-99, see tests/python/harness.py)"
exec "$VENV/bin/python" tests/python/run.py "$@"
