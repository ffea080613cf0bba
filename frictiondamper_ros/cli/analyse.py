"""``frictiondamper analyse PATH... [-o OUT]``: recordings through the monitor pipeline offline, no DDS.

Each recording goes through :func:`frictiondamper_ros.analysis.analyse_recording`: the very pipeline the node runs,
as fast as it goes. PATHs are bag directories, ``.mcap`` files, folders searched recursively for both, and globs.

- One recording (or several without ``-o``): in this process, as before; ``-o`` keeps the node's outputs as a bag,
  ``--csv`` one row per window, ``--json`` the summary.
- Several recordings with ``-o OUT`` (or any of ``--workers``, ``--scheduler``, ``--bags``, ``--force``): fleet
  analysis on Dask (:mod:`frictiondamper_ros.analysis.fleet`, the ``fleet`` extra), one task per recording, results
  as a Parquet dataset in OUT (:mod:`frictiondamper_ros.analysis.results`); exit status 1 if any recording failed.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

#: What to install for fleet analysis.
FLEET_EXTRA = "pip install 'frictiondamper_ros[fleet]' (dask[distributed], pyarrow, tqdm)"


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "analyse",
        help="run recordings through the monitor pipeline offline (no DDS), one or a fleet of them on Dask",
        description="Feed each recording's vibration chunks to the squeal monitor's pipeline, as fast as it goes, "
        "and summarise the squeal intervals it finds (times from the start of the recording). PATHs are bag "
        "directories, .mcap files, folders (searched recursively) and globs. With one recording (or without -o) "
        "the analysis runs in this process and -o names the output bag. With several recordings and -o OUT, they "
        "run in parallel on a Dask cluster (the fleet extra) and OUT becomes a Parquet dataset: "
        "OUT/recordings.parquet (one row per recording) and OUT/windows/*.parquet (one row per window); "
        "recordings already analysed with the same data and configuration are skipped. "
        "`frictiondamper report` charts an output bag or a fleet dataset.",
    )
    parser.add_argument("bags", nargs="+", metavar="PATH",
                        help="recording(s): bag directory, .mcap file, folder to search, or glob")
    parser.add_argument("-o", "--output", metavar="OUT",
                        help="one recording: bag directory for the node's outputs; several: the results directory")
    parser.add_argument("--csv", metavar="CSV", help="also write the per-window summary there (one recording only)")
    parser.add_argument("--json", action="store_true", help="print the summaries as JSON (a list, one per recording)")
    parser.add_argument("--config", metavar="YAML",
                        help="ROS 2 parameter file for squeal_monitor (default: the parameters the recording "
                        "carries in its metadata, else the node's defaults; a recording's parameter changes apply "
                        "on top)")
    parser.add_argument("--topic", default=None, metavar="TOPIC", help="vibration topic (default: the node's)")
    parser.add_argument("--overwrite", action="store_true", help="replace an existing output bag")
    parser.add_argument("--recover", action="store_true",
                        help="analyse the intact part of a damaged recording (its summary and output bag are "
                        "marked partial); without it a damaged recording is an error")
    parser.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors (no progress bar)")
    fleet = parser.add_argument_group("fleet analysis (several recordings with -o OUT; the fleet extra)")
    fleet.add_argument("--workers", type=int, metavar="N",
                       help="worker processes of the local Dask cluster (default: one per available CPU)")
    fleet.add_argument("--scheduler", metavar="ADDRESS",
                       help="use this running Dask scheduler (tcp://HOST:8786) instead of a local cluster; its "
                       "workers need this package and the same paths to the recordings and OUT")
    fleet.add_argument("--bags", dest="write_bags", action="store_true",
                       help="also write each recording's output bag in OUT/bags")
    fleet.add_argument("--force", action="store_true", help="redo recordings already analysed")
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


def _fleet_requested(args: argparse.Namespace) -> bool:
    return bool(args.workers is not None or args.scheduler or args.write_bags or args.force)


def run(args: argparse.Namespace) -> int:
    from frictiondamper_ros.analysis.archive import find_recordings
    from frictiondamper_ros.monitor import MonitorConfig, load_parameter_file

    if args.workers is not None and args.workers < 1:
        return _usage(f"--workers must be at least 1, got {args.workers}")
    if args.workers is not None and args.scheduler:
        return _usage("--workers and --scheduler exclude each other (the scheduler's cluster has its workers)")
    if _fleet_requested(args) and not args.output:
        return _usage("fleet analysis (--workers, --scheduler, --bags, --force) needs -o OUT")
    try:
        # Without --config, each recording's own monitor parameters (its custom_data), else the defaults.
        config = MonitorConfig.from_parameters(load_parameter_file(args.config)) if args.config else None
    except ValueError as error:
        return _usage(str(error))
    try:  # never the output's own bags, when OUT lies in a searched folder
        recordings = find_recordings(args.bags, exclude=args.output)
    except FileNotFoundError as error:
        print(f"frictiondamper analyse: {error}", file=sys.stderr)
        return 1
    if not recordings:
        print(f"frictiondamper analyse: no recording (bag directory or .mcap file) in {' '.join(args.bags)}",
              file=sys.stderr)
        return 1
    if args.output and (_fleet_requested(args) or len(recordings) > 1):
        return _run_fleet(args, recordings, config)
    if args.csv and len(recordings) > 1:
        return _usage("--csv takes one recording")
    return _run_in_process(args, [Path(recording.name) for recording in recordings], config)


def _usage(message: str) -> int:
    print(f"frictiondamper analyse: {message}", file=sys.stderr)
    return 2


def _run_in_process(args: argparse.Namespace, bags: list[Path], config: Any) -> int:
    from frictiondamper_ros.analysis import NoVibrationTopicError, analyse_recording
    from frictiondamper_ros.bag.reader import BagError
    from frictiondamper_ros.bag.writer import BagWriterError
    from frictiondamper_ros.cli._messages import error_text
    from frictiondamper_ros.monitor.topics import VIBRATION_TOPIC

    results = []
    for bag in bags:
        try:
            analysis = analyse_recording(bag, config, output=args.output, csv_path=args.csv,
                                         topic=args.topic or VIBRATION_TOPIC, recover=args.recover,
                                         overwrite=args.overwrite)
        except (BagError, BagWriterError) as error:  # a damaged recording: 1; no vibration topic, -o refused: 2
            print(f"frictiondamper analyse: {error_text(error)}", file=sys.stderr)
            return 2 if isinstance(error, (NoVibrationTopicError, BagWriterError)) else 1
        except OSError as error:  # an output (-o, --csv) that cannot be created: bad input, as for demo and record
            print(f"frictiondamper analyse: cannot write {error.filename}: {error.strerror}", file=sys.stderr)
            return 2
        results.append(analysis)
        if not args.quiet and not args.json:
            if len(bags) > 1:
                print(f"{bag}:")
            for event in analysis.events:  # what the node logged once at INFO (squeal detected, suppressed ...)
                if not event.repeats:
                    origin = analysis.start_time_ns or 0
                    print(f"[INFO] {(event.stamp_ns - origin) / 1e9:7.3f} s: {event.message}", file=sys.stderr)
            print(analysis.format())  # bag-relative times, after a PARTIAL line for a damaged recording
    if args.json and not args.quiet:
        print(json.dumps([summary_dict(analysis) for analysis in results], allow_nan=False))
    return 0


def _run_fleet(args: argparse.Namespace, recordings: list, config: Any) -> int:
    if args.csv or args.json:
        return _usage("--csv and --json take one recording; a fleet's results are OUT/recordings.parquet")
    try:
        from tqdm import tqdm

        from frictiondamper_ros.analysis.fleet import (
            FleetSettings,
            WorkerMismatchError,
            analyse_fleet,
            close_client,
            dashboard_link,
            start_client,
        )
    except ImportError as error:
        return _usage(f"fleet analysis needs the fleet extra ({error.name} is missing): {FLEET_EXTRA}")
    from frictiondamper_ros.monitor.topics import VIBRATION_TOPIC

    output = Path(args.output).resolve()
    if output.is_file() or (output / "metadata.yaml").is_file():
        return _usage(f"{args.output} is a file or a bag, not a results directory")
    try:  # before a cluster starts for nothing
        output.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        return _usage(f"cannot create the results directory {args.output}: {error.strerror}")
    settings = FleetSettings(output, config, topic=args.topic or VIBRATION_TOPIC, recover=args.recover,
                             bags=args.write_bags, force=args.force)
    try:
        client = start_client(workers=args.workers, scheduler=args.scheduler)
    except (OSError, WorkerMismatchError) as error:  # no scheduler there, no port to listen on, other versions
        print(f"frictiondamper analyse: cannot use the Dask cluster: {error}", file=sys.stderr)
        return 1
    try:
        if not args.quiet:
            workers, dashboard = len(client.scheduler_info().get("workers", {})), dashboard_link(client)
            print(f"dask: {workers} worker(s) at {client.scheduler.address}"
                  + (f", dashboard {dashboard}" if dashboard else ""), file=sys.stderr)
        with tqdm(total=len(recordings), unit="rec", desc="analyse", disable=args.quiet, file=sys.stderr,
                  dynamic_ncols=True) as bar:
            def on_progress(progress: Any, row: dict) -> None:
                bar.set_postfix_str(f"failed {progress.failed}, skipped {progress.skipped}, "
                                    f"{progress.throughput:.1f} rec-s/s", refresh=False)
                bar.update(1)

            run = analyse_fleet(recordings, settings, client, on_progress=on_progress)
    finally:
        close_client(client)
    progress = run.progress
    failed = [row for row in run.rows if row["status"] == "failed"]
    for row in failed:
        print(f"frictiondamper analyse: {row['recording']}: {row['error']}", file=sys.stderr)
    if not args.quiet:
        print(f"{progress.total} recordings: {progress.analysed} analysed, {progress.skipped} skipped, "
              f"{progress.failed} failed; {progress.recording_seconds:.1f} recording-s in {run.wall_s:.1f} s "
              f"({progress.recording_seconds / run.wall_s if run.wall_s else 0.0:.1f} rec-s/s); "
              f"summary {run.summary_path}")
    return 1 if failed else 0
