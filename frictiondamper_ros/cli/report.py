"""``frictiondamper report OUTPUT_BAG --out DIR``: charts of a replay's (or a live recording's) monitor output;
``frictiondamper report RESULTS [--out DIR]``: the fleet view of a fleet-analysis dataset.

Reads the squeal_monitor window records (``~/windows``) of an output bag
(:func:`frictiondamper_ros.analysis.read_diagnostics`) and writes ``report_timeseries`` (squeal frequency,
amplitude, predicted power, optimal normal force versus time) and ``report_operating_points`` (each squeal window's
(f_s, e_d) on the e_d(f_s) curve of the physics core at the run's r, ζ, γ), each as PNG and CSV, plus
``report_windows.csv`` (one row per window, the node's numbers).

On a results directory of ``frictiondamper analyse PATH... -o RESULTS`` (it holds ``recordings.parquet``; the
fleet extra) it writes ``fleet_occurrence`` (squeal windows by frequency, squeal fraction by recording, failed
recordings marked), ``fleet_distributions`` (predicted power and optimal normal force over all squeal windows) and
``fleet_failures.csv`` (recording, error), into DIR (default RESULTS/report).

Example
-------
frictiondamper analyse bags/curve_squeal -o /tmp/out && frictiondamper report /tmp/out --out /tmp/report
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from frictiondamper_ros.errors import InputError, MissingDependencyError, RecordingError


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "report",
        help="chart a monitor output bag (time series, operating points on the e_d curve) or a fleet dataset",
        description="From the /diagnostics of an output bag (written by `frictiondamper analyse -o` or "
        "recorded from the live node), write DIR/report_timeseries.{png,csv} (squeal frequency, amplitude, "
        "predicted power and optimal normal force versus time), DIR/report_operating_points.{png,csv} (the squeal "
        "windows' normalized friction and energy on the e_d(f_s) curve at the run's r, ζ, γ) and "
        "DIR/report_windows.csv (one row per window). From a fleet results directory (`frictiondamper analyse "
        "PATH... -o RESULTS`), write the fleet view: DIR/fleet_occurrence.{png,csv} (squeal by frequency and by "
        "recording), DIR/fleet_distributions.{png,csv} (predicted power, optimal normal force) and "
        "DIR/fleet_failures.csv.",
    )
    parser.add_argument("bag", metavar="OUTPUT_BAG", type=Path,
                        help="output bag directory or .mcap file, or a fleet results directory")
    parser.add_argument("--out", type=Path, metavar="DIR",
                        help="output directory (created; required for a bag, default RESULTS/report for a fleet)")
    parser.add_argument("--csv-only", action="store_true", help="write the CSVs only (no matplotlib needed)")
    parser.add_argument("--overwrite", action="store_true", help="replace existing report files in DIR")
    parser.add_argument("--partial", action="store_true",
                        help="also chart an output bag marked partial (an analysis of the intact part of a "
                        "damaged recording); refused without it")
    parser.set_defaults(func=run)
    return parser


def _bag_outputs(out: Path, csv_only: bool) -> list[Path]:
    charts = ("report_timeseries", "report_operating_points")
    return [out / f"{name}.{suffix}" for name in charts for suffix in ("csv",) + (() if csv_only else ("png",))] \
        + [out / "report_windows.csv"]


def _fleet_outputs(out: Path, csv_only: bool) -> list[Path]:
    charts = ("fleet_occurrence", "fleet_distributions")
    return [out / f"{name}.{suffix}" for name in charts for suffix in ("csv",) + (() if csv_only else ("png",))] \
        + [out / "fleet_failures.csv"]


def run(args: argparse.Namespace) -> int:
    from frictiondamper_ros.charts.drawing import require_matplotlib

    if not args.csv_only:
        require_matplotlib("or use --csv-only for the CSVs")
    if (args.bag / "recordings.parquet").is_file():
        return _fleet_report(args)
    if args.out is None:
        raise InputError("--out DIR is required for an output bag")
    from frictiondamper_ros.analysis import partial_reason, read_diagnostics, summarise, write_csv
    from frictiondamper_ros.analysis.diagnostics import recording_start
    from frictiondamper_ros.charts.report import report_operating_points, report_timeseries
    from frictiondamper_ros.cli._messages import refuse_existing
    from frictiondamper_ros.cli.curves import write_outputs

    refuse_existing(_bag_outputs(args.out, args.csv_only), overwrite=args.overwrite)
    partial = partial_reason(args.bag)
    if partial is not None and not args.partial:
        raise InputError(f"{args.bag} is a partial analysis ({partial}); --partial charts it anyway")
    try:
        records, origin = read_diagnostics(args.bag), recording_start(args.bag)
    except OSError as error:
        raise InputError(f"cannot read {args.bag}: {error.strerror or error}") from None
    if not records:
        raise InputError(f"{args.bag}: no squeal_monitor window records on /squeal_monitor/windows "
                         "(not a monitor output bag?)")
    name = args.bag.name or str(args.bag)
    figures = [report_timeseries(records, title=name, origin_ns=origin)]
    points = report_operating_points(records, title=name, origin_ns=origin)
    if points is None:
        print("note: no squeal window with a damper prediction: no operating-point chart", file=sys.stderr)
    else:
        figures.append(points)
    try:
        paths = write_outputs(figures, args.out, csv_only=args.csv_only)
        windows_csv = args.out / "report_windows.csv"
        write_csv(records, windows_csv)
    except OSError as error:
        raise InputError(f"cannot write {args.out}: {error.strerror or error}") from None
    if partial is not None:
        print(f"PARTIAL analysis ({partial})")
    summary = summarise(records)
    print(summary.format(origin_ns=origin))  # the recording's clock, as `analyse` and the charts' axis give it
    print(f"wrote {', '.join(str(p) for p in [*paths, windows_csv])} in {elapsed(args):.1f} s")
    return 1 if summary.unanalysable else 0


def elapsed(args: argparse.Namespace) -> float:
    """Wall time since the command started [s] (imports included), as a user timing it sees it."""
    return time.perf_counter() - getattr(args, "started", time.perf_counter())


def _fleet_report(args: argparse.Namespace) -> int:
    import csv

    try:
        from frictiondamper_ros.analysis.results import read_results
    except ImportError as error:
        raise MissingDependencyError(f"a fleet report needs the fleet extra ({error.name} is missing): "
                                     "pip install 'frictiondamper_ros[fleet]'") from None
    from frictiondamper_ros.charts.fleet import fleet_distributions, fleet_occurrence
    from frictiondamper_ros.cli._messages import flag_text, refuse_existing
    from frictiondamper_ros.cli.curves import write_outputs

    out = args.out if args.out is not None else args.bag / "report"
    refuse_existing(_fleet_outputs(out, args.csv_only), overwrite=args.overwrite)
    try:
        results = read_results(args.bag)
    except (OSError, ValueError) as error:  # pyarrow's errors are both
        raise RecordingError(f"cannot read {args.bag}: {error}") from None
    rows, windows = results.rows(), results.window_columns()
    figures = [fleet_occurrence(rows, windows), fleet_distributions(windows)]
    try:
        paths = write_outputs(figures, out, csv_only=args.csv_only)
        failures = out / "fleet_failures.csv"
        with open(failures, "w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(["recording", "path", "status", "error"])
            writer.writerows([row["recording"], row["path"], row["status"], flag_text(row["error"] or "")]
                             for row in rows if row["status"] in ("failed", "unanalysable"))
    except OSError as error:
        raise InputError(f"cannot write {out}: {error.strerror or error}") from None
    counts = {status: sum(row["status"] == status for row in rows) for status in ("failed", "unanalysable")}
    partial = sum(bool(row.get("partial")) for row in rows)
    squealing = sum(bool(row.get("squeal_windows")) for row in rows)
    print(f"{len(rows)} recordings: {squealing} with squeal, {partial} partial, {counts['unanalysable']} "
          f"unanalysable, {counts['failed']} failed; {len(windows['power_w'])} squeal windows with a prediction")
    print(f"wrote {', '.join(str(p) for p in [*paths, failures])} in {elapsed(args):.1f} s")
    return 0
