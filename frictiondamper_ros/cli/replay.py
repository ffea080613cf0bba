"""``frictiondamper replay BAG``: play a bag over DDS like ``ros2 bag play``, or offline through the pipeline.

``--offline`` feeds the bag to the monitoring pipeline directly (as fast as it goes) through
``frictiondamper_ros.replay.replay_offline(bag_path, output_path, config)``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "replay",
        help="play a bag over DDS at its recorded pace (or --offline through the pipeline)",
        description="Publish each message of BAG at its recorded time (like `ros2 bag play`), with the QoS the "
        "original publishers offered. With --offline, run the bag through the monitoring pipeline instead.",
    )
    parser.add_argument("bag", metavar="BAG", help="bag directory or .mcap file")
    parser.add_argument("-r", "--rate", type=float, default=1.0, help="playback speed factor (default 1)")
    parser.add_argument("-l", "--loop", action="store_true", help="start over at the end, until interrupted")
    parser.add_argument("--start-offset", type=float, default=0.0, metavar="SECONDS",
                        help="skip the first SECONDS of the bag")
    parser.add_argument("--topics", nargs="+", metavar="TOPIC", help="only these topics")
    parser.add_argument("--delay", type=float, default=0.0, metavar="SECONDS",
                        help="wait SECONDS after creating the publishers (DDS discovery) before playing")
    parser.add_argument("--wait-for-subscribers", type=float, default=None, metavar="SECONDS",
                        help="before playing, wait up to SECONDS until every played topic has a subscriber "
                        "(then play anyway)")
    parser.add_argument("--recover", action="store_true",
                        help="play the intact part of a truncated or corrupted bag")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress line, only warnings and errors")
    offline = parser.add_argument_group("offline replay")
    offline.add_argument("--offline", action="store_true",
                         help="feed the monitoring pipeline directly, as fast as possible, instead of DDS")
    offline.add_argument("-o", "--output", metavar="BAG", help="(--offline) bag directory for the outputs")
    offline.add_argument("--config", metavar="YAML",
                         help="(--offline) ROS 2 parameter file for squeal_monitor (default: its defaults)")
    offline.add_argument("--csv", metavar="CSV", help="(--offline) also write the per-window summary there")
    offline.add_argument("--overwrite", action="store_true", help="(--offline) replace an existing output bag")
    offline.add_argument("--single-process", action="store_true",
                         help="(--offline) analyse in this process only (default: a second process helps when "
                              "more than one CPU is available; the outputs are the same)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.offline:
        return _run_offline(args)
    for name, value, low in (("--rate", args.rate, 0.0), ("--start-offset", args.start_offset, None),
                             ("--delay", args.delay, None)):
        if (low is not None and not value > low) or (low is None and not value >= 0):
            bound = "> 0" if low is not None else ">= 0"
            print(f"frictiondamper replay: {name} must be {bound}, got {value}", file=sys.stderr)
            return 2
    from frictiondamper_ros.bag.player import BagPlayer, PlaybackProgress
    from frictiondamper_ros.bag.reader import BagError, BagReader
    from frictiondamper_ros.cli._ros import configure_logging, ros_node

    configure_logging(args.quiet)
    try:
        reader = BagReader(args.bag, recover=args.recover)
    except BagError as error:
        print(f"frictiondamper replay: {error}", file=sys.stderr)
        return 1
    show_progress = not args.quiet and sys.stderr.isatty()

    def progress(state: PlaybackProgress) -> None:
        sys.stderr.write(f"\r[RUNNING]  Bag Time {state.bag_time_ns / 1e9:.6f}  "
                         f"Duration {state.elapsed_s:.6f}/{state.duration_s:.6f}" +
                         (f"  Loop {state.loop + 1}" if args.loop else "") + "  ")
        sys.stderr.flush()

    player: BagPlayer | None = None

    def stop() -> None:
        if player is not None:
            player.stop()

    with ros_node("frictiondamper_replay", on_stop=stop) as (node, interrupted):
        try:
            player = BagPlayer(reader, node, rate=args.rate, loop=args.loop, start_offset=args.start_offset,
                               topics=args.topics)
        except ValueError as error:
            print(f"frictiondamper replay: {error}", file=sys.stderr)
            return 2
        if args.wait_for_subscribers is not None and not player.wait_for_subscribers(args.wait_for_subscribers):
            if interrupted.is_set():
                return 130
            lonely = [name for name, pub in player.publishers.items() if pub.get_subscription_count() == 0]
            print(f"frictiondamper replay: no subscriber on {', '.join(lonely)} after {args.wait_for_subscribers} s;"
                  " playing anyway", file=sys.stderr)
        if args.delay > 0 and interrupted.wait(args.delay):
            return 130
        try:
            result = player.play(progress if show_progress else None)
        except BagError as error:
            print(f"\nfrictiondamper replay: {error}", file=sys.stderr)
            return 1
    if show_progress:
        sys.stderr.write("\n")
    if not args.quiet:
        print(f"published {result.messages_published} messages"
              + (f" in {result.loops} loops" if args.loop else "")
              + (" (interrupted)" if result.interrupted else ""), file=sys.stderr)
    return 130 if result.interrupted and not args.loop else 0


def _run_offline(args: argparse.Namespace) -> int:
    try:
        from frictiondamper_ros.replay import replay_offline
    except ModuleNotFoundError as error:
        if error.name != "frictiondamper_ros.replay":
            raise
        print("frictiondamper replay: offline replay needs frictiondamper_ros.replay", file=sys.stderr)
        return 2
    from frictiondamper_ros.bag.reader import BagError
    from frictiondamper_ros.bag.writer import BagWriterError
    from frictiondamper_ros.monitor import MonitorConfig, load_parameter_file

    if args.output is None:
        print("frictiondamper replay: --offline needs -o/--output BAG for the outputs", file=sys.stderr)
        return 2
    try:
        config = MonitorConfig.from_parameters(load_parameter_file(args.config) if args.config else None)
    except ValueError as error:
        print(f"frictiondamper replay: {error}", file=sys.stderr)
        return 2
    try:
        summary = replay_offline(Path(args.bag), Path(args.output), config, csv_path=args.csv,
                                 recover=args.recover, overwrite=args.overwrite,
                                 parallel=False if args.single_process else None)
    except (BagError, BagWriterError) as error:
        print(f"frictiondamper replay: {error}", file=sys.stderr)
        return 1
    if not args.quiet:
        from frictiondamper_ros.bag.reader import BagReader

        print(summary.format(origin_ns=BagReader(args.bag, recover=args.recover).start_time_ns))  # bag-relative
    return 0
