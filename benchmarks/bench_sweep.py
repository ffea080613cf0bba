"""Benchmark: the squeal monitor keeps up with a squeal sweeping 400 -> 10000 Hz (issue 24 item 2).

The recording is made here by the project's scenario simulator (:func:`sweep_scenario`, written to a scratch
directory: ~30 s at 51.2 kHz is ~7 MB, too large to bundle): rolling noise, a squeal growing at 400 Hz (the bottom of
the band, r = 2 against the default 800 Hz ring), a dwell there, then a geometric sweep to 10 kHz (~0.5 % per
40 ms hop, in linear pieces) at a constant 600 m/s², so that f_s = μs N / (m A) = 0.625 throughout: the damper
slips at every frequency, the costly case of the model below the ring frequency.

1. In-process: the recording's chunks through :class:`~frictiondamper_ros.monitor.pipeline.MonitorPipeline` (what
   the node runs per message), thread CPU time per window (the chunks between two window results, so each window's
   estimator, detector and model work). Printed: p50, p99 and the worst per-window processing / hop (target
   <= 0.25), with the same run on the former model path (``bench_model.former_model_path``) and the ratio.
2. Over DDS: the recording played at real time (:class:`~frictiondamper_ros.ros.player.BagPlayer`) into the node
   (its own process, ``config/squeal_monitor.yaml``), its per-window records (``/squeal_monitor/windows``) taken
   with their DDS receive times. Printed: windows received / expected, chunks the node counted as lost, and the
   worst lateness (receive time - window end) / hop (target: no window later than one hop).

Run: ``.venv/bin/python benchmarks/bench_sweep.py [--sweep-seconds 24] [--offline-only]`` (loopback DDS on a
private domain; set ROS_DOMAIN_ID to choose it).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(140 + os.getpid() % 50))

import numpy as np

from frictiondamper_ros.monitor.config import MonitorConfig, load_parameter_file
from frictiondamper_ros.scenario.spec import Scenario, parse_scenario

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_model import clear_model_caches, former_model_path

ROOT = Path(__file__).resolve().parents[1]
PARAMS = ROOT / "config" / "squeal_monitor.yaml"
TARGET_PROCESSING = 0.25  # worst per-window processing / hop
LOWEST, HIGHEST = 400.0, 10000.0  # [Hz] the node's default squeal band
AMPLITUDE = 600.0  # [m/s²] the squeal's fundamental


def sweep_scenario(sweep_seconds: float = 24.0, dwell_seconds: float = 4.0, pieces: int = 24) -> Scenario:
    """The sweep recording's scenario: 1 s rolling, onset at 400 Hz (0.4 s), a dwell there, the geometric sweep to
    10 kHz in ``pieces`` linear pieces, a decay (0.4 s) and 0.5 s rolling."""
    ratio = (HIGHEST / LOWEST) ** (1.0 / pieces)
    sweep = [{"duration": sweep_seconds / pieces,
              "modes": {"squeal": {"frequency": [LOWEST * ratio**k, LOWEST * ratio ** (k + 1)],
                                   "amplitude": AMPLITUDE}}} for k in range(pieces)]
    return parse_scenario({
        "name": "sweep_400_10000",
        "description": "one mode sweeping the squeal band bottom to top, slipping throughout",
        "start_time": "2026-03-02T09:00:00Z",
        "seed": 24,
        "sample_rate": 51200.0,
        "chunk_samples": 1024,
        "squeal_threshold": 5.0,
        "rolling_noise": {"rms": 3.0, "corner_frequency": 1500.0, "order": 2},
        "sensor_noise_rms": 0.3,
        "modes": [{"name": "squeal", "harmonics": [0.12]}],  # the 2nd harmonic stays below Nyquist at 10 kHz
        "segments": [
            {"duration": 1.0},
            {"duration": 0.4, "modes": {"squeal": {"frequency": LOWEST, "amplitude": [5.0, AMPLITUDE],
                                                    "growth": "exponential"}}},
            {"duration": dwell_seconds, "modes": {"squeal": {"frequency": LOWEST, "amplitude": AMPLITUDE}}},
            *sweep,
            {"duration": 0.4, "modes": {"squeal": {"frequency": HIGHEST, "amplitude": [AMPLITUDE, 2.0],
                                                    "growth": "exponential"}}},
            {"duration": 0.5},
        ],
    }, "sweep_400_10000")


def window_costs(bag: Path, config: MonitorConfig) -> tuple[np.ndarray, list[str]]:
    """(thread CPU time [s] of each window, its message) for the bag's chunks through a fresh pipeline."""
    from frictiondamper_ros.analysis.recording import vibration_chunks
    from frictiondamper_ros.bag.reader import BagReader
    from frictiondamper_ros.monitor.pipeline import MonitorPipeline

    clear_model_caches()
    pipeline = MonitorPipeline(config)
    costs, messages, spent = [], [], 0.0
    with BagReader(bag) as reader:
        for chunk in vibration_chunks(reader, "/vibration"):
            start = time.thread_time()
            results = pipeline.process_chunk(chunk.samples, chunk.time_ns, chunk.dims, chunk.data_offset)
            spent += time.thread_time() - start
            for result in results:
                if result.kind == "window":
                    costs.append(spent)
                    messages.append(result.message)
                    spent = 0.0
    return np.array(costs), messages


def report_offline(bag: Path, config: MonitorConfig) -> int:
    hop = config.hop / config.sample_rate
    with former_model_path():
        before, _ = window_costs(bag, config)
    after, messages = window_costs(bag, config)
    worst = int(np.argmax(after))
    print(f"in-process, {after.size} windows (hop {hop * 1e3:.0f} ms), thread CPU time per window:")
    for name, costs in (("former model path", before), ("now", after)):
        p50, p99 = np.percentile(costs, [50, 99])
        print(f"  {name:17s}: p50 {p50 * 1e3:6.2f} ms, p99 {p99 * 1e3:6.2f} ms, max {costs.max() * 1e3:6.2f} ms")
    print(f"  worst window: {messages[worst]}")
    print(f"  worst per-window processing / hop: {after.max() / hop:.3f} (target <= {TARGET_PROCESSING}; former "
          f"{before.max() / hop:.3f}, ratio {before.max() / after.max():.1f}x; p99 ratio "
          f"{np.percentile(before, 99) / np.percentile(after, 99):.1f}x)")
    return after.size


def replay_over_dds(bag: Path, expected: int, hop: float, log: Path) -> None:
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rclpy.serialization import deserialize_message
    from ros_spinning import spin_in_background

    from frictiondamper_ros.bag.reader import BagReader
    from frictiondamper_ros.ros.player import BagPlayer

    with log.open("w") as sink:  # a file, not a pipe: the node's log must never block it
        node_process = subprocess.Popen([sys.executable, "-m", "frictiondamper_ros.ros.squeal_monitor", "--ros-args",
                                         "--params-file", str(PARAMS)], stdout=sink, stderr=subprocess.STDOUT)
    rclpy.init()
    probe = rclpy.create_node("bench_sweep_probe")
    lock = threading.Lock()
    arrivals: list[tuple[int, int]] = []  # (window end stamp, DDS receive time) [ns]
    lost = ["?"]

    def on_window(payload: bytes, info: dict) -> None:
        message = deserialize_message(payload, DiagnosticArray)
        values = {kv.key: kv.value for kv in message.status[0].values}
        lost[0] = values.get("lost_chunks", lost[0])
        if values.get("kind") == "window":
            stamp = message.header.stamp.sec * 1_000_000_000 + message.header.stamp.nanosec
            with lock:
                arrivals.append((stamp, int(info["received_timestamp"])))

    probe.create_subscription(DiagnosticArray, "/squeal_monitor/windows", on_window,
                              QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE), raw=True)
    executor, spinner = spin_in_background(probe)
    try:
        player = BagPlayer(BagReader(bag), probe, topics=["/vibration"])
        if not player.wait_for_subscribers(30.0, topics=["/vibration"]):
            raise RuntimeError("the node never subscribed to /vibration")
        time.sleep(1.0)  # let the node's other endpoints match the probe too
        player.play()
        deadline = time.monotonic() + 10.0
        while len(arrivals) < expected and time.monotonic() < deadline:
            time.sleep(0.05)
    finally:
        node_process.terminate()
        if node_process.wait(10) not in (0, -15):
            print(f"  (the node ended with {node_process.returncode}: {log.read_text()[-500:]!r})")
        rclpy.try_shutdown()
        spinner.join(timeout=5)
        executor.shutdown()
    with lock:
        late = np.array([(received - stamp) / 1e9 for stamp, received in arrivals])
    print(f"over DDS at real time: {late.size}/{expected} windows received, node's lost_chunks {lost[0]}")
    if late.size:
        print(f"  lateness (DDS receive - window end): p50 {np.percentile(late, 50) * 1e3:.2f} ms, p99 "
              f"{np.percentile(late, 99) * 1e3:.2f} ms, max {late.max() * 1e3:.2f} ms; worst / hop "
              f"{late.max() / hop:.3f} (target <= 1: no window late by more than one hop)")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sweep-seconds", type=float, default=24.0, help="duration of the 400 -> 10000 Hz sweep")
    parser.add_argument("--offline-only", action="store_true", help="skip the DDS replay")
    args = parser.parse_args()
    from frictiondamper_ros.scenario.simulator import simulate

    config = MonitorConfig.from_parameters(load_parameter_file(PARAMS))
    with tempfile.TemporaryDirectory() as scratch:
        bag = Path(scratch) / "sweep_400_10000"
        simulate(sweep_scenario(args.sweep_seconds), bag)
        expected = report_offline(bag, config)
        if not args.offline_only:
            replay_over_dds(bag, expected, config.hop / config.sample_rate, Path(scratch) / "node.log")
    return 0


if __name__ == "__main__":
    sys.exit(main())
