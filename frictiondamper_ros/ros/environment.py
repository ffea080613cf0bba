"""The ROS environment every executable of the package starts rclpy in (imports no rclpy: it runs before)."""

from __future__ import annotations

import os


def ensure_loopback_domain() -> None:
    """Keep DDS on loopback, in a domain of this process's own unless one is set, before rclpy starts."""
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    os.environ.setdefault("ROS_DOMAIN_ID", str(30 + os.getpid() % 70))
