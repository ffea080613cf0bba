"""``frictiondamper demo``: the whole loop over loopback DDS on a bundled recording.

Starts the ``squeal_monitor`` node (a subprocess, with the default parameter file), records its outputs, replays a
bag's ``/vibration`` into it at the recorded pace, then prints what it found (squeal intervals, frequency,
predicted power, optimal normal force) next to the bag's ground truth.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path

from frictiondamper_ros.errors import InputError, MissingPathError, RecordingError
from frictiondamper_ros.ros.environment import require_ros

PACKAGE = "frictiondamper_ros"


def _share_path(relative: str) -> Path:
    """``relative`` in the source checkout, else in the installed share directory."""
    candidates = [Path(__file__).resolve().parents[2] / relative, Path(sys.prefix) / "share" / PACKAGE / relative]
    for candidate in candidates:  # before the ament index, which costs --help a tenth of its start-up
        if candidate.exists():
            return candidate
    try:
        from ament_index_python.packages import get_package_share_directory

        candidates.append(Path(get_package_share_directory(PACKAGE)) / relative)
    except Exception:  # no ament index (pip install): the other candidates
        pass
    for candidate in candidates:
        if candidate.exists():
            return candidate
    return candidates[0]


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "demo",
        help="run the node on a bundled recording over loopback DDS and summarise what it found",
        description="Start squeal_monitor, record its outputs, replay a bag's /vibration into it over loopback "
        "DDS and print the squeal intervals, frequency, predicted power and optimal normal force it reported, "
        "with the bag's ground truth.",
    )
    parser.add_argument("--bag", default=str(_share_path("bags/curve_squeal")), help="recording to replay "
                        "(default: the bundled curve_squeal)")
    parser.add_argument("--config", default=str(_share_path("config/squeal_monitor.yaml")),
                        help="node parameter file (default: the bundled one)")
    parser.add_argument("-o", "--output", help="keep the recorded outputs in this bag directory")
    parser.add_argument("--overwrite", action="store_true", help="replace what is in the -o directory")
    parser.add_argument("--rate", type=float, default=1.0, help="replay speed factor (default 1)")
    parser.add_argument("--closed-loop", action="store_true",
                        help="instead of replaying a bag: run wheel_rig and squeal_monitor, enable the monitor's "
                        "normal-force control once the squeal is established, and summarise the squeal dying")
    parser.add_argument("--scenario", default=str(_share_path("bags/closed_loop/scenario.yaml")),
                        help="closed-loop scenario (default: the bundled bags/closed_loop/scenario.yaml)")
    parser.add_argument("--chart", default="closed_loop.png", help="chart of the closed-loop run (PNG)")
    parser.set_defaults(func=run)


def _output_directory(args: argparse.Namespace, scratch: str, name: str) -> Path:
    """``-o`` or ``scratch/name``, created now: one that cannot be (a regular file, a path under one) is an OSError
    before any node starts, not a recorder error once they run; one that holds anything is kept unless
    ``--overwrite``."""
    output = Path(args.output) if args.output else Path(scratch) / name
    if args.output and not args.overwrite and output.is_dir() and any(output.iterdir()):
        raise InputError(f"{output} exists (--overwrite replaces the bag there)")
    output.mkdir(parents=True, exist_ok=True)
    return output


def _cannot_write(path: str | Path, error: OSError) -> InputError:
    return InputError(f"cannot write {path}: {error.strerror or error}")


def _truth_intervals(bag: str) -> list[tuple[int, int, float, float]]:
    """(start, end [ns], min and max frequency [Hz]) of the runs of /truth/squeal true, if the bag has truth."""
    from frictiondamper_ros.bag.cdr import decode_boolean, decode_float64
    from frictiondamper_ros.bag.reader import BagReader

    reader = BagReader(bag)
    if "/truth/squeal" not in reader.topics or "/truth/frequency" not in reader.topics:
        return []
    frequency = {m.log_time_ns: decode_float64(m.data)
                 for m in reader.messages(topics="/truth/frequency", deserialize=False)}
    runs: list[tuple[int, int, float, float]] = []
    current: list[int] = []
    for item in [*reader.messages(topics="/truth/squeal", deserialize=False), None]:
        if item is not None and decode_boolean(item.data):
            current.append(item.log_time_ns)
            continue
        if current:
            values = [frequency[t] for t in current if math.isfinite(frequency.get(t, math.nan))]
            runs.append((current[0], current[-1], min(values, default=math.nan), max(values, default=math.nan)))
            current = []
    return runs


def run_closed_loop_demo(args: argparse.Namespace) -> int:
    """``demo --closed-loop``: both nodes over loopback DDS, the before/after summary and a chart."""
    import tempfile

    from frictiondamper_ros.physics.coupled import suppression_point
    from frictiondamper_ros.ros.environment import ensure_loopback_domain
    from frictiondamper_ros.scenario.closed_loop import (
        analyse_closed_loop,
        load_closed_loop_scenario,
        predict_suppression,
    )

    ensure_loopback_domain()
    from frictiondamper_ros.ros.closed_loop import run_closed_loop as run_loop

    try:
        scenario = load_closed_loop_scenario(args.scenario)
    except FileNotFoundError:
        raise MissingPathError(f"{args.scenario}: no such scenario file") from None
    except (OSError, ValueError) as error:
        raise InputError(str(error)) from None
    with tempfile.TemporaryDirectory() as scratch:
        try:
            output = _output_directory(args, scratch, "closed_loop")
        except OSError as error:
            raise _cannot_write(args.output, error) from None
        print(f"closed loop: wheel_rig + squeal_monitor (ROS_DOMAIN_ID {os.environ['ROS_DOMAIN_ID']}), control "
              f"enabled after {scenario.establish:g} s of squeal ...", file=sys.stderr)
        try:
            run_loop(scenario, output)
        except OSError as error:  # what only writing finds, e.g. a directory not writable
            raise _cannot_write(output, error) from None
        system = scenario.rig.system
        forecast = predict_suppression(scenario.rig, scenario.monitor, suppression_point(system).saturated_amplitude)
        summary = analyse_closed_loop(output, forecast.detection_amplitude)
        print(summary.format())
        print(f"energy-balance forecast: suppressed {forecast.suppression_time:.2f} s after enabling "
              f"(detection amplitude {forecast.detection_amplitude * 1e9:.1f} nm)")
        chart_error = None
        try:
            from frictiondamper_ros.charts.closed_loop import render_closed_loop

            print(f"chart: {render_closed_loop(summary, forecast.detection_amplitude, args.chart, forecast)}")
        except ImportError as error:
            print(f"no chart: {error}", file=sys.stderr)
        except OSError as error:  # the run, its summary and the recording stand
            chart_error = _cannot_write(args.chart, error)
        if args.output:
            print(f"recorded in {output}")
    if chart_error is not None:
        raise chart_error
    return 0


def run(args: argparse.Namespace) -> int:
    require_ros()
    import tempfile

    if args.closed_loop:
        return run_closed_loop_demo(args)
    if not args.rate > 0:
        raise InputError(f"--rate must be > 0, got {args.rate}")
    from frictiondamper_ros.bag.reader import BagReader
    from frictiondamper_ros.ros.environment import ensure_loopback_domain
    from frictiondamper_ros.ros.live_replay import replay_live

    ensure_loopback_domain()
    reader = BagReader(args.bag)
    if not Path(args.config).is_file():
        raise MissingPathError(f"{args.config}: no such parameter file")
    with tempfile.TemporaryDirectory() as scratch:
        try:
            output = _output_directory(args, scratch, "outputs")
        except OSError as error:
            raise _cannot_write(args.output, error) from None
        print(f"replaying {args.bag} into squeal_monitor (ROS_DOMAIN_ID {os.environ['ROS_DOMAIN_ID']}) ...",
              file=sys.stderr)
        try:
            live = replay_live(args.bag, output, args.config, rate=args.rate)
        except OSError as error:  # what only writing finds, e.g. a directory not writable
            raise _cannot_write(output, error) from None
        # Wall-clock time at which the recording's first instant would have been played.
        args.origin_ns = live.first_log_time_ns + live.offset_ns - round(
            (live.first_log_time_ns - reader.start_time_ns) / args.rate)
        _report(args, reader, output)
    return 0


def _report(args: argparse.Namespace, reader, output: Path) -> None:
    from frictiondamper_ros.analysis import read_diagnostics, summarise

    summary = summarise(read_diagnostics(output))
    scale = "" if args.rate == 1 else f" (replayed at rate {args.rate}: the times are wall-clock seconds)"
    print(f"squeal_monitor found{scale}:")
    print(summary.format(origin_ns=args.origin_ns))
    truth = _truth_intervals(args.bag)
    if truth:
        start = reader.start_time_ns
        print("ground truth in the bag:")
        for first, last, low, high in truth:
            print(f"squeal {(first - start) / 1e9:7.3f} s .. {(last - start) / 1e9:7.3f} s: {low:8.1f}-{high:.1f} Hz")
    if args.output:
        print(f"outputs recorded in {output}")
    if summary.unanalysable:  # never "no squeal" from a run nothing of which was analysed
        raise RecordingError(f"{args.bag}: {summary.verdict()}")
