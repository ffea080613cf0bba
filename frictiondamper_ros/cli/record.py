"""``frictiondamper record -o BAG TOPIC... [--all]``: record topics into a rosbag2 MCAP bag.

Stops cleanly (complete, indexed file and metadata.yaml) on SIGINT, SIGTERM or after ``--duration``. With
``--max-bag-size`` or ``--max-bag-duration`` the bag is split into several files as ``ros2 bag record -b`` / ``-d``
split it (:mod:`frictiondamper_ros.ros.recorder`). The bag's
metadata carries the parameters of the squeal monitor on the graph, and their changes while recording, so that
``frictiondamper analyse`` replays the recording with them (:mod:`frictiondamper_ros.ros.monitor_parameters`; none
or several monitors: one line says so, and the bag carries none).
"""

from __future__ import annotations

import argparse
import sys

from frictiondamper_ros.bag.storage_format import DEFAULT_CHUNK_SIZE, DEFAULT_RECORD_CHUNK_DURATION
from frictiondamper_ros.errors import InputError
from frictiondamper_ros.ros.environment import require_ros


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "record",
        help="record ROS 2 topics into a rosbag2 MCAP bag",
        description="Record topics into a bag directory (rosbag2 MCAP). Topics are subscribed when they appear "
        "on the graph; Ctrl-C (SIGINT) or SIGTERM ends the recording with a complete, indexed file. The bag's "
        "metadata carries the running squeal_monitor's parameters and their changes (analyse uses them).",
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
    parser.add_argument("-b", "--max-bag-size", type=int, default=0, metavar="BYTES",
                        help="split the bag: a new file once the file holds BYTES (at least 1024; it may exceed "
                        "them by one chunk). Default 0: one file, no split by size")
    parser.add_argument("-d", "--max-bag-duration", type=float, default=0.0, metavar="SECONDS",
                        help="split the bag: a new file when a message is more than SECONDS of log time after the "
                        "file's first. Default 0: no split by duration. With both, whichever is reached first")
    parser.add_argument("-q", "--quiet", action="store_true", help="only warnings and errors on stderr")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    require_ros()
    if not args.topics and not args.all_topics:
        raise InputError("give at least one TOPIC or --all")
    if args.duration is not None and not args.duration > 0:
        raise InputError(f"--duration must be > 0 s, got {args.duration}")
    if args.chunk_size < 1:
        raise InputError(f"--chunk-size must be >= 1, got {args.chunk_size}")
    if not args.chunk_duration > 0:
        raise InputError(f"--chunk-duration must be > 0 s, got {args.chunk_duration}")
    from frictiondamper_ros.bag.writer import check_split_limits

    check_split_limits(args.max_bag_size, args.max_bag_duration, size_name="--max-bag-size",
                       duration_name="--max-bag-duration", duration_unit="s")
    from frictiondamper_ros.cli._logging import configure_logging
    from frictiondamper_ros.ros.executable import ros_node
    from frictiondamper_ros.ros.monitor_parameters import MonitorParameterProbe
    from frictiondamper_ros.ros.recorder import Recorder, record_until_stopped

    configure_logging(args.quiet)
    with ros_node("frictiondamper_record", on_stop=lambda: None) as (node, stop):
        try:
            recorder = Recorder(node, args.output, args.topics, all_topics=args.all_topics,
                                overwrite=args.overwrite, chunk_size=args.chunk_size,
                                chunk_duration=args.chunk_duration, max_bag_size=args.max_bag_size,
                                max_bag_duration=args.max_bag_duration)
        except OSError as error:  # -o that cannot be created: bad input (a TOPIC or -o refused is an InputError)
            raise InputError(f"cannot write {args.output}: {error.strerror or error}") from None
        probe = MonitorParameterProbe(node)
        recorder.writer.before_split = lambda: probe.add_known(recorder.writer)  # each file carries them
        summary = record_until_stopped(recorder, stop, args.duration, lambda: probe.finish(recorder.writer))
    if not args.quiet:
        counts = ", ".join(f"{topic} {count}" for topic, count in summary.per_topic.items()) or "no topics"
        files = f"{len(summary.files)} files, " if len(summary.files) > 1 else ""
        print(f"recorded {summary.message_count} messages into {summary.path} ({files}{counts})", file=sys.stderr)
    for name in summary.never_seen:
        print(f"frictiondamper record: topic {name} never appeared", file=sys.stderr)
    return 0
