"""The ROS environment every executable of the package starts rclpy in (imports no rclpy: it runs before)."""

from __future__ import annotations

import importlib.util
import os

from frictiondamper_ros.errors import MissingDependencyError

#: What the commands that talk DDS import: the client library and the message packages of the topics.
ROS_MODULES = ("rclpy", "std_msgs", "diagnostic_msgs", "rcl_interfaces")
#: How to get them, as the README says.
INSTALL_ROS = 'source /opt/ros/jazzy/setup.bash, or pip install "frictiondamper_ros[ros]"'


class RosNotInstalledError(MissingDependencyError):
    """A command needs ROS 2 (rclpy and the message packages) and this Python has not got it (exit 2, as a
    missing extra)."""


def require_ros() -> None:
    """Check, before anything starts or is written, that ROS 2 can be imported.

    Raises
    ------
    RosNotInstalledError
        Naming the missing modules and how to install them (:data:`INSTALL_ROS`), in one line.
    """
    missing = [name for name in ROS_MODULES if importlib.util.find_spec(name) is None]
    if missing:
        raise RosNotInstalledError(f"needs ROS 2 Jazzy ({', '.join(missing)} not installed): {INSTALL_ROS}")


def ensure_loopback_domain() -> None:
    """Keep DDS on loopback, in a domain of this process's own unless one is set, before rclpy starts."""
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    os.environ.setdefault("ROS_DOMAIN_ID", str(30 + os.getpid() % 70))
