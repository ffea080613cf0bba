"""Soak of the squeal_monitor node: bags/curve_squeal looped at 4x real time, the node's RSS every 30 s.

The node runs as its own process (``python -m frictiondamper_ros.ros.squeal_monitor`` with the bundled parameter
file), the bag is played over loopback DDS by :class:`~frictiondamper_ros.ros.player.BagPlayer` in this process.
At 4x the chunk times advance 4x faster than the sample rate says, so the chunk-time checks are switched off
(``sample_rate_tolerance:=0``) and the gap tolerance raised: every window then goes through the whole analysis
and model, which is the path whose memory is soaked. After the soak, ``--large`` publishes messages of 10^6, 10^7 and
2x10^7 samples (rejected by max_chunk_size) to check that the subscription's buffers do not keep growing with message
size.

Run: ``.venv/bin/python benchmarks/soak_node.py [--minutes 10] [--interval 30] [--large]``.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import threading
import time
from collections import Counter
from pathlib import Path

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(101 - os.getpid() % 40))

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float32MultiArray

from frictiondamper_ros.ros.player import BagPlayer

ROOT = Path(__file__).resolve().parents[1]


def rss_mb(pid: int) -> float:
    """Resident set size of a process [MB], from /proc/<pid>/status."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    raise RuntimeError(f"no VmRSS for {pid}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=10.0)
    parser.add_argument("--interval", type=float, default=30.0, help="seconds between RSS samples")
    parser.add_argument("--rate", type=float, default=4.0, help="playback speed factor")
    parser.add_argument("--large", action="store_true", help="then publish 10^6..2x10^7-sample messages")
    args = parser.parse_args()

    node_process = subprocess.Popen(
        [sys.executable, "-m", "frictiondamper_ros.ros.squeal_monitor", "--ros-args", "--params-file",
         str(ROOT / "config" / "squeal_monitor.yaml"), "-p", "sample_rate_tolerance:=0.0", "-p", "gap_tolerance:=1.0"],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    rclpy.init()
    node = rclpy.create_node("soak_probe")
    levels: Counter[int] = Counter()
    lock = threading.Lock()

    def count(array: DiagnosticArray) -> None:
        with lock:
            for status in array.status:
                levels[status.level[0] if isinstance(status.level, bytes) else int(status.level)] += 1

    node.create_subscription(DiagnosticArray, "/squeal_monitor/windows", count, 1000)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spinning = threading.Event()
    spinning.set()
    spinner = threading.Thread(target=lambda: [executor.spin_once(0.05) for _ in iter(spinning.is_set, False)],
                               daemon=True)
    spinner.start()
    player = BagPlayer(ROOT / "bags" / "curve_squeal", node, rate=args.rate, loop=True, topics=["/vibration"])
    try:
        if not player.wait_for_subscribers(30.0):
            print("the node did not subscribe within 30 s", file=sys.stderr)
            return 1
        time.sleep(1.0)
        start_rss = rss_mb(node_process.pid)
        playing = threading.Thread(target=player.play, daemon=True)
        t0 = time.monotonic()
        playing.start()
        print(f"{'t [s]':>7} {'RSS [MB]':>9} {'windows':>8} {'OK':>7} {'WARN':>7} {'ERROR':>6}")
        print(f"{0:7.0f} {start_rss:9.1f} {0:8d} {0:7d} {0:7d} {0:6d}", flush=True)
        samples = [start_rss]
        deadline = t0 + args.minutes * 60.0
        next_sample = t0 + args.interval
        while next_sample <= deadline + 1e-6:
            time.sleep(max(0.0, next_sample - time.monotonic()))
            if node_process.poll() is not None:
                print(f"the node exited with {node_process.returncode}", file=sys.stderr)
                return 1
            rss = rss_mb(node_process.pid)
            samples.append(rss)
            with lock:
                ok, warn, error = levels[0], levels[1], levels[2]
            print(f"{next_sample - t0:7.0f} {rss:9.1f} {ok + warn + error:8d} {ok:7d} {warn:7d} {error:6d}",
                  flush=True)
            next_sample += args.interval
        player.stop()
        playing.join(timeout=5)
        after_warm_up = samples[min(2, len(samples) - 1)]
        print(f"RSS start {samples[0]:.1f} MB, at 60 s {after_warm_up:.1f} MB, end {samples[-1]:.1f} MB, "
              f"max {max(samples):.1f} MB; growth after warm-up {samples[-1] - after_warm_up:+.1f} MB")
        if args.large:
            publisher = node.create_publisher(Float32MultiArray, "vibration",
                                              QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE))
            time.sleep(1.0)
            print(f"{'message [samples]':>18} {'RSS after [MB]':>15}")
            for size in (10**6, 10**7, 10**7, 2 * 10**7, 10**7):
                message = Float32MultiArray()
                message.data = np.zeros(size, np.float32).tobytes()
                publisher.publish(message)
                del message
                time.sleep(3.0)
                print(f"{size:18d} {rss_mb(node_process.pid):15.1f}", flush=True)
    finally:
        player.stop()
        node_process.terminate()
        try:
            node_process.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            node_process.kill()
        spinning.clear()
        spinner.join(timeout=2)
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
