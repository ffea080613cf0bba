"""Test-wide set-up: keep DDS on loopback with a domain of this process's own, before rclpy is imported."""

import os

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
# A domain per test process so parallel runs (developers, CI) never see each other's topics. Domain IDs 0..101 are
# safe with Fast DDS's default port mapping; 1..100 here.
os.environ.setdefault("ROS_DOMAIN_ID", str(1 + os.getpid() % 100))
os.environ.setdefault("RCUTILS_LOGGING_BUFFERED_STREAM", "1")
