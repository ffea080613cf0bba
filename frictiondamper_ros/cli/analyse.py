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

from frictiondamper_ros.errors import FrictionDamperError, InputError, MissingDependencyError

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
    parser.add_argument("--overwrite", action="store_true",
                        help="replace an existing output bag or CSV, write into an existing directory")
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
        "unanalysable": summary.unanalysable,
        "verdict": summary.verdict(),
        "rejections": [{"count": r.count, "message": r.message} for r in summary.rejections],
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
                "modes": [
                    {"windows": mode.windows, "frequency": _finite(mode.frequency),
                     "displacement_amplitude": _finite(mode.displacement_amplitude), "power": _finite(mode.power),
                     "optimal_normal_force": _finite(mode.optimal_normal_force),
                     "max_power": _finite(mode.max_power), "regime": mode.regime}
                    for mode in interval.modes
                ],
            }
            for interval in summary.intervals
        ],
    }


def _fleet_requested(args: argparse.Namespace) -> bool:
    return bool(args.workers is not None or args.scheduler or args.write_bags or args.force)


def _check_options(args: argparse.Namespace) -> None:
    if args.workers is not None and args.workers < 1:
        raise InputError(f"--workers must be at least 1, got {args.workers}")
    if args.workers is not None and args.scheduler:
        raise InputError("--workers and --scheduler exclude each other (the scheduler's cluster has its workers)")
    if _fleet_requested(args) and not args.output:
        raise InputError("fleet analysis (--workers, --scheduler, --bags, --force) needs -o OUT")


def run(args: argparse.Namespace) -> int:
    from frictiondamper_ros.analysis.archive import find_recordings
    from frictiondamper_ros.monitor import MonitorConfig, load_parameter_file

    _check_options(args)
    try:
        # Without --config, each recording's own monitor parameters (its custom_data), else the defaults.
        config = MonitorConfig.from_parameters(load_parameter_file(args.config)) if args.config else None
    except FrictionDamperError:
        raise
    except ValueError as error:  # the configuration's own range checks
        raise InputError(str(error)) from None
    recordings = find_recordings(args.bags, exclude=args.output)  # never the output's own bags under a folder
    if not recordings:
        raise InputError(f"no recording (bag directory or .mcap file) in {' '.join(args.bags)}")
    if args.output and (_fleet_requested(args) or len(recordings) > 1):
        return _run_fleet(args, recordings, config)
    if args.csv and len(recordings) > 1:
        raise InputError("--csv takes one recording")
    return _run_in_process(args, [Path(recording.name) for recording in recordings], config)


def _refuse_existing_outputs(args: argparse.Namespace) -> None:
    """Keep what is there: a CSV file, or a directory holding anything but a bag, unless ``--overwrite``; and name
    a missing parent directory, never the temporary name the output is first written under."""
    from frictiondamper_ros.cli._messages import refuse_existing

    if args.csv:
        refuse_existing([args.csv], overwrite=args.overwrite)
    output = Path(args.output) if args.output else None
    if output is not None and output.is_dir() and not (output / "metadata.yaml").is_file() \
            and any(output.iterdir()) and not args.overwrite:
        raise InputError(f"{output} exists and is not a bag (--overwrite writes the output bag into it, keeping "
                         "its other files)")
    for path in (p for p in (args.csv, args.output) if p):
        if not Path(path).absolute().parent.is_dir():
            raise InputError(f"cannot write {path}: no directory {Path(path).absolute().parent}")


def _run_in_process(args: argparse.Namespace, bags: list[Path], config: Any) -> int:
    from frictiondamper_ros.analysis import analyse_recording
    from frictiondamper_ros.monitor.topics import VIBRATION_TOPIC

    _refuse_existing_outputs(args)
    results = []
    for bag in bags:
        try:
            analysis = analyse_recording(bag, config, output=args.output, csv_path=args.csv,
                                         topic=args.topic or VIBRATION_TOPIC, recover=args.recover,
                                         overwrite=args.overwrite)
        except OSError as error:  # an output (-o, --csv) that cannot be created: bad input, as for demo and record
            target = args.csv if args.csv and Path(args.csv).name in str(error.filename) else args.output
            raise InputError(f"cannot write {target}: {error.strerror or error}") from None
        results.append(analysis)
        if not args.quiet and not args.json:
            if len(bags) > 1:
                print(f"{bag}:")
            for event in analysis.events:  # what the node logged once at INFO (squeal detected, suppressed ...)
                if not event.repeats:
                    origin = analysis.start_time_ns or 0
                    print(f"[INFO] {(event.stamp_ns - origin) / 1e9:7.3f} s: {event.message}", file=sys.stderr)
            print(analysis.format())  # times from the recording's start, after a PARTIAL line for a damaged one
    if args.json and not args.quiet:
        print(json.dumps([summary_dict(analysis) for analysis in results], allow_nan=False))
    unanalysable = [analysis for analysis in results if analysis.summary.unanalysable]
    for analysis in unanalysable:  # "no squeal" is never said of a recording nothing of which was analysed
        print(f"frictiondamper analyse: {analysis.bag}: {analysis.summary.verdict()}", file=sys.stderr)
    return 1 if unanalysable else 0


def _fleet_modules() -> Any:
    try:
        import tqdm  # noqa: F401 - the progress bar, part of the extra

        from frictiondamper_ros.analysis import fleet
    except ImportError as error:
        raise MissingDependencyError(f"fleet analysis needs the fleet extra ({error.name} is missing): "
                                     f"{FLEET_EXTRA}") from None
    return fleet


def _results_directory(args: argparse.Namespace) -> Path:
    output = Path(args.output).resolve()
    if output.is_file() or (output / "metadata.yaml").is_file():
        raise InputError(f"{args.output} is a file or a bag, not a results directory")
    results = (output / "recordings.parquet").is_file() or (output / "windows").is_dir()  # one killed midway too
    if output.is_dir() and any(output.iterdir()) and not results and not args.overwrite:
        raise InputError(f"{args.output} exists and is not a results directory (--overwrite writes the results "
                         "into it, keeping its other files)")
    try:  # before a cluster starts for nothing
        output.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise InputError(f"cannot create the results directory {args.output}: {error.strerror}") from None
    return output


def _run_fleet(args: argparse.Namespace, recordings: list, config: Any) -> int:
    if args.csv or args.json:
        raise InputError("--csv and --json take one recording; a fleet's results are OUT/recordings.parquet")
    fleet = _fleet_modules()
    from tqdm import tqdm

    from frictiondamper_ros.cli._messages import flag_text
    from frictiondamper_ros.monitor.topics import VIBRATION_TOPIC

    output = _results_directory(args)
    settings = fleet.FleetSettings(output, config, topic=args.topic or VIBRATION_TOPIC, recover=args.recover,
                                   bags=args.write_bags, force=args.force)
    try:
        client = fleet.start_client(workers=args.workers, scheduler=args.scheduler)
    except OSError as error:  # no scheduler there, no port to listen on
        raise fleet.WorkerMismatchError(f"cannot use the Dask cluster: {error}") from None
    try:
        if not args.quiet:
            workers, dashboard = len(client.scheduler_info().get("workers", {})), fleet.dashboard_link(client)
            print(f"dask: {workers} worker(s) at {client.scheduler.address}"
                  + (f", dashboard {dashboard}" if dashboard else ""), file=sys.stderr)
        with tqdm(total=len(recordings), unit="rec", desc="analyse", disable=args.quiet, file=sys.stderr,
                  dynamic_ncols=True) as bar:
            def on_progress(progress: Any, row: dict) -> None:
                bar.set_postfix_str(f"failed {progress.failed}, unanalysable {progress.unanalysable}, "
                                    f"skipped {progress.skipped}, "
                                    f"{progress.throughput:.1f} rec-s/s", refresh=False)
                bar.update(1)

            run = fleet.analyse_fleet(recordings, settings, client, on_progress=on_progress)
    finally:
        fleet.close_client(client)
    progress = run.progress
    for row in run.rows:
        if row["status"] in ("failed", "unanalysable"):
            print(f"frictiondamper analyse: {row['recording']}: {row['status']}: {flag_text(row['error'])}",
                  file=sys.stderr)
        elif row.get("partial"):
            print(f"frictiondamper analyse: {row['recording']}: PARTIAL ({row['salvage']})", file=sys.stderr)
    if not args.quiet:
        print(f"{progress.total} recordings: {progress.analysed} analysed ({progress.partial} partial), "
              f"{progress.skipped} skipped, {progress.unanalysable} unanalysable, {progress.failed} failed; "
              f"{progress.recording_seconds:.1f} recording-s in {run.wall_s:.1f} s "
              f"({progress.recording_seconds / run.wall_s if run.wall_s else 0.0:.1f} rec-s/s); "
              f"summary {run.summary_path}")
    return 1 if progress.failed or progress.unanalysable else 0
