"""``frictiondamper record -o BAG TOPIC... [--all]``: record topics into a rosbag2 MCAP bag.

Stops cleanly (complete, indexed file and metadata.yaml) on SIGINT, SIGTERM or after ``--duration``.
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

from frictiondamper_ros.bag.storage_format import DEFAULT_CHUNK_SIZE, DEFAULT_RECORD_CHUNK_DURATION
from frictiondamper_ros.ros.environment import require_ros


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "record",
        help="record ROS 2 topics into a rosbag2 MCAP bag",
        description="Record topics into a bag directory (rosbag2 MCAP). Topics are subscribed when they appear "
        "on the graph; Ctrl-C (SIGINT) or SIGTERM ends the recording with a complete, indexed file.",
    )
    parser.add_argument("topics", nargs="*", metavar="TOPIC", help="topics to record")
    parser.add_argument("-o", "--output", required=True, metavar="BAG", help="bag directory to create")
    parser.add_argument("-a", "--all", dest="all_topics", action="store_true",
                        help="record every topic that appears")
    parser.add_argument("--overwrite", action="store_true", help="replace an existing bag in BAG")
    parser.add_argument("--duration", type=float, metavar="SECONDS", help="stop after SECONDS of recording")
    parser.add_argument("--chunk-size", type=int, default=DEFAULT_CHUNK_SIZE, metavar="BYTES",
                        help=f"MCAP chunk size (default {DEFAULT_CHUNK_SIZE}); a killed recorder loses at most "
                        "the chunk being filled")
    parser.add_argument("--chunk-duration", type=float, default=DEFAULT_RECORD_CHUNK_DURATION, metavar="SECONDS",
                        help=f"a chunk also ends after SECONDS of log time (default {DEFAULT_RECORD_CHUNK_DURATION:g}"
                        "): a killed (SIGKILL) recorder loses at most the messages of the last 1.25 x SECONDS")
    parser.add_argument("-q", "--quiet", action="store_true", help="only warnings and errors on stderr")
    parser.set_defaults(func=run)


def _drain(executor: Any, recorder: Any, quiet_period: float = 0.2, limit: float = 2.0) -> None:
    """Take what DDS already delivered: spin until no message arrived for ``quiet_period`` s (at most ``limit``)."""
    end = time.monotonic() + limit
    count, still_since = recorder.message_count, time.monotonic()
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.02)
        now = time.monotonic()
        if recorder.message_count != count:
            count, still_since = recorder.message_count, now
        elif now - still_since > quiet_period:
            return


def run(args: argparse.Namespace) -> int:
    require_ros()
    if not args.topics and not args.all_topics:
        print("frictiondamper record: give at least one TOPIC or --all", file=sys.stderr)
        return 2
    if args.duration is not None and not args.duration > 0:
        print(f"frictiondamper record: --duration must be > 0 s, got {args.duration}", file=sys.stderr)
        return 2
    if args.chunk_size < 1:
        print(f"frictiondamper record: --chunk-size must be >= 1, got {args.chunk_size}", file=sys.stderr)
        return 2
    if not args.chunk_duration > 0:
        print(f"frictiondamper record: --chunk-duration must be > 0 s, got {args.chunk_duration}", file=sys.stderr)
        return 2
    from rclpy.executors import SingleThreadedExecutor

    from frictiondamper_ros.bag.writer import BagWriterError
    from frictiondamper_ros.cli._logging import configure_logging
    from frictiondamper_ros.cli._messages import error_text
    from frictiondamper_ros.ros.executable import ros_node
    from frictiondamper_ros.ros.recorder import Recorder

    configure_logging(args.quiet)
    with ros_node("frictiondamper_record", on_stop=lambda: None) as (node, stop):
        try:
            recorder = Recorder(node, args.output, args.topics, all_topics=args.all_topics,
                                overwrite=args.overwrite, chunk_size=args.chunk_size,
                                chunk_duration=args.chunk_duration)
        except (BagWriterError, ValueError, OSError) as error:  # -o or a TOPIC that cannot be used: bad input
            print(f"frictiondamper record: {error_text(error)}", file=sys.stderr)
            return 2
        executor = SingleThreadedExecutor(context=node.context)
        executor.add_node(node)
        deadline = None if args.duration is None else time.monotonic() + args.duration
        try:
            while not stop.is_set() and (deadline is None or time.monotonic() < deadline):
                executor.spin_once(timeout_sec=0.05)
        finally:
            _drain(executor, recorder)
            summary = recorder.close()
            executor.shutdown(timeout_sec=0)
    if not args.quiet:
        counts = ", ".join(f"{topic} {count}" for topic, count in summary.per_topic.items()) or "no topics"
        print(f"recorded {summary.message_count} messages into {summary.path} ({counts})", file=sys.stderr)
    for name in summary.never_seen:
        print(f"frictiondamper record: topic {name} never appeared", file=sys.stderr)
    return 0
