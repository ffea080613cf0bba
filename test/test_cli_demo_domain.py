"""`frictiondamper demo` owns its domain: with another monitor already publishing on it, it would count that node's
windows as its own (248 instead of 149, exit 0). It stops and names the other node instead."""

from __future__ import annotations

import subprocess
import sys
import time

import pytest

from frictiondamper_ros.cli.main import main

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def test_demo_refuses_a_domain_with_another_monitor(node_processes, capsys):
    other = subprocess.Popen([sys.executable, "-m", "frictiondamper_ros.ros.squeal_monitor"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL)
    import rclpy

    context = rclpy.Context()
    rclpy.init(context=context)
    watcher = rclpy.create_node("demo_domain_watcher", context=context)
    try:  # the other monitor is up and on the graph before the demo starts
        deadline = time.monotonic() + 60
        while watcher.count_publishers("/squeal_monitor/windows") == 0 and time.monotonic() < deadline:
            time.sleep(0.1)
        assert watcher.count_publishers("/squeal_monitor/windows") == 1 and other.poll() is None
    finally:
        watcher.destroy_node()
        rclpy.try_shutdown(context=context)
    assert main(["demo"]) == 1
    error = capsys.readouterr().err.splitlines()[-1]
    assert error.startswith("frictiondamper demo: 2 nodes publish /squeal_monitor/windows on ROS_DOMAIN_ID")
    assert "/squeal_monitor" in error and "another monitor's windows would be counted" in error
    assert all(process.poll() is not None for process in node_processes[1:])  # the demo's own node is stopped
