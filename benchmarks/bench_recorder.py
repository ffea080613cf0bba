"""How much of its tail ``frictiondamper record`` loses to a SIGKILL with the default chunking.

This process publishes a sensor stream (1024 float32 samples at 50 Hz, ~200 kB/s: far below the 1 MiB chunk size)
on ``/bench/vibration`` for ``--seconds`` into ``frictiondamper record``, kills the recorder with SIGKILL, and
recovers the bag: chunks also end by log time (DEFAULT_RECORD_CHUNK_DURATION, 1 s), so only the open chunk is lost.
Prints, per run, the seconds of stream lost before the kill (the last recovered message to the kill) against the
1.25 s the recorder's chunking promises (a chunk of 1 s plus the timer that closes it); the test suite checks the
behaviour (an intact prefix, a chunk on disk before one chunk's bytes), this the figure.

Run: ``.venv/bin/python benchmarks/bench_recorder.py [--runs 3] [--seconds 3]``.
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(101 - os.getpid() % 40))

import numpy as np
import rclpy
from rclpy.qos import QoSProfile
from soak_common import machine
from std_msgs.msg import Float32MultiArray

from frictiondamper_ros.bag import cdr
from frictiondamper_ros.bag.reader import BagError, BagReader

TOPIC = "/bench/vibration"
PROMISE_S = 1.25


def one_run(node, publisher, directory: Path, seconds: float) -> float:
    """Seconds of stream lost to the kill in one run."""
    bag = directory / "killed"
    recorder = subprocess.Popen([sys.executable, "-m", "frictiondamper_ros.cli.main", "record", "-o", str(bag),
                                 TOPIC], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 30
    while publisher.get_subscription_count() == 0 and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.5)
    sent_at = []
    start = time.monotonic()
    while time.monotonic() - start < seconds:
        chunk = Float32MultiArray()
        chunk.data = np.full(1024, len(sent_at), np.float32).tobytes()
        publisher.publish(chunk)
        sent_at.append(time.monotonic())
        time.sleep(0.02)
    os.kill(recorder.pid, signal.SIGKILL)
    killed_at = time.monotonic()
    recorder.wait(timeout=30)
    try:
        recovered = [int(cdr.decode_float32_multi_array(m.data).data[0])
                     for m in BagReader(bag, recover=True).messages(deserialize=False)]
    except BagError:
        recovered = []
    last = recovered[-1] if recovered else None
    return killed_at - (sent_at[last] if last is not None else start)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=3.0, help="seconds of stream before the kill")
    args = parser.parse_args()
    print(f"bench_recorder: {args.runs} runs of {args.seconds:g} s; {machine()}")
    rclpy.init()
    node = rclpy.create_node("bench_recorder")
    publisher = node.create_publisher(Float32MultiArray, TOPIC, QoSProfile(depth=200))
    try:
        losses = []
        for run in range(args.runs):
            with tempfile.TemporaryDirectory() as scratch:
                losses.append(one_run(node, publisher, Path(scratch), args.seconds))
            print(f"run {run + 1}: {losses[-1]:.2f} s of stream lost to SIGKILL (promise: <= {PROMISE_S} s)",
                  flush=True)
        print(f"worst {max(losses):.2f} s, mean {sum(losses) / len(losses):.2f} s")
        return 0 if max(losses) <= PROMISE_S else 1
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
