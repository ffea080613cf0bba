"""Start one ``squeal_monitor``, or one per wheel, each in its own namespace, with a parameter file.

    ros2 launch frictiondamper_ros squeal_monitor.launch.py
    ros2 launch frictiondamper_ros squeal_monitor.launch.py wheels:="[front_left, front_right]" namespace:=bogie1

Arguments
    ``params_file``: parameter file (default: the installed ``config/squeal_monitor.yaml``; its ``/**:`` key applies
    it to every monitor whatever its name and namespace).
    ``namespace``: namespace of the monitor(s) (default: none).
    ``wheels``: a YAML list of wheel names; each gets a monitor in ``<namespace>/<wheel>``, listening on its own
    ``<namespace>/<wheel>/vibration`` and publishing its outputs there (``/diagnostics`` stays global, by
    convention). Default: one monitor, no wheel namespace.
    ``log_level``: ``debug``, ``info``, ``warn``, ``error`` or ``fatal`` (default ``info``).
"""

import os

import yaml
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
        raise FileNotFoundError(f"params_file: {path}: no such parameter file (refusing to start the monitor(s) with "
                                "default parameters)")
    return path


def wheel_names(text: str) -> list[str]:
    """The ``wheels`` argument as a list of names: ``""`` or ``[]`` is none, ``a`` or ``[a, b]`` one or more."""
    value = yaml.safe_load(text) if text.strip() else []
    names = value if isinstance(value, list) else [value]
    for name in names:
        if not isinstance(name, str) or not name.replace("_", "a").isalnum() or name[0].isdigit():
            raise ValueError(f"wheels: {name!r} is not a valid ROS name (letters, digits and _, not first a digit)")
    if len(set(names)) != len(names):
        raise ValueError(f"wheels: names repeat in {names}")
    return names


def monitor_namespaces(namespace: str, wheels: list[str]) -> list[str]:
    """One namespace per monitor: ``namespace/wheel`` for each wheel, or ``namespace`` alone without wheels."""
    base = namespace.strip("/")
    if not wheels:
        return [base]
    return [f"{base}/{wheel}" if base else wheel for wheel in wheels]


def monitors(context):
    """The monitor nodes for the launch arguments (an ``OpaqueFunction``: ``wheels`` decides how many)."""
    params_file = parameter_file(LaunchConfiguration("params_file").perform(context))
    log_level = LaunchConfiguration("log_level").perform(context)
    wheels = wheel_names(LaunchConfiguration("wheels").perform(context))
    namespaces = monitor_namespaces(LaunchConfiguration("namespace").perform(context), wheels)
    hardware_ids = wheels or [None]  # each wheel's monitor reports its wheel as hardware_id; alone: the file's
    return [
        Node(
            package=PACKAGE,
            executable="squeal_monitor",
            name="squeal_monitor",
            namespace=namespace,
            parameters=[params_file] if hardware_id is None else [params_file, {"hardware_id": hardware_id}],
            ros_arguments=["--log-level", log_level],
            output="screen",
        )
        for namespace, hardware_id in zip(namespaces, hardware_ids, strict=True)
    ]


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription([
        DeclareLaunchArgument(
            "params_file",
            default_value=PathJoinSubstitution([FindPackageShare(PACKAGE), "config", "squeal_monitor.yaml"]),
            description="ROS 2 parameter file for the monitor(s)",
        ),
        DeclareLaunchArgument("namespace", default_value="", description="namespace of the monitor(s)"),
        DeclareLaunchArgument("wheels", default_value="[]",
                              description="YAML list of wheel names: one monitor per wheel, in <namespace>/<wheel>"),
        DeclareLaunchArgument("log_level", default_value="info", choices=list(LOG_LEVELS),
                              description="logging level of the monitor(s)"),
        OpaqueFunction(function=monitors),
    ])
