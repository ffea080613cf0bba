"""Start the simulated ``wheel_rig`` and, with ``monitor:=true``, a ``squeal_monitor`` listening to it.

    ros2 launch frictiondamper_ros wheel_rig.launch.py
    ros2 launch frictiondamper_ros wheel_rig.launch.py monitor:=true control:=true

Arguments
    ``params_file``: the rig's parameter file (default: the installed ``config/wheel_rig.yaml``).
    ``monitor``: also start a monitor with the installed ``config/squeal_monitor.yaml`` (default ``false``).
    ``control``: the monitor's ``control.enabled`` (default ``false``).
    ``log_level``: ``debug``, ``info``, ``warn``, ``error`` or ``fatal`` (default ``info``).
"""

import os

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare

PACKAGE = "frictiondamper_ros"
LOG_LEVELS = ("debug", "info", "warn", "error", "fatal")


def parameter_file(path: str) -> str:
    """The ``params_file`` argument, refused unless it is a file. launch_ros only warns about a missing one and
    starts the node with its defaults; raised here, launch stops with the reason ("Caught exception in launch")."""
    if not os.path.isfile(path):
        raise FileNotFoundError(f"params_file: {path}: no such parameter file (refusing to start the rig with "
                                "default parameters)")
    return path


def nodes(context):
    """The rig, and the monitor when asked for."""
    log_level = LaunchConfiguration("log_level").perform(context)
    share = FindPackageShare(PACKAGE).perform(context)
    result = [Node(package=PACKAGE, executable="wheel_rig", name="wheel_rig",
                   parameters=[parameter_file(LaunchConfiguration("params_file").perform(context))],
                   ros_arguments=["--log-level", log_level], output="screen")]
    if LaunchConfiguration("monitor").perform(context).lower() == "true":
        control = LaunchConfiguration("control").perform(context).lower() == "true"
        result.append(Node(package=PACKAGE, executable="squeal_monitor", name="squeal_monitor",
                           parameters=[f"{share}/config/squeal_monitor.yaml", {"control.enabled": control}],
                           ros_arguments=["--log-level", log_level], output="screen"))
    return result


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription([
        DeclareLaunchArgument(
            "params_file",
            default_value=PathJoinSubstitution([FindPackageShare(PACKAGE), "config", "wheel_rig.yaml"]),
            description="ROS 2 parameter file for the rig",
        ),
        DeclareLaunchArgument("monitor", default_value="false", choices=["true", "false"],
                              description="also start a squeal_monitor"),
        DeclareLaunchArgument("control", default_value="false", choices=["true", "false"],
                              description="the monitor's control.enabled"),
        DeclareLaunchArgument("log_level", default_value="info", choices=list(LOG_LEVELS),
                              description="logging level"),
        OpaqueFunction(function=nodes),
    ])
