"""``frictiondamper play BAG``: publish a bag over DDS at its recorded pace, like ``ros2 bag play``."""

from __future__ import annotations

import argparse
import sys

from frictiondamper_ros.errors import InputError
from frictiondamper_ros.ros.environment import require_ros


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "play",
        help="play a bag over DDS at its recorded pace, like `ros2 bag play`",
        description="Publish each message of BAG at its recorded time (like `ros2 bag play`), with the QoS the "
        "original publishers offered. DDS stays on loopback unless ROS_AUTOMATIC_DISCOVERY_RANGE says otherwise. "
        "To run a recording through the monitor without DDS, use `frictiondamper analyse`.",
    )
    parser.add_argument("bag", metavar="BAG", help="bag directory or .mcap file")
    parser.add_argument("-r", "--rate", type=float, default=1.0, help="playback speed factor (default 1)")
    parser.add_argument("-l", "--loop", action="store_true", help="start over at the end, until interrupted")
    parser.add_argument("--start-offset", type=float, default=0.0, metavar="SECONDS",
                        help="skip the first SECONDS of the bag")
    parser.add_argument("--topics", nargs="+", metavar="TOPIC", help="only these topics")
    parser.add_argument("--remap", nargs="+", metavar="OLD:=NEW", default=[],
                        help="publish topic OLD of the bag as NEW (as `ros2 bag play --remap`), e.g. "
                        "/vibration:=/bogie1/front_left/vibration for a namespaced monitor")
    parser.add_argument("-d", "--delay", type=float, default=0.0, metavar="SECONDS",
                        help="wait SECONDS after creating the publishers (DDS discovery) before playing")
    parser.add_argument("--wait-for-subscribers", type=float, default=None, metavar="SECONDS",
                        help="before playing, wait up to SECONDS until every played topic has a subscriber "
                        "(then play anyway)")
    parser.add_argument("--recover", action="store_true",
                        help="play the intact part of a truncated or corrupted bag")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress line, only warnings and errors")
    parser.set_defaults(func=run)


def remappings(arguments: list[str]) -> dict[str, str]:
    """``OLD:=NEW`` arguments as a mapping (InputError for one without ``:=`` or with an empty side)."""
    pairs = {}
    for argument in arguments:
        old, separator, new = argument.partition(":=")
        if not separator or not old or not new:
            raise InputError(f"--remap takes OLD:=NEW, got {argument!r}")
        pairs[old] = new
    return pairs


def published_text(result, *, loop: bool) -> str:
    """What a playback did, in words: "published 300 messages in 2 full loops and part of a third (interrupted)"."""
    text = f"published {result.messages_published} messages"
    if loop:
        passes = result.loops
        text += f" in {passes} full loop{'' if passes == 1 else 's'}" if passes else " in part of one loop"
        if passes and result.interrupted:
            text += " and part of the next"
    return text + (" (interrupted)" if result.interrupted else "")


def run(args: argparse.Namespace) -> int:
    require_ros()
    for name, value, low in (("--rate", args.rate, 0.0), ("--start-offset", args.start_offset, None),
                             ("--delay", args.delay, None)):
        if (low is not None and not value > low) or (low is None and not value >= 0):
            bound = "> 0" if low is not None else ">= 0"
            raise InputError(f"{name} must be {bound}, got {value}")
    remap = remappings(args.remap)
    from frictiondamper_ros.bag.reader import BagReader
    from frictiondamper_ros.cli._logging import configure_logging
    from frictiondamper_ros.ros.executable import ros_node
    from frictiondamper_ros.ros.player import BagPlayer, PlaybackProgress

    configure_logging(args.quiet)
    reader = BagReader(args.bag, recover=args.recover)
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

    with ros_node("frictiondamper_play", on_stop=stop) as (node, interrupted):
        player = BagPlayer(reader, node, rate=args.rate, loop=args.loop, start_offset=args.start_offset,
                           topics=args.topics, remap=remap)  # an InputError for a topic not in the bag
        if args.wait_for_subscribers is not None and not player.wait_for_subscribers(args.wait_for_subscribers):
            if interrupted.is_set():
                return 130
            lonely = [pub.topic_name for pub in player.publishers.values() if pub.get_subscription_count() == 0]
            print(f"frictiondamper play: no subscriber on {', '.join(lonely)} after {args.wait_for_subscribers} s;"
                  " playing anyway", file=sys.stderr)
        if args.delay > 0 and interrupted.wait(args.delay):
            return 130
        try:
            result = player.play(progress if show_progress else None)
        finally:
            if show_progress:  # the error, if any, on a line of its own
                sys.stderr.write("\n")
    if not args.quiet:
        print(published_text(result, loop=args.loop), file=sys.stderr)
    return 130 if result.interrupted and not args.loop else 0
