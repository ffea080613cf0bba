"""What a flood of oversized ``vibration`` messages costs the squeal_monitor node in resident memory.

Starts the node (``python -m frictiondamper_ros.ros.squeal_monitor``, bundled parameter file) from ``--source``
(default: this checkout; give an export of another revision, e.g. ``git archive main | tar -x -C /tmp/main``, to
compare), warms it up with normal chunks, then publishes ``--count`` messages of each ``--sizes`` [MB] (float32
zeros, far above ``max_chunk_size``) one every ``--pause`` s, and prints the node's RSS before, after each size's
flood, and its peak (VmHWM), with how many ERROR records (``exceeds max_chunk_size``) came back: a message the
rmw drops before the callback gets none.

Run: ``.venv/bin/python benchmarks/bench_oversized.py [--source DIR] [--sizes 1 16] [--count 10]``.
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(101 - os.getpid() % 40))

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from soak_common import machine, rss_mb, stop_process
from std_msgs.msg import Float32MultiArray

ROOT = Path(__file__).resolve().parents[1]


def peak_rss_mb(pid: int) -> float:
    """Peak resident set size of a process so far [MB] (VmHWM)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024.0
    raise RuntimeError(f"no VmHWM for {pid}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--source", type=Path, default=ROOT, help="source tree whose node runs")
    parser.add_argument("--sizes", type=float, nargs="+", default=[1.0, 16.0], help="message sizes [MB]")
    parser.add_argument("--count", type=int, default=10, help="messages per size")
    parser.add_argument("--pause", type=float, default=0.5, help="seconds between messages")
    args = parser.parse_args()
    print(f"bench_oversized: node from {args.source}; {machine()}")
    node_process = subprocess.Popen(
        [sys.executable, "-m", "frictiondamper_ros.ros.squeal_monitor", "--ros-args", "--params-file",
         str(ROOT / "config" / "squeal_monitor.yaml"), "-p", "sample_rate_tolerance:=0.0"],
        env={**os.environ, "PYTHONPATH": str(args.source)}, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    rclpy.init()
    node = rclpy.create_node("bench_oversized")
    refused = []
    node.create_subscription(DiagnosticArray, "/squeal_monitor/windows",
                             lambda a: refused.extend(s for s in a.status if "exceeds max_chunk_size" in s.message),
                             1000)
    publisher = node.create_publisher(Float32MultiArray, "vibration",
                                      QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE))
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    try:
        deadline = time.monotonic() + 30
        while publisher.get_subscription_count() == 0 and time.monotonic() < deadline:
            time.sleep(0.1)
        quiet = Float32MultiArray()
        quiet.data = np.random.default_rng(1).normal(0, 1, 1024).astype(np.float32).tobytes()
        for _ in range(50):
            publisher.publish(quiet)
            time.sleep(0.02)
        time.sleep(2.0)
        print(f"{'size [MB]':>10} {'messages':>9} {'ERROR records':>14} {'RSS after [MB]':>15} {'peak [MB]':>10}")
        print(f"{'start':>10} {'':>9} {'':>14} {rss_mb(node_process.pid):15.1f} "
              f"{peak_rss_mb(node_process.pid):10.1f}", flush=True)
        for size in args.sizes:
            message = Float32MultiArray()
            message.data = np.zeros(int(size * 1e6 / 4), np.float32).tobytes()
            before = len(refused)
            for _ in range(args.count):
                publisher.publish(message)
                time.sleep(args.pause)
            time.sleep(2.0)
            print(f"{size:10g} {args.count:9d} {len(refused) - before:14d} {rss_mb(node_process.pid):15.1f} "
                  f"{peak_rss_mb(node_process.pid):10.1f}", flush=True)
        alive = node_process.poll() is None
        print(f"node {'still running' if alive else f'exited with {node_process.returncode}'}")
        return 0 if alive else 1
    finally:
        stop_process(node_process, signal.SIGTERM, timeout=10)
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
