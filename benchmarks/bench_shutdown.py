"""Shutdown reliability of the colcon-installed executables: start, feed data, signal at a random moment, time the exit.

For every signal kind (SIGINT, SIGTERM, two SIGINTs 5–50 ms apart, as a terminal Ctrl-C under ``ros2 launch``
delivers them, and a storm of SIGINTs 5 ms apart until the process is gone, as a key held down or a launch that
forwards them late) the executable is started ``--runs`` times. While a probe publishes 1024-sample chunks on
``vibration`` at real time (51.2 kHz), the signal arrives at a random moment between 0 and 1.5 s after the node's
subscription matched. A run counts as

- a **hang** when the process has not exited 2 s after the (last; for a storm, the first) signal (it is then
  killed),
- **unclean** when it exited with a non-zero status or printed a traceback.

Targets (issue 19): 0 hangs and 0 unclean exits of 50 for each kind.

``--bare`` runs, instead of an installed executable, the bare rclpy node of the ROS 2 demos' pattern
(``rclpy.init()``, a subscription, ``rclpy.spin``, ``except (KeyboardInterrupt, ExternalShutdownException)``,
``try_shutdown()``): the baseline that shows what rclpy's own signal handling does on this machine.

Run: ``.venv/bin/python benchmarks/bench_shutdown.py [--runs 50] [--source DIR] [--executable squeal_monitor]
[--kind "SIGINT storm"]``.
``--source`` is the package checkout to build (default: this one), so the same script measures another commit::

    git worktree add /tmp/before <commit> && .venv/bin/python benchmarks/bench_shutdown.py --source /tmp/before

DDS stays on loopback, on a private domain.
"""

from __future__ import annotations

import argparse
import os
import random
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(60 + os.getpid() % 30))

import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float32MultiArray

ROOT = Path(__file__).resolve().parents[1]
HANG_SECONDS = 2.0
SAMPLE_RATE = 51200.0
CHUNK = 1024
STORM_INTERVAL = 0.005
#: The signals of each kind; None is a storm: a SIGINT every STORM_INTERVAL until the process is gone.
KINDS: dict[str, tuple[int, ...] | None] = {"SIGINT": (signal.SIGINT,), "SIGTERM": (signal.SIGTERM,),
                                            "SIGINT x2": (signal.SIGINT, signal.SIGINT), "SIGINT storm": None}


BARE_NODE = """
import rclpy
from rclpy.executors import ExternalShutdownException
from std_msgs.msg import Float32MultiArray
rclpy.init()
node = rclpy.create_node("bare_listener")
node.create_subscription(Float32MultiArray, "vibration", lambda message: None, 10)
try:
    rclpy.spin(node)
except (KeyboardInterrupt, ExternalShutdownException):
    pass
finally:
    node.destroy_node()
    rclpy.try_shutdown()
"""


@dataclass
class Outcome:
    exit_seconds: float | None  # None: hung
    returncode: int
    traceback: bool

    @property
    def unclean(self) -> bool:
        return self.exit_seconds is not None and (self.returncode != 0 or self.traceback)


def colcon_build(source: Path, workspace: Path) -> Path:
    """``colcon build`` of the package at ``source``; returns its install prefix."""
    colcon = shutil.which("colcon") or str(Path(sys.prefix) / "bin" / "colcon")
    subprocess.run([colcon, "--log-base", str(workspace / "log"), "build", "--paths", str(source),
                    "--build-base", str(workspace / "build"), "--install-base", str(workspace / "install")],
                   cwd=workspace, check=True, capture_output=True, text=True, timeout=600)
    return workspace / "install" / "frictiondamper_ros"


class Feeder:
    """Publishes noise chunks on ``vibration`` at real time from a background thread."""

    def __init__(self) -> None:
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node("bench_shutdown_probe", context=self.context)
        self.publisher = self.node.create_publisher(Float32MultiArray, "vibration",
                                                    QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE))
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._running = True
        self._thread = threading.Thread(target=self._publish, daemon=True)
        self._thread.start()

    def _publish(self) -> None:
        rng = np.random.default_rng(3)
        message = Float32MultiArray()
        period = CHUNK / SAMPLE_RATE
        next_time = time.monotonic()
        while self._running:
            message.data = rng.normal(0.0, 1.0, CHUNK).astype(np.float32).tobytes()
            self.publisher.publish(message)
            self.executor.spin_once(timeout_sec=0.0)
            next_time += period
            time.sleep(max(0.0, next_time - time.monotonic()))

    def matched(self) -> bool:
        return self.publisher.get_subscription_count() > 0

    def close(self) -> None:
        self._running = False
        self._thread.join()
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()


def send_signals(process: subprocess.Popen, signals: tuple[int, ...] | None, rng: random.Random) -> float:
    """Send one kind's signals; returns when the hang clock starts (the last signal; the first of a storm)."""
    if signals is None:
        sent = time.monotonic()
        while process.poll() is None and time.monotonic() - sent < HANG_SECONDS:
            process.send_signal(signal.SIGINT)
            time.sleep(STORM_INTERVAL)
        return sent
    for index, signum in enumerate(signals):
        if index:
            time.sleep(rng.uniform(0.005, 0.05))
        process.send_signal(signum)
    return time.monotonic()


def one_run(command: list[str], env: dict[str, str], feeder: Feeder, signals: tuple[int, ...] | None,
            rng: random.Random) -> Outcome:
    process = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 30
    while not feeder.matched() and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.02)
    time.sleep(rng.uniform(0.0, 1.5))
    sent = send_signals(process, signals, rng)
    try:
        _, stderr = process.communicate(timeout=max(0.0, sent + HANG_SECONDS - time.monotonic()))
        exit_seconds: float | None = time.monotonic() - sent
    except subprocess.TimeoutExpired:
        process.kill()
        _, stderr = process.communicate()
        exit_seconds = None
    while feeder.matched():  # the next run starts with no subscriber left over
        time.sleep(0.02)
    outcome = Outcome(exit_seconds, process.returncode, "Traceback" in (stderr or ""))
    if outcome.unclean:
        last_line = (stderr or "").strip().splitlines()[-1:] or [""]
        print(f"  unclean: exit {process.returncode}, {last_line[0][:100]}", flush=True)
    return outcome


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=50, help="starts per signal kind (default 50)")
    parser.add_argument("--source", type=Path, default=ROOT, help="package checkout to build (default: this one)")
    parser.add_argument("--executable", default="squeal_monitor", help="installed executable (default squeal_monitor)")
    parser.add_argument("--bare", action="store_true", help="a bare rclpy node instead (the baseline)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--kind", action="append", choices=list(KINDS),
                        help="signal kind to run (repeatable; default: all)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as workspace:
        install = colcon_build(args.source.resolve(), Path(workspace))
        site_packages = next((install / "lib").glob("python3*/site-packages"))
        env = {**os.environ, "PYTHONPATH": str(site_packages)}
        command = [str(install / "lib" / "frictiondamper_ros" / args.executable)]
        if args.bare:
            command = [sys.executable, "-c", BARE_NODE]
        rng = random.Random(args.seed)
        feeder = Feeder()
        what = "bare rclpy node" if args.bare else f"{args.executable} from {args.source}"
        print(f"{what}, {args.runs} runs per kind, hang = no exit {HANG_SECONDS:g} s "
              f"after the signal")
        print(f"{'signal':<12} {'hangs':>7} {'unclean':>8} {'exit p50 [s]':>13} {'exit max [s]':>13}")
        failures = 0
        try:
            for name in args.kind or KINDS:
                signals = KINDS[name]
                outcomes = [one_run(command, env, feeder, signals, rng) for _ in range(args.runs)]
                times = [o.exit_seconds for o in outcomes if o.exit_seconds is not None]
                hangs = sum(o.exit_seconds is None for o in outcomes)
                unclean = sum(o.unclean for o in outcomes)
                failures += hangs + unclean
                p50 = f"{statistics.median(times):.3f}" if times else "-"
                worst = f"{max(times):.3f}" if times else "-"
                print(f"{name:<12} {hangs:>3}/{args.runs:<3} {unclean:>4}/{args.runs:<3} {p50:>13} {worst:>13}",
                      flush=True)
        finally:
            feeder.close()
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
