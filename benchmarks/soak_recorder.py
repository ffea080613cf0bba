"""Soak of ``frictiondamper record``: a vibration stream and its truth for ``--minutes``; RSS, CPU, nothing lost.

This process publishes, over loopback DDS with reliable QoS, ``--rate`` chunks per second of 1024 float32 samples
on ``/soak/vibration`` (4 kB each) and one Float64 per chunk on ``/soak/value``; ``frictiondamper record`` runs as
its own process into a temporary bag. Reported (benchmarks/soak_common.py): the recorder's RSS every
``--interval`` s, flat within 5 MB after the warm-up or not, its CPU share; after SIGINT, nothing lost: the bag
holds every message published (publishers wait until the recorder acknowledged each), bit for bit by sequence.
With ``--max-bag-duration`` / ``--max-bag-size`` the recorder splits the bag (``record -d`` / ``-b``) and the check
reads it across its files; also printed: the RSS slope after the warm-up (least squares, MB per hour).

Run: ``nice .venv/bin/python benchmarks/soak_recorder.py [--minutes 60] [--rate 200] [--max-bag-duration 60]``.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(101 - os.getpid() % 40))

import numpy as np
import rclpy
from mcap.reader import make_reader
from rclpy.duration import Duration
from rclpy.qos import QoSProfile
from soak_common import ResourceLog, machine, sample_until, soak_arguments
from std_msgs.msg import Float32MultiArray, Float64

from frictiondamper_ros.bag import cdr
from frictiondamper_ros.bag.reader import BagReader

TOPICS = ("/soak/vibration", "/soak/value")


def publish(vibration, value, rate: float, stop: threading.Event, sent: list[int], acked: list[bool]) -> None:
    """``rate`` chunks per second until ``stop``: chunk k holds k in every sample, the value topic k; then wait
    until the recorder acknowledged every one (``acked``: whether each publisher's wait succeeded)."""
    start, k = time.monotonic(), 0
    while not stop.is_set():
        chunk = Float32MultiArray()
        chunk.data = np.full(1024, k, np.float32).tobytes()
        vibration.publish(chunk)
        value.publish(Float64(data=float(k)))
        k += 1
        sent[0] = k
        time.sleep(max(0.0, start + k / rate - time.monotonic()))
    acked[:] = [publisher.wait_for_all_acked(Duration(seconds=30)) for publisher in (vibration, value)]


def missing_ranges(received: list[int], sent: int) -> list[tuple[int, int]]:
    """The sequence numbers in 0..sent-1 not in ``received``, as inclusive ranges ``(first, last)``."""
    have = set(received)
    ranges: list[tuple[int, int]] = []
    for k in range(sent):
        if k in have:
            continue
        if ranges and ranges[-1][1] == k - 1:
            ranges[-1] = (ranges[-1][0], k)
        else:
            ranges.append((k, k))
    return ranges


def _describe(ranges: list[tuple[int, int]], rate: float, shown: int = 20) -> str:
    """``first-last (t0-t1 s)`` for the first ``shown`` missing ranges, t from the first chunk published at
    ``rate``; then how many ranges and numbers there are in all."""
    if not ranges:
        return "none"
    text = ", ".join(f"{a}-{b} ({a / rate:.2f}-{b / rate:.2f} s)" if a != b else f"{a} ({a / rate:.2f} s)"
                     for a, b in ranges[:shown])
    total = sum(b - a + 1 for a, b in ranges)
    more = f", ... ({len(ranges) - shown} more ranges)" if len(ranges) > shown else ""
    return f"{text}{more}; {total} in {len(ranges)} ranges, last {ranges[-1][1]} ({ranges[-1][1] / rate:.2f} s)"


def _chunk_line(bag: Path) -> str:
    """How many MCAP chunks and files the bag has and its size: the writer keeps one chunk index per chunk of the
    file it writes until it closes that file."""
    chunks, size, files = 0, 0, BagReader(bag).files
    for path in files:
        with open(path, "rb") as stream:
            summary = make_reader(stream).get_summary()
        chunks += len(summary.chunk_indexes) if summary is not None else 0
        size += path.stat().st_size
    return f"{chunks} MCAP chunks in {len(files)} file(s), {size / 1e6:.1f} MB"


def rss_slope(log: ResourceLog, name: str) -> float:
    """Least-squares slope of ``name``'s RSS after the warm-up [MB per hour] (nan with fewer than 2 samples)."""
    warm = [(t, rss) for t, rss in zip(log.times, log.rss[name], strict=True) if t >= log.warm_up]
    if len(warm) < 2:
        return float("nan")
    times, values = np.array(warm).T
    return float(np.polyfit(times, values, 1)[0]) * 3600.0


def check(bag: Path, sent: int, rate: float) -> bool:
    """Every chunk 0..sent-1 on both topics, in order, each the right content; the missing ones by number."""
    reader = BagReader(bag)
    chunks = [cdr.decode_float32_multi_array(m.data).data for m in reader.messages(topics=TOPICS[0],
                                                                                     deserialize=False)]
    values = [cdr.decode_float64(m.data) for m in reader.messages(topics=TOPICS[1], deserialize=False)]
    chunk_numbers = [int(c[0]) for c in chunks]
    value_numbers = [int(v) for v in values]
    intact = all(float(c[0]) == float(c[-1]) == k for k, c in zip(chunk_numbers, chunks, strict=True))
    ok = (chunk_numbers == list(range(sent)) and value_numbers == list(range(sent)) and intact)
    print(f"published {sent} chunks + {sent} values; recorded {len(chunks)} + {len(values)}: "
          f"{'nothing lost' if ok else 'LOST or wrong'}; {_chunk_line(bag)}")
    if not ok:
        for topic, numbers in ((TOPICS[0], chunk_numbers), (TOPICS[1], value_numbers)):
            print(f"  {topic}: missing {_describe(missing_ranges(numbers, sent), rate)}; "
                  f"{'in order' if numbers == sorted(numbers) else 'OUT OF ORDER'}; "
                  f"{len(numbers) - len(set(numbers))} duplicates")
        if not intact:
            print("  some chunk's samples do not all hold its number")
    return ok


def _log_text(log) -> str:
    """What a process wrote to its log file so far."""
    log.seek(0)
    return log.read()


def main() -> int:
    parser = soak_arguments(__doc__.splitlines()[0])
    parser.add_argument("--rate", type=float, default=200.0, help="chunks per second (4x a 51.2 kHz sensor)")
    parser.add_argument("--max-bag-duration", type=float, default=0.0, metavar="SECONDS",
                        help="split the bag every SECONDS of log time (record -d; default 0: no split)")
    parser.add_argument("--max-bag-size", type=int, default=0, metavar="BYTES",
                        help="split the bag at BYTES per file (record -b; default 0: no split)")
    args = parser.parse_args()
    split = [*(["--max-bag-duration", f"{args.max_bag_duration:g}"] if args.max_bag_duration else []),
             *(["--max-bag-size", str(args.max_bag_size)] if args.max_bag_size else [])]
    print(f"soak_recorder: {args.minutes:g} min at {args.rate:g} chunks/s, {' '.join(split) or 'no split'}; "
          f"{machine()}")
    # The recorder's log goes to a file: a pipe nobody reads would fill up and block it.
    with tempfile.TemporaryDirectory() as scratch, tempfile.TemporaryFile(mode="w+") as recorder_log:
        bag = Path(scratch) / "soak"
        recorder = subprocess.Popen([sys.executable, "-m", "frictiondamper_ros.cli.main", "record", "-o", str(bag),
                                     *TOPICS, *split], stdout=subprocess.DEVNULL, stderr=recorder_log, text=True)
        rclpy.init()
        node = rclpy.create_node("soak_source")
        stop, sent, acked = threading.Event(), [0], []
        try:
            publishers = (node.create_publisher(Float32MultiArray, TOPICS[0], QoSProfile(depth=1000)),
                          node.create_publisher(Float64, TOPICS[1], QoSProfile(depth=1000)))
            deadline = time.monotonic() + 30
            while not all(p.get_subscription_count() for p in publishers) and time.monotonic() < deadline:
                time.sleep(0.1)
            time.sleep(1.0)  # the recorder's subscriptions matched; let its readers finish matching ours
            source = threading.Thread(target=publish, args=(*publishers, args.rate, stop, sent, acked), daemon=True)
            log = ResourceLog({"recorder": recorder.pid}, warm_up=args.warm_up)
            source.start()
            log.header()
            alive = lambda: None if recorder.poll() is None else f"the recorder exited: {_log_text(recorder_log)}"  # noqa: E731
            running = sample_until(log, args.minutes, args.interval, alive, lambda: f"published {sent[0]}")
            stop.set()
            source.join(timeout=60)
            if not running:
                return 1
            # A sample acknowledged is in the recorder's reader history; SIGINT then drains what is left there.
            print(f"publishers: every sample acknowledged before SIGINT: {acked == [True, True]} ({acked})")
            recorder.send_signal(signal.SIGINT)
            recorder.communicate(timeout=60)
            flat = log.summary()
            print(f"recorder: RSS slope after warm-up {rss_slope(log, 'recorder'):+.2f} MB/h")
            return 0 if check(bag, sent[0], args.rate) and flat else 1
        finally:
            stop.set()
            if recorder.poll() is None:
                recorder.kill()
            node.destroy_node()
            rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
