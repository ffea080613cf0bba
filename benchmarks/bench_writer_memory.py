"""Memory a long recording costs the bag writer: the soak's stream written offline through ``BagWriter``.

``frictiondamper record`` writes every message into a :class:`~frictiondamper_ros.bag.writer.BagWriter`; what the
writer keeps until :meth:`close` is what a long recording's RSS grows by. This writes ``--minutes`` of the recorder
soak's stream (``--rate`` 4 kB vibration chunks plus as many Float64 values per second, log times advancing as in
real time, chunks ended every ``chunk_duration`` of log time as the recorder ends them) as fast as it goes, no DDS,
and prints after a minute's warm-up and every ``--every`` minutes of recording: the process's RSS, the Python heap
that tracemalloc traces (with ``--trace``; it slows the run), and the growth per chunk and per message since the
warm-up. Growth per chunk and not per message is the summary's chunk indexes (one per chunk, kept by the mcap
library for the footer); compare two ``--rate`` values: the chunks per minute stay, the messages double. With
``--max-bag-duration`` the writer splits the bag (``record -d``): the closed files' indexes are freed.

Run: ``.venv/bin/python benchmarks/bench_writer_memory.py [--minutes 60] [--rate 100] [--trace]
[--max-bag-duration 60]``.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import tracemalloc
from pathlib import Path

import numpy as np
from soak_common import rss_mb

from frictiondamper_ros.bag import cdr
from frictiondamper_ros.bag.writer import DEFAULT_RECORD_CHUNK_DURATION, BagWriter

START_NS = 1_700_000_000_000_000_000
WARM_UP_S = 60.0  # [s of recording], as the soak's warm-up


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=60.0, help="recording length [min of log time]")
    parser.add_argument("--rate", type=float, default=100.0, help="vibration chunks (and values) per second")
    parser.add_argument("--every", type=float, default=10.0, help="minutes of recording between samples")
    parser.add_argument("--trace", action="store_true", help="also trace the Python heap (slower)")
    parser.add_argument("--max-bag-duration", type=float, default=0.0, metavar="SECONDS",
                        help="split the bag every SECONDS of log time (default 0: one file)")
    args = parser.parse_args()
    if args.trace:
        tracemalloc.start()
    period_ns = round(1e9 / args.rate)
    chunk_ns = round(DEFAULT_RECORD_CHUNK_DURATION * 1e9)
    total = round(args.minutes * 60 * args.rate)
    every = max(round(args.every * 60 * args.rate), 1)
    warm = round(WARM_UP_S * args.rate)  # growth is counted from here: buffers and the first chunks are warm-up
    print(f"bench_writer_memory: {args.minutes:g} min at {args.rate:g} chunks/s, chunk_duration "
          f"{DEFAULT_RECORD_CHUNK_DURATION:g} s, split every {args.max_bag_duration:g} s (0: none)")
    print(f"{'recorded':>9}  {'messages':>9}  {'chunks':>7}  {'RSS':>8}  {'traced':>8}  per chunk  per message")
    with tempfile.TemporaryDirectory() as scratch:
        writer = BagWriter(Path(scratch) / "bag", chunk_duration_ns=chunk_ns,
                           max_bagfile_duration_ns=round(args.max_bag_duration * 1e9))
        writer.add_topic("/soak/vibration", "std_msgs/msg/Float32MultiArray")
        writer.add_topic("/soak/value", "std_msgs/msg/Float64")
        chunks, first = 0, (0, 0, rss_mb(os.getpid()), 0.0)
        for k in range(total + 1):
            if k % every == 0 or k == warm:
                rss = rss_mb(os.getpid())
                traced = tracemalloc.get_traced_memory()[0] / 1e6 if args.trace else float("nan")
                if k == warm:
                    first = (k, chunks, rss, traced)
                grown = (rss - first[2]) * 1e6
                per_chunk = grown / (chunks - first[1]) if chunks > first[1] else float("nan")
                per_message = grown / (2 * (k - first[0])) if k > first[0] else float("nan")
                print(f"{k / args.rate / 60:7.1f} min  {2 * k:9d}  {chunks:7d}  {rss:5.1f} MB  {traced:5.2f} MB  "
                      f"{per_chunk:7.0f} B  {per_message:9.1f} B", flush=True)
            if k == total:
                break
            time_ns = START_NS + k * period_ns
            writer.write("/soak/vibration", cdr.float32_multi_array(np.full(1024, k, np.float32), "samples"),
                         time_ns)
            writer.write("/soak/value", cdr.float64(float(k)), time_ns)
            # The recorder's timer ends a chunk whose first message is chunk_duration old (BagWriter.end_chunk).
            writer.end_chunk(older_than_ns=time_ns - chunk_ns)
            chunks = writer.chunk_count
        writer.close()


if __name__ == "__main__":
    main()
