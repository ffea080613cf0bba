"""Replay benchmarks: DDS playback timing error, and offline analysis speed as a multiple of real time.

Run: ``.venv/bin/python benchmarks/bench_replay.py [--bag bags/curve_squeal] [--rate 1] [--repeat 1]``, or
``... --offline-only [--baseline /work/base]``

DDS timing: the bag is played with :class:`~frictiondamper_ros.ros.player.BagPlayer` into a subscriber in
another process over loopback. For every ``/vibration`` message, against its scheduled wall-clock time:

- publish: when ``Publisher.publish`` returned in the player;
- rmw: the subscriber middleware's ``received_timestamp`` (DDS delivery, no Python executor);
- callback: when the subscriber's Python callback ran (what a Python node sees).

Target: p99 <= 1 ms (printed as the ratio p99 / 1 ms, below 1 is met). ``baseline`` is a loop that only waits
for the same schedule (no bag, no DDS): the lateness the operating system imposes on any Python process right now.
The machine is shared, so treat one run as indicative and compare the player with the baseline.

Offline: :func:`bench_offline_replay` times ``frictiondamper_ros.analysis.analyse_recording`` with an output bag
(bag duration / wall time, target >= 100x), in this one process, best of 7 (``--offline-only``: every bundled bag,
then a 60 s recording of the two_modes_drift scenario repeated ten times, where the fixed costs of an analysis no
longer count). Parallelism is across recordings, never inside one.

``--offline-only --baseline /work/base`` compares against another checkout of the package instead: one worker
process per checkout (this one and the baseline), each analysing the same bags in its one process, the two taking
turns run by run so that host noise falls on both alike (:func:`bench_offline_against`); best of ``--offline-runs``
each, and the ratio now / baseline. A baseline without ``analyse_recording`` (the original
commit) runs its ``replay_offline(..., parallel=False)``, the same work in one process.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(30 + os.getpid() % 70))

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
TARGET_P99_MS = 1.0
TARGET_OFFLINE_SPEED = 100.0


def run_subscriber(output: str, topic: str, count: int, timeout: float) -> int:
    """Subscriber process: record (callback wall ns, rmw received ns) for ``count`` messages on ``topic``."""
    import rclpy
    from rclpy.qos import QoSProfile
    from std_msgs.msg import Float32MultiArray

    from frictiondamper_ros.bag.typesupport import message_class

    rclpy.init()
    node = rclpy.create_node("bench_replay_subscriber")
    arrivals: list[tuple[int, int]] = []

    def callback(data: bytes, info: dict) -> None:
        arrivals.append((time.time_ns(), int(info["received_timestamp"])))

    cls = message_class(sys.argv[sys.argv.index("--type") + 1]) if "--type" in sys.argv else Float32MultiArray
    node.create_subscription(cls, topic, callback, QoSProfile(depth=1000), raw=True)
    print("ready", flush=True)
    deadline = time.monotonic() + timeout
    while len(arrivals) < count and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
    Path(output).write_text(json.dumps(arrivals))
    node.destroy_node()
    rclpy.shutdown()
    return 0


def percentiles(values_ns: np.ndarray) -> str:
    ms = values_ns / 1e6
    p50, p99 = np.percentile(ms, [50, 99])
    return (f"p50 {p50:7.3f} ms  p99 {p99:7.3f} ms  max {ms.max():7.3f} ms  "
            f"p99/target {p99 / TARGET_P99_MS:6.2f}")


def bench_dds_replay(bag: Path, rate: float, topic: str = "/vibration") -> dict[str, np.ndarray]:
    """Play ``bag`` over DDS into a subscriber process; return lateness arrays [ns] for ``topic``."""
    import rclpy

    from frictiondamper_ros.bag.reader import BagReader
    from frictiondamper_ros.ros.player import BagPlayer

    reader = BagReader(bag)
    info = reader.topics[topic]
    with tempfile.TemporaryDirectory() as scratch:
        output = Path(scratch) / "arrivals.json"
        subscriber = subprocess.Popen(
            [sys.executable, __file__, "--subscriber", str(output), "--topic", topic, "--count",
             str(info.message_count), "--type", info.type_name],
            stdout=subprocess.PIPE, text=True, env=os.environ.copy())
        assert subscriber.stdout is not None
        assert subscriber.stdout.readline().strip() == "ready"
        rclpy.init()
        node = rclpy.create_node("bench_replay_player")
        try:
            player = BagPlayer(reader, node, rate=rate, record_timing=True)
            if not player.wait_for_subscribers(30.0, topics=[topic]):
                raise RuntimeError("the subscriber process never matched")
            result = player.play()
        finally:
            node.destroy_node()
            rclpy.shutdown()
        subscriber.wait(timeout=60)
        arrivals = np.array(json.loads(output.read_text()), dtype=np.int64).reshape(-1, 2)
    timings = [t for t in result.timings if t.topic == topic]
    if len(arrivals) != len(timings):
        raise RuntimeError(f"{len(arrivals)} of {len(timings)} messages arrived")
    scheduled = np.array([t.scheduled_ns for t in timings], dtype=np.int64)
    published = np.array([t.published_ns for t in timings], dtype=np.int64)
    return {"publish": published - scheduled, "rmw": arrivals[:, 1] - scheduled,
            "callback": arrivals[:, 0] - scheduled}


def sleep_baseline(bag: Path, rate: float, topic: str = "/vibration") -> np.ndarray:
    """Lateness [ns] of waking up on the same schedule with the player's wait, publishing nothing.

    This is what the operating system allows on this machine right now; the player cannot do better.
    """
    import threading

    from frictiondamper_ros.bag.reader import BagReader

    times = np.array([m.log_time_ns for m in BagReader(bag).messages(topics=topic, deserialize=False)])
    offsets = np.round((times - times[0]) / rate).astype(np.int64)
    event = threading.Event()
    lateness = np.empty(offsets.size, dtype=np.int64)
    t0 = time.monotonic_ns()
    for i, offset in enumerate(offsets):
        deadline = t0 + int(offset)
        while (remaining := deadline - time.monotonic_ns()) > 0:
            if remaining > 300_000:
                event.wait((remaining - 300_000) / 1e9)
        lateness[i] = time.monotonic_ns() - deadline
    return lateness


def bench_offline_replay(bag: Path, repeat: int = 7) -> float:
    """Offline analysis speed of ``bag`` as a multiple of real time, in this process.

    Times ``frictiondamper_ros.analysis.analyse_recording(bag, output=...)`` end to end (reading the input bag, the
    pipeline, writing the output bag), ``repeat`` runs; the best run counts: host noise only ever slows a run down.
    """
    from frictiondamper_ros.analysis import analyse_recording
    from frictiondamper_ros.bag.reader import BagReader

    duration = BagReader(bag).duration_ns / 1e9
    best = float("inf")
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as scratch:
            start = time.perf_counter()
            analyse_recording(bag, output=Path(scratch) / "out")
            best = min(best, time.perf_counter() - start)
    speed = duration / best
    print(f"offline analysis of {bag.name}: {duration:.2f} s of recording in {best:.3f} s = {speed:.0f}x real time "
          f"(target {TARGET_OFFLINE_SPEED:.0f}x: ratio {speed / TARGET_OFFLINE_SPEED:.2f})")
    return speed


def _analyse_once(bag: Path, output: Path) -> None:
    """One offline analysis of ``bag`` with an output bag, by whichever checkout is on the import path."""
    try:
        from frictiondamper_ros.analysis import analyse_recording
    except ImportError:  # a checkout from before analysis/ (the original commit): its one-process replay
        from frictiondamper_ros.replay import replay_offline

        replay_offline(bag, output, parallel=False)
        return
    analyse_recording(bag, output=output)


def run_offline_worker() -> int:
    """Worker process of :func:`bench_offline_against`: for each bag path read on stdin, analyse it once and print
    the wall time [s] it took."""
    with tempfile.TemporaryDirectory() as scratch:
        for run, line in enumerate(sys.stdin):
            output = Path(scratch) / f"out{run}"
            start = time.perf_counter()
            _analyse_once(Path(line.strip()), output)
            print(time.perf_counter() - start, flush=True)
            shutil.rmtree(output)
    return 0


class _OfflineWorker:
    """A worker process analysing bags with the package of one checkout (``root``: a checkout's top directory)."""

    def __init__(self, root: Path) -> None:
        environment = dict(os.environ, PYTHONPATH=str(root))
        self._process = subprocess.Popen([sys.executable, __file__, "--offline-worker"], stdin=subprocess.PIPE,
                                         stdout=subprocess.PIPE, text=True, env=environment, cwd=root)

    def analyse(self, bag: Path) -> float:
        """Wall time [s] of one analysis of ``bag``."""
        assert self._process.stdin is not None and self._process.stdout is not None
        self._process.stdin.write(f"{bag.resolve()}\n")
        self._process.stdin.flush()
        answer = self._process.stdout.readline()
        if not answer:
            raise RuntimeError(f"the offline worker ended (exit status {self._process.wait()})")
        return float(answer)

    def close(self) -> None:
        assert self._process.stdin is not None
        self._process.stdin.close()
        self._process.wait(timeout=60)


def bench_offline_against(bags: list[Path], baseline: Path, runs: int = 15) -> None:
    """Offline analysis of each bag by this checkout and by ``baseline``, taking turns run by run (which goes first
    alternates); prints the best time of each and the ratio now / baseline (below 1.10: within 10 %)."""
    from frictiondamper_ros.bag.reader import BagReader

    workers = {"base": _OfflineWorker(baseline), "now": _OfflineWorker(ROOT)}
    try:
        for bag in bags:
            for worker in workers.values():
                worker.analyse(bag)  # the first run imports and warms up
            best = dict.fromkeys(workers, float("inf"))
            for run in range(runs):
                for label in sorted(workers, reverse=bool(run % 2)):
                    best[label] = min(best[label], workers[label].analyse(bag))
            duration = BagReader(bag).duration_ns / 1e9
            print(f"offline analysis of {bag.name} ({duration:.1f} s, best of {runs}): base {best['base']:.4f} s, "
                  f"now {best['now']:.4f} s, now/base {best['now'] / best['base']:.3f} "
                  f"({duration / best['now']:.0f}x real time)", flush=True)
    finally:
        for worker in workers.values():
            worker.close()


def long_recording(scratch: Path, name: str = "two_modes_drift", copies: int = 10) -> Path:
    """A bundled scenario with its segments repeated ``copies`` times, simulated into ``scratch``: a recording long
    enough that the fixed costs of an analysis (opening the bags, first calls) no longer count, as for a field
    recording of a minute or more."""
    import yaml

    from frictiondamper_ros.scenario import parse_scenario, synthesize, write_bag

    spec = yaml.safe_load((ROOT / "bags" / name / "scenario.yaml").read_text())
    spec["segments"] = spec["segments"] * copies
    spec["name"] = f"{name}_x{copies}"
    return Path(write_bag(synthesize(parse_scenario(spec)), scratch / spec["name"]).path)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bag", type=Path, default=ROOT / "bags" / "curve_squeal")
    parser.add_argument("--rate", type=float, default=1.0)
    parser.add_argument("--repeat", type=int, default=1, help="DDS replay runs")
    parser.add_argument("--skip-offline", action="store_true")
    parser.add_argument("--offline-only", action="store_true", help="only the offline analysis, of every bundled bag")
    parser.add_argument("--baseline", type=Path, help="with --offline-only: a checkout to compare against, A/B "
                        "in one run (e.g. /work/base)")
    parser.add_argument("--offline-runs", type=int, default=15, help="runs per checkout and bag with --baseline")
    parser.add_argument("--offline-worker", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--subscriber", help=argparse.SUPPRESS)
    parser.add_argument("--topic", default="/vibration", help=argparse.SUPPRESS)
    parser.add_argument("--count", type=int, default=0, help=argparse.SUPPRESS)
    parser.add_argument("--type", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.subscriber:
        return run_subscriber(args.subscriber, args.topic, args.count, timeout=120.0)
    if args.offline_worker:
        return run_offline_worker()
    if args.offline_only:
        bundled = sorted(path for path in (ROOT / "bags").iterdir() if (path / "metadata.yaml").exists())
        with tempfile.TemporaryDirectory() as scratch:
            if args.baseline is not None:
                bench_offline_against([*bundled, long_recording(Path(scratch))], args.baseline, args.offline_runs)
                return 0
            for bag in bundled:
                bench_offline_replay(bag)
            bench_offline_replay(long_recording(Path(scratch)), repeat=3)
        return 0
    print(f"DDS replay of {args.bag.name} at rate {args.rate} (ROS_DOMAIN_ID {os.environ['ROS_DOMAIN_ID']}, "
          f"{os.cpu_count()} CPUs), lateness vs schedule of {args.topic}:")
    collected: dict[str, list[np.ndarray]] = {}
    for run in range(args.repeat):
        collected.setdefault("baseline", []).append(sleep_baseline(args.bag, args.rate, args.topic))
        lateness = bench_dds_replay(args.bag, args.rate, args.topic)
        for key, values in lateness.items():
            collected.setdefault(key, []).append(values)
        if args.repeat > 1:
            print(f"  run {run + 1}: callback {percentiles(lateness['callback'])}")
    for key in ("baseline", "publish", "rmw", "callback"):
        values = np.concatenate(collected[key])
        print(f"  {key:8s} ({values.size} msgs) {percentiles(values)}")
    if not args.skip_offline:
        bench_offline_replay(args.bag)
    return 0


if __name__ == "__main__":
    sys.exit(main())
