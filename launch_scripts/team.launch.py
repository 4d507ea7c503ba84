"""ROS 2 launch file: a simulated team, its bridges and (optionally) the
formation coordinator - the same executables as launch_scripts/sim_team.sh.

    ros2 launch launch_scripts/team.launch.py
    ros2 launch launch_scripts/team.launch.py mission:=config/missions/example.yaml autostart:=true
    ros2 launch launch_scripts/team.launch.py sim:=false vehicles:=my_lauvs.yaml   # real LAUVs

Arguments (name:=value):
    bin_dir     folder of the built executables (default: target/debug of this checkout)
    team        lauv_sim team file (default config/team.yaml)
    vehicles    imc_bridge team file, the same vehicles (default config/vehicles.yaml)
    sim         start lauv_sim (default true; false for real vehicles)
    mission     mission file for formation_coordinator (default: none, no coordinator)
    autostart   the coordinator prepares and starts the mission (default false)
    localhost   keep DDS on loopback (default true)

The executables are plain programs (Rust, ros2-client/rustdds), not ament
packages, so they are started with ExecuteProcess; ROS_DOMAIN_ID and RUST_LOG
are inherited from the environment.
"""

import os

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess, OpaqueFunction, SetEnvironmentVariable
from launch.substitutions import LaunchConfiguration

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _truthy(text):
    return text.strip().lower() in ("1", "true", "yes", "on")


def _processes(context):
    """The processes, built once the launch arguments are known."""
    arg = lambda name: LaunchConfiguration(name).perform(context)  # noqa: E731
    bin_dir = arg("bin_dir")
    localhost = _truthy(arg("localhost"))
    actions = []
    if localhost:
        actions.append(SetEnvironmentVariable("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST"))
    if _truthy(arg("sim")):
        actions.append(
            ExecuteProcess(
                name="lauv_sim",
                cmd=[os.path.join(bin_dir, "lauv_sim"), "--team", arg("team")],
                output="screen",
                sigterm_timeout="10",
            )
        )
    bridge = [os.path.join(bin_dir, "imc_bridge"), "--vehicles", arg("vehicles")]
    if localhost:
        bridge.append("--localhost-only")
    actions.append(ExecuteProcess(name="imc_bridge", cmd=bridge, output="screen", sigterm_timeout="10"))
    mission = arg("mission")
    if mission:
        coordinator = [os.path.join(bin_dir, "formation_coordinator"), "--mission", mission]
        if _truthy(arg("autostart")):
            coordinator.append("--autostart")
        if localhost:
            coordinator.append("--localhost")
        actions.append(
            ExecuteProcess(name="formation_coordinator", cmd=coordinator, output="screen", sigterm_timeout="10")
        )
    return actions


def generate_launch_description():
    defaults = {
        "bin_dir": os.path.join(ROOT, "target", "debug"),
        "team": os.path.join(ROOT, "config", "team.yaml"),
        "vehicles": os.path.join(ROOT, "config", "vehicles.yaml"),
        "sim": "true",
        "mission": "",
        "autostart": "false",
        "localhost": "true",
    }
    declared = [DeclareLaunchArgument(name, default_value=value) for name, value in defaults.items()]
    return LaunchDescription(declared + [OpaqueFunction(function=_processes)])

