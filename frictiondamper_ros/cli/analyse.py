"""``frictiondamper analyse BAG...``: recordings through the monitor pipeline offline, one process each, no DDS.

Each recording goes through :func:`frictiondamper_ros.analysis.analyse_recording`: the very pipeline the node runs,
as fast as it goes. ``-o`` keeps the node's outputs as a bag, ``--csv`` one row per window, ``--json`` the summary.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "analyse",
        help="run recordings through the monitor pipeline offline (no DDS) and summarise what it finds",
        description="Feed each BAG's vibration chunks to the squeal monitor's pipeline in this process, as fast "
        "as it goes, and print the squeal intervals it finds (times from the start of the recording). The outputs "
        "are what the node would publish; `frictiondamper report` charts an output bag.",
    )
    parser.add_argument("bags", nargs="+", metavar="BAG", help="recording(s): bag directory or .mcap file")
    parser.add_argument("-o", "--output", metavar="OUT", help="bag directory for the node's outputs (one BAG only)")
    parser.add_argument("--csv", metavar="CSV", help="also write the per-window summary there (one BAG only)")
    parser.add_argument("--json", action="store_true", help="print the summaries as JSON (a list, one per BAG)")
    parser.add_argument("--config", metavar="YAML",
                        help="ROS 2 parameter file for squeal_monitor (default: its parameter defaults)")
    parser.add_argument("--topic", default=None, metavar="TOPIC", help="vibration topic (default: the node's)")
    parser.add_argument("--overwrite", action="store_true", help="replace an existing output bag")
    parser.add_argument("--recover", action="store_true",
                        help="analyse the intact part of a damaged recording (its summary and output bag are "
                        "marked partial); without it a damaged recording is an error")
    parser.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")
    parser.set_defaults(func=run)


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def summary_dict(analysis: Any) -> dict[str, Any]:
    """JSON-ready fields of a :class:`~frictiondamper_ros.analysis.RecordingAnalysis` (times in s from the start
    of the recording, SI units, null for a number that is not finite)."""
    summary = analysis.summary
    origin = analysis.start_time_ns or 0
    return {
        "bag": str(analysis.bag),
        "output": None if analysis.output is None else str(analysis.output),
        "windows": summary.windows,
        "quiet": summary.levels.get(0, 0),
        "squeal": summary.levels.get(1, 0),
        "rejected": summary.levels.get(2, 0),
        "partial": analysis.partial,
        "salvage": None if analysis.salvage is None else str(analysis.salvage),
        "dropped_chunks": summary.dropped_chunks,
        "gaps": summary.gaps,
        "intervals": [
            {
                "start": (interval.start_ns - origin) / 1e9,
                "end": (interval.end_ns - origin) / 1e9,
                "windows": interval.windows,
                "frequency": _finite(interval.frequency),
                "displacement_amplitude": _finite(interval.displacement_amplitude),
                "power": _finite(interval.power),
                "optimal_normal_force": _finite(interval.optimal_normal_force),
                "max_power": _finite(interval.max_power),
                "regime": interval.regime,
            }
            for interval in summary.intervals
        ],
    }


def run(args: argparse.Namespace) -> int:
    from frictiondamper_ros.analysis import NoVibrationTopicError, analyse_recording
    from frictiondamper_ros.bag.reader import BagError
    from frictiondamper_ros.bag.writer import BagWriterError
    from frictiondamper_ros.cli._messages import error_text
    from frictiondamper_ros.monitor import MonitorConfig, load_parameter_file
    from frictiondamper_ros.monitor.topics import VIBRATION_TOPIC

    if len(args.bags) > 1 and (args.output or args.csv):
        print("frictiondamper analyse: -o/--output and --csv take one BAG", file=sys.stderr)
        return 2
    try:
        config = MonitorConfig.from_parameters(load_parameter_file(args.config) if args.config else None)
    except ValueError as error:
        print(f"frictiondamper analyse: {error}", file=sys.stderr)
        return 2
    results = []
    for bag in args.bags:
        try:
            analysis = analyse_recording(Path(bag), config, output=args.output, csv_path=args.csv,
                                         topic=args.topic or VIBRATION_TOPIC, recover=args.recover,
                                         overwrite=args.overwrite)
        except (BagError, BagWriterError) as error:
            print(f"frictiondamper analyse: {error_text(error)}", file=sys.stderr)
            return 2 if isinstance(error, NoVibrationTopicError) else 1
        results.append(analysis)
        if not args.quiet and not args.json:
            if len(args.bags) > 1:
                print(f"{bag}:")
            print(analysis.format())  # bag-relative times, after a PARTIAL line for a damaged recording
    if args.json and not args.quiet:
        print(json.dumps([summary_dict(analysis) for analysis in results], allow_nan=False))
    return 0
