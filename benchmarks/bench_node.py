"""Benchmark of the squeal_monitor node over loopback DDS at 51.2 kHz in 1024-sample chunks.

Measures, in one run:
- end-to-end latency from publishing the chunk that completes a window to receiving that window's /diagnostics
  (p50, p99), at real time;
- the node's CPU share of one core at real time (from /proc/<pid>/stat of the node process);
- the highest sustained input rate without dropped windows, as a multiple of real time.

Targets (issue 5): p99 <= 10 ms, CPU <= 10 % of one core, >= 20x real time.

Run: ``.venv/bin/python benchmarks/bench_node.py [--seconds 20]``. The node runs as its own process
(``python -m frictiondamper_ros.node``) on a private ROS domain, loopback only.
"""

from __future__ import annotations

import argparse
import contextlib
import os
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
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float32MultiArray

ROOT = Path(__file__).resolve().parents[1]
SAMPLE_RATE = 51200.0
CHUNK = 1024
CHUNK_SECONDS = CHUNK / SAMPLE_RATE
CLOCK_TICK = os.sysconf("SC_CLK_TCK")


class Bench(Node):
    def __init__(self) -> None:
        super().__init__("bench_node_probe")
        self.publisher = self.create_publisher(Float32MultiArray, "vibration",
                                               QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE))
        self.lock = threading.Lock()
        self.arrivals: list[tuple[int, int]] = []  # (window end stamp [ns], receive time [ns])
        self.create_subscription(DiagnosticArray, "/diagnostics", self._on_diagnostics, 1000)

    def _on_diagnostics(self, message: DiagnosticArray) -> None:
        now = time.time_ns()
        stamp = message.header.stamp.sec * 1_000_000_000 + message.header.stamp.nanosec
        kind = next((kv.value for kv in message.status[0].values if kv.key == "kind"), "")
        if kind == "window":
            with self.lock:
                self.arrivals.append((stamp, now))


def warm_up(bench: Bench) -> None:
    """Publish quiet chunks until the node answers (discovery complete both ways), then leave a gap of 1 s."""
    quiet = Float32MultiArray()
    quiet.data = np.zeros(CHUNK, np.float32).tobytes()
    deadline = time.monotonic() + 30
    while not bench.arrivals and time.monotonic() < deadline:
        for _ in range(4):
            bench.publisher.publish(quiet)
        wait_until(lambda: bool(bench.arrivals), 0.3)
    time.sleep(1.0)
    with bench.lock:
        bench.arrivals.clear()


def cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICK


def signal_chunks(n: int, seed: int = 1) -> list[bytes]:
    rng = np.random.default_rng(seed)
    t = np.arange(n * CHUNK) / SAMPLE_RATE
    x = 400.0 * np.sin(2 * np.pi * 3150.0 * t) + 2.0 * rng.standard_normal(t.size)
    return [chunk.tobytes() for chunk in x.astype(np.float32).reshape(n, CHUNK)]


def expected_windows(n_chunks: int, window: int = 4096, hop: int = 2048) -> int:
    return max(0, (n_chunks * CHUNK - window) // hop + 1)


def run_stream(bench: Bench, chunks: list[bytes], speed: float) -> float:
    """Publish chunks at `speed` x real time with absolute scheduling; returns the wall time taken."""
    message = Float32MultiArray()
    period = CHUNK_SECONDS / speed
    start = time.perf_counter()
    for k, payload in enumerate(chunks):
        target = start + k * period
        while (delay := target - time.perf_counter()) > 0:
            if delay > 0.0005:  # sleep coarsely, then spin for the last half millisecond
                time.sleep(min(delay, 0.002))
        message.data = payload
        bench.publisher.publish(message)
    return time.perf_counter() - start


def start_node(extra: list[str]) -> subprocess.Popen:
    command = [sys.executable, "-m", "frictiondamper_ros.node", "--ros-args", "--params-file",
               str(ROOT / "config" / "squeal_monitor.yaml"), *extra]
    return subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def wait_until(condition, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.01)
    return condition()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=20.0, help="real-time run length [s]")
    parser.add_argument("--rate-chunks", type=int, default=1000, help="chunks per rate step")
    args = parser.parse_args()

    rclpy.init()
    bench = Bench()
    executor = SingleThreadedExecutor()
    executor.add_node(bench)
    def spin() -> None:
        with contextlib.suppress(ExternalShutdownException):  # rclpy.try_shutdown() at the end
            executor.spin()

    spinner = threading.Thread(target=spin, daemon=True)
    spinner.start()

    # 1. Real time: latency and CPU share, with the node's default timing checks on.
    node = start_node([])
    try:
        assert wait_until(lambda: bench.publisher.get_subscription_count() > 0, 30), "node did not start"
        warm_up(bench)
        chunks = signal_chunks(int(args.seconds / CHUNK_SECONDS))
        cpu0, wall0 = cpu_seconds(node.pid), time.perf_counter()
        run_stream(bench, chunks, 1.0)
        wait_until(lambda: len(bench.arrivals) >= expected_windows(len(chunks)), 5)
        cpu_share = (cpu_seconds(node.pid) - cpu0) / (time.perf_counter() - wall0)
        with bench.lock:
            latencies = np.array([(now - stamp) / 1e6 for stamp, now in bench.arrivals])
        p50, p99 = np.percentile(latencies, [50, 99])
        print(f"real time, {len(chunks)} chunks, {latencies.size}/{expected_windows(len(chunks))} windows")
        print(f"  latency chunk published -> /diagnostics received: p50 {p50:.2f} ms, p99 {p99:.2f} ms "
              f"(target p99 <= 10 ms)")
        print(f"  node CPU: {100 * cpu_share:.1f} % of one core (target <= 10 %)")
    finally:
        node.terminate()
        node.wait(10)

    # 2. Faster than real time: the node must keep every window (timing checks off: chunks arrive early).
    node = start_node(["-p", "sample_rate_tolerance:=0.0", "-p", "queue_depth:=200"])
    best = 0.0
    try:
        assert wait_until(lambda: bench.publisher.get_subscription_count() > 0, 30), "node did not start"
        warm_up(bench)
        chunks = signal_chunks(args.rate_chunks, seed=2)
        for speed in (5, 10, 20, 30, 40, 60, 80, 120, 160):
            with bench.lock:
                bench.arrivals.clear()
            wall = run_stream(bench, chunks, speed)
            wait_until(lambda: len(bench.arrivals) >= expected_windows(len(chunks)), 5 + wall)
            with bench.lock:
                received = len(bench.arrivals)
            achieved = len(chunks) * CHUNK_SECONDS / wall
            ok = received >= expected_windows(len(chunks))
            print(f"  {speed:4d}x requested ({achieved:6.1f}x achieved): {received}/{expected_windows(len(chunks))} "
                  f"windows{'' if ok else '  <- drops'}")
            if not ok:
                break
            best = achieved
            time.sleep(1.0)  # a fresh gap: the node restarts its stream
    finally:
        node.terminate()
        node.wait(10)
    print(f"highest sustained input rate without drops: {best:.1f}x real time (target >= 20x)")
    rclpy.try_shutdown()  # ends executor.spin in the spinner thread
    spinner.join(timeout=5)
    executor.shutdown()
    bench.destroy_node()
    return 0


if __name__ == "__main__":
    sys.exit(main())
