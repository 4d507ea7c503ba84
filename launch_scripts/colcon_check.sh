#!/usr/bin/env bash
# colcon build of a workspace that contains this repository, then checks of the
# install tree: the ament index lists imc_ros2 and imc_ros_msgs, every executable
# in lib/imc_ros2/ runs --help, and rclpy imports the interfaces (messages, services
# and the ExecutePlan/RunMission actions) from the colcon install space (not from the venv). Run by .ci/run.
#
#   launch_scripts/colcon_check.sh
#   PROFILE=release launch_scripts/colcon_check.sh   # what a user builds (slow)
#
# Needs Debian's colcon (installed with apt-get when missing and run as root) and
# the ROS wheels of launch_scripts/setup_rclpy.sh (ament_cmake, rosidl, rclpy).
# Most of its time is the rosidl build of imc_ros_msgs (cargo reuses target/):
# 1385 s measured on the shared 2-core machine at load average ~28, nice 19.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
export VENV=${VENV:-$ROOT/.venv-ros}
WS=${COLCON_WS:-$ROOT/build/colcon_ws}
PROFILE=${PROFILE:-dev}
T0=$(date +%s)

if ! command -v colcon >/dev/null 2>&1; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "== installing colcon (apt-get)"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq colcon python3-colcon-ros python3-colcon-cmake
  else
    echo "colcon is required (apt-get install colcon python3-colcon-ros python3-colcon-cmake)" >&2
    exit 1
  fi
fi
if ! "$VENV/bin/python" -c 'import rclpy, ament_package, catkin_pkg' >/dev/null 2>&1; then
  launch_scripts/setup_rclpy.sh
fi

echo "== colcon workspace $WS (the repository linked into src/)"
rm -rf "$WS"
mkdir -p "$WS/src"
ln -s "$ROOT" "$WS/src/imc_ros2"
cd "$WS"
# Only the repository's two ROS packages: a checkout may hold a venv or build
# folders whose share/ trees contain other package.xml files.
ARGS=(-DPython3_EXECUTABLE="$VENV/bin/python" -DBUILD_TESTING=OFF -DIMC_ROS2_CARGO_PROFILE="$PROFILE")
if [ "$PROFILE" = dev ]; then
  # Same feature set as the test builds, so cargo reuses target/.
  ARGS+=("-DIMC_ROS2_CARGO_ARGS=--example;ros_cdr_samples")
fi
PATH="$VENV/bin:$PATH" AMENT_PREFIX_PATH="$VENV" CMAKE_PREFIX_PATH="$VENV" \
  colcon build --base-paths src/imc_ros2/msg src/imc_ros2/ros \
  --event-handlers console_cohesion+ --cmake-args "${ARGS[@]}" >"$WS/colcon.log" 2>&1 ||
  { tail -60 "$WS/colcon.log" >&2; echo "colcon build failed (log: $WS/colcon.log)" >&2; exit 1; }
T1=$(date +%s)

fail=0
check() { if "$@"; then echo "ok   $CHECK"; else echo "FAIL $CHECK" >&2; fail=1; fi; }
for pkg in imc_ros2 imc_ros_msgs; do
  CHECK="ament index lists $pkg"
  check test -f "install/$pkg/share/ament_index/resource_index/packages/$pkg"
done
for exe in imc_bridge formation_coordinator team_view imc_bag lauv_sim imc_tool; do
  CHECK="lib/imc_ros2/$exe --help"
  check bash -c "'install/imc_ros2/lib/imc_ros2/$exe' --help >/dev/null"
done
CHECK="the launch file is installed"
check test -f install/imc_ros2/share/imc_ros2/launch/bridge.launch.py

# The install space as a user sources it: its Python path comes first.
export AMENT_PREFIX_PATH="$VENV"
set +u
# shellcheck disable=SC1091
source install/setup.bash
set -u
CHECK="rclpy finds both packages in the install space and imports the interfaces from it"
check env WS="$WS" "$VENV/bin/python" - <<'PY'
import os, sys
from ament_index_python.packages import get_package_prefix
ws = os.path.realpath(os.environ["WS"])
for pkg in ("imc_ros2", "imc_ros_msgs"):
    prefix = os.path.realpath(get_package_prefix(pkg))
    assert prefix.startswith(ws + "/install/"), f"{pkg} found at {prefix}, not in {ws}/install"
exe = os.path.join(get_package_prefix("imc_ros2"), "lib", "imc_ros2", "imc_bridge")
assert os.access(exe, os.X_OK), exe
import rclpy  # noqa: F401
import imc_ros_msgs.msg, imc_ros_msgs.srv, imc_ros_msgs.action
for mod in (imc_ros_msgs.msg, imc_ros_msgs.action):
    src = os.path.realpath(mod.__file__)
    assert src.startswith(ws + "/install/"), f"{mod.__name__} imported from {src}"
m = imc_ros_msgs.msg.EstimatedState()
assert hasattr(m, "header"), m
# The actions (msg/action/): goal, result and feedback of both.
from imc_ros_msgs.action import ExecutePlan, RunMission
assert hasattr(ExecutePlan.Goal(), "plan_specification")
assert hasattr(ExecutePlan.Feedback(), "progress") and hasattr(ExecutePlan.Result(), "outcome")
assert hasattr(RunMission.Goal(), "mission_yaml") and hasattr(RunMission.Result(), "summary_json")
sys.exit(0)
PY
T2=$(date +%s)
echo "colcon build $((T1 - T0)) s, checks $((T2 - T1)) s"
exit $fail
