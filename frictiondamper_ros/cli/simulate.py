"""``frictiondamper simulate SCENARIO.yaml -o BAG [--seed N]``: write a synthetic squeal recording.

The samples are streamed into the bag block by block (:func:`frictiondamper_ros.scenario.simulate`): memory stays
bounded (~100 MB) whatever the duration; the bag takes its name once complete. Exit 2 for a bad scenario or seed,
1 when the bag cannot be written.
"""

from __future__ import annotations

import argparse
import sys

from frictiondamper_ros.errors import FrictionDamperError, InputError


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "simulate",
        help="synthesize a squeal recording (rosbag2 MCAP bag with ground truth) from a scenario",
        description="Synthesize wheel axial acceleration chunks on /vibration and ground-truth topics "
        "(/truth/...) from a scenario YAML file into a bag directory. The same scenario and seed give the "
        "same bytes.",
    )
    parser.add_argument("scenario", metavar="SCENARIO.yaml", help="scenario file")
    parser.add_argument("-o", "--output", required=True, metavar="BAG", help="bag directory to write")
    parser.add_argument("--seed", type=int, default=None, help="random seed (default: the scenario's)")
    parser.add_argument("--overwrite", action="store_true",
                        help="replace the bag files in BAG (other files, e.g. scenario.yaml, are kept)")
    parser.set_defaults(func=run)


#: From this duration [s] on, simulate says up front how much it is about to write.
LONG_SCENARIO = 600.0


def run(args: argparse.Namespace) -> int:
    from frictiondamper_ros.scenario import load_scenario, simulate

    if args.seed is not None and args.seed < 0:
        raise InputError(f"--seed must be >= 0, got {args.seed}")
    try:
        scenario = load_scenario(args.scenario)
    except FrictionDamperError:
        raise
    except ValueError as error:
        raise InputError(str(error)) from None
    if scenario.duration >= LONG_SCENARIO:
        samples = scenario.duration * scenario.sample_rate
        print(f"frictiondamper simulate: {scenario.duration:.0f} s of {scenario.sample_rate:g} Hz samples "
              f"({samples / 1e6:.1f} M, ~{samples * 4 / 1e9:.2f} GB of float32 before compression) streamed to "
              f"{args.output} in blocks (bounded memory)", file=sys.stderr)
    try:
        summary = simulate(scenario, args.output, args.seed, overwrite=args.overwrite)
    except OSError as error:  # -o cannot be made: bad input (one that exists is an InputError already)
        raise InputError(f"cannot write {args.output}: {error.strerror or error}") from None
    print(f"{summary.path}: {summary.duration_s:.3f} s, {summary.chunks_written} chunks "
          f"({summary.chunks_dropped} dropped), {summary.message_count} messages, "
          f"{summary.size_bytes / 1e6:.2f} MB")
    return 0
