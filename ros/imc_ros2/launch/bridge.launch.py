"""ROS 2 launch file of the installed package: one vehicle's imc_bridge, started
the ROS way (namespace = vehicle name, the link as a parameter).

    ros2 launch imc_ros2 bridge.launch.py vehicle:=lauv_1 link:=tcp://127.0.0.1:6006

The executable is found through the ament index (lib/imc_ros2/imc_bridge).
"""

import os

from ament_index_python.packages import get_package_prefix
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.actions import ExecuteProcess


def executable(name):
    """lib/imc_ros2/<name> of the installed package (what `ros2 run` starts)."""
    return os.path.join(get_package_prefix("imc_ros2"), "lib", "imc_ros2", name)


def _bridge(context):
    vehicle = context.launch_configurations["vehicle"]
    link = context.launch_configurations["link"]
    return [ExecuteProcess(
        cmd=[executable("imc_bridge"), "--ros-args", "-r", f"__ns:=/{vehicle}", "-p", f"link:={link}"],
        output="screen")]


def generate_launch_description():
    return LaunchDescription([
        DeclareLaunchArgument("vehicle", default_value="lauv_1"),
        DeclareLaunchArgument("link", default_value="tcp://127.0.0.1:6006"),
        OpaqueFunction(function=_bridge),
    ])
