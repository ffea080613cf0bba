"""Soak of the squeal_monitor node: bags/curve_squeal looped at 4x real time; RSS, CPU share, nothing lost.

The node runs as its own process (``python -m frictiondamper_ros.ros.squeal_monitor`` with the bundled parameter
file), the bag is played over loopback DDS by :class:`~frictiondamper_ros.ros.player.BagPlayer` in this process.
At 4x the chunk times advance 4x faster than the sample rate says, so the chunk-time checks are switched off
(``sample_rate_tolerance:=0``) and the gap tolerance raised: every window then goes through the whole analysis
and model, which is the path whose memory is soaked. Reported (benchmarks/soak_common.py): the node's RSS every
``--interval`` s, flat within 5 MB after the warm-up or not, its CPU share; nothing lost: every chunk published
reached the node (its last window record's ``chunks_received``, short of at most one hop's chunks after the last
window) and none was lost in a sequence gap (``lost_chunks``). After the soak, ``--large`` publishes messages of
10^6, 10^7 and 2x10^7 samples (rejected by max_chunk_size) to show what the subscription's buffers keep.

Run: ``nice .venv/bin/python benchmarks/soak_node.py [--minutes 60] [--interval 30] [--large]``.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import tempfile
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
from soak_common import ResourceLog, machine, rss_mb, sample_until, soak_arguments, stop_process
from std_msgs.msg import Float32MultiArray

from frictiondamper_ros.monitor import MonitorConfig, load_parameter_file
from frictiondamper_ros.ros.player import BagPlayer

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config" / "squeal_monitor.yaml"


class WindowCounter:
    """Counts the node's window records by level and keeps the latest record's counters."""

    def __init__(self) -> None:
        self.levels: Counter[int] = Counter()
        self.last: dict[str, str] = {}
        self._lock = threading.Lock()

    def __call__(self, array: DiagnosticArray) -> None:
        with self._lock:
            for status in array.status:
                self.levels[status.level[0] if isinstance(status.level, bytes) else int(status.level)] += 1
                self.last = {kv.key: kv.value for kv in status.values}

    def row(self) -> str:
        with self._lock:
            return (f"windows {sum(self.levels.values()):7d} (OK {self.levels[0]}, WARN {self.levels[1]}, ERROR "
                    f"{self.levels[2]}), chunks received {self.last.get('chunks_received', '-')}")

    def counters(self) -> dict[str, str]:
        with self._lock:
            return dict(self.last)


def _large_messages(node, pid: int) -> None:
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
        print(f"{size:18d} {rss_mb(pid):15.1f}", flush=True)


def _nothing_lost(published: int, counters: dict[str, str]) -> bool:
    config = MonitorConfig.from_parameters(load_parameter_file(CONFIG))
    tail = math.ceil(config.hop / 1024)  # chunks after the last window: no record counts them yet
    received, lost = int(counters.get("chunks_received", 0)), int(counters.get("lost_chunks", 0))
    ok = lost == 0 and 0 <= published - received <= tail
    print(f"chunks published {published}, received by the node {received} (up to {tail} after its last window "
          f"uncounted), lost in sequence gaps {lost}, rejected {counters.get('rejected_chunks', '-')}: "
          f"{'nothing lost' if ok else 'LOST'}")
    return ok


def main() -> int:
    parser = soak_arguments(__doc__.splitlines()[0])
    parser.add_argument("--rate", type=float, default=4.0, help="playback speed factor")
    parser.add_argument("--large", action="store_true", help="then publish 10^6..2x10^7-sample messages")
    args = parser.parse_args()
    print(f"soak_node: {args.minutes:g} min at {args.rate:g}x; {machine()}")

    # The node's log goes to a file: a pipe nobody reads fills up (the looped bag's squeal episodes log INFO lines)
    # and then blocks the node inside its logger, which stalled the first 60-minute soak after 30 minutes.
    node_log = tempfile.TemporaryFile(mode="w+")  # noqa: SIM115 (open for the whole run; closed at exit)
    node_process = subprocess.Popen(
        [sys.executable, "-m", "frictiondamper_ros.ros.squeal_monitor", "--ros-args", "--params-file", str(CONFIG),
         "-p", "sample_rate_tolerance:=0.0", "-p", "gap_tolerance:=1.0"],
        stdout=subprocess.DEVNULL, stderr=node_log, text=True)
    rclpy.init()
    node = rclpy.create_node("soak_probe")
    windows = WindowCounter()
    node.create_subscription(DiagnosticArray, "/squeal_monitor/windows", windows, 1000)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spinning = threading.Event()
    spinning.set()
    spinner = threading.Thread(target=lambda: [executor.spin_once(0.05) for _ in iter(spinning.is_set, False)],
                               daemon=True)
    spinner.start()
    player = BagPlayer(ROOT / "bags" / "curve_squeal", node, rate=args.rate, loop=True, topics=["/vibration"])
    results = []
    try:
        if not player.wait_for_subscribers(30.0):
            print("the node did not subscribe within 30 s", file=sys.stderr)
            return 1
        time.sleep(1.0)
        playing = threading.Thread(target=lambda: results.append(player.play()), daemon=True)
        log = ResourceLog({"squeal_monitor": node_process.pid}, warm_up=args.warm_up)
        playing.start()
        log.header()
        alive = lambda: None if node_process.poll() is None else f"the node exited with {node_process.returncode}"  # noqa: E731
        if not sample_until(log, args.minutes, args.interval, alive, windows.row):
            return 1
        player.stop()
        playing.join(timeout=10)
        time.sleep(2.0)  # the last chunks' windows reach the probe
        flat = log.summary()
        lost_nothing = _nothing_lost(results[0].per_topic["/vibration"] if results else -1, windows.counters())
        if args.large:
            _large_messages(node, node_process.pid)
        return 0 if flat and lost_nothing else 1
    finally:
        player.stop()
        stop_process(node_process, signal.SIGTERM, timeout=10)
        spinning.clear()
        spinner.join(timeout=2)
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
