"""What the squeal monitor reported, read back from its window records: records, squeal intervals, CSV.

Whichever path wrote an output bag (offline analysis, or the live node recorded over DDS), its ``~/windows`` records
(``/squeal_monitor/windows`` for a monitor in the root namespace) hold every window's numbers; these functions decode
them straight from CDR (no rclpy) and summarise them.
"""

from __future__ import annotations

import csv
import math
import re
import statistics
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from frictiondamper_ros.bag.cdr import decode_diagnostic_array
from frictiondamper_ros.bag.reader import BagError, BagReader
from frictiondamper_ros.monitor import MonitorResult
from frictiondamper_ros.monitor import record_keys as keys
from frictiondamper_ros.monitor.topics import NODE_NAME, WINDOWS_TOPIC, qualified

#: Columns of the per-window CSV summary: (column, diagnostics key).
CSV_COLUMNS = (
    ("stamp [s]", None),
    ("level", None),
    (keys.SQUEAL, keys.SQUEAL),
    # The strongest mode's numbers, under the record's keys without the mode prefix.
    *((key, keys.mode_key(0, key)) for key in (keys.FREQUENCY, keys.FREQUENCY_STD, keys.DISPLACEMENT_AMPLITUDE)),
    *((key, key) for key in (keys.REGIME, keys.NORMALIZED_FRICTION, keys.ENERGY_PER_CYCLE, keys.POWER, keys.POWER_STD,
                             keys.OPTIMAL_NORMAL_FORCE, keys.OPTIMAL_NORMAL_FORCE_STD, keys.MAX_POWER)),
    ("message", None),
)


@dataclass(frozen=True)
class DiagnosticRecord:
    """One window record (a ``~/windows`` status) read back from an output bag."""

    stamp_ns: int
    level: int
    message: str
    values: dict[str, str]

    @property
    def squeal(self) -> bool:
        return self.values.get(keys.SQUEAL) == "true" and keys.POWER in self.values

    def number(self, key: str) -> float:
        return float(self.values.get(key, "nan"))


@dataclass(frozen=True)
class SquealMode:
    """One wheel mode squealing within an interval: the median of the numbers of its own windows."""

    windows: int
    frequency: float  # Hz
    displacement_amplitude: float  # m
    power: float  # W
    optimal_normal_force: float  # N
    max_power: float  # W
    regime: str

    def format(self) -> str:
        return (f"{self.frequency:8.1f} Hz, X0 {self.displacement_amplitude * 1e6:6.3f} um, predicted power "
                f"{self.power:8.3f} W ({self.regime}), optimal normal force {self.optimal_normal_force:7.1f} N "
                f"for {self.max_power:8.3f} W")


@dataclass(frozen=True)
class SquealInterval:
    """A run of consecutive squeal windows. Its numbers are those of its main mode (the one most of its windows
    see); :attr:`modes` holds every mode, each over its own windows, most windows first."""

    start_ns: int  # end of the first squeal window
    end_ns: int  # end of the last squeal window
    windows: int
    frequency: float  # Hz
    displacement_amplitude: float  # m
    power: float  # W
    optimal_normal_force: float  # N
    max_power: float  # W
    regime: str
    modes: tuple[SquealMode, ...] = ()


@dataclass(frozen=True)
class Rejection:
    """One kind of rejection: how many windows (or chunks) it rejected, and the first one's message."""

    count: int
    message: str

    def format(self) -> str:
        hint = next((text for clue, text in REJECTION_HINTS if clue in self.message), "")
        return f"{self.message}{hint}"


#: A hint appended to a rejection whose message holds the clue: (clue, hint).
REJECTION_HINTS = (
    ("sample_rate", ": does the recording's rate match `sample_rate` (--config)?"),
    ("no time stamp", ": were the chunks stamped when they were recorded?"),
)
#: The share of rejected windows above which a summary warns.
REJECTED_WARNING_SHARE = 0.5


@dataclass(frozen=True)
class ReplaySummary:
    """What a replay found: windows by level, squeal intervals, the stream counters at the end, and why windows
    (or, with no window at all, chunks) were rejected, the most frequent reason first."""

    windows: int
    levels: dict[int, int]
    intervals: tuple[SquealInterval, ...]
    dropped_chunks: int
    gaps: int
    rejections: tuple[Rejection, ...] = ()

    @property
    def rejected(self) -> int:
        return self.levels.get(2, 0)

    @property
    def unanalysable(self) -> bool:
        """No window could be analysed (none formed, or every one rejected): "no squeal" cannot be said."""
        return self.windows == self.rejected

    def rejection_text(self) -> str:
        """Why windows were rejected, by the most frequent reason ("" when none was)."""
        if not self.rejections:
            return ""
        top = self.rejections[0]
        total = sum(r.count for r in self.rejections)
        unit = "windows" if self.windows else "chunks"
        share = f"all {total} {unit}" if top.count == total else f"{top.count} of {total} {unit}"
        return f"{share} rejected for: {top.format()}"

    def verdict(self) -> str | None:
        """The line that qualifies the result: NOTHING ANALYSED, or a WARN when most windows were rejected."""
        if self.unanalysable:
            reason = self.rejection_text() or "no chunk was rejected, but none completed a window (a recording " \
                                              "shorter than window_size samples?)"
            return f"NOTHING ANALYSED: no window could be analysed; {reason}"
        if self.rejected > REJECTED_WARNING_SHARE * self.windows:
            return f"WARN: {self.rejected} of {self.windows} windows rejected; most: {self.rejection_text()}"
        return None

    def format(self, origin_ns: int | None = None) -> str:
        """A short human-readable report; times in s from ``origin_ns`` (the recording's start; default: the
        first interval's start)."""
        origin_text = "the recording's start" if origin_ns is not None else "the first squeal"
        lines = [f"{self.windows} windows: {self.levels.get(0, 0)} quiet, {self.levels.get(1, 0)} squeal, "
                 f"{self.rejected} rejected; {self.dropped_chunks} chunks dropped, {self.gaps} gaps"]
        verdict = self.verdict()
        if verdict is not None:
            lines.append(verdict)
        if not self.intervals and not self.unanalysable:
            lines.append("no squeal detected")
        elif self.intervals:
            lines.append(f"times from {origin_text}:")
        origin = origin_ns if origin_ns is not None else (self.intervals[0].start_ns if self.intervals else 0)
        for interval in self.intervals:
            span = (f"squeal {(interval.start_ns - origin) / 1e9:7.3f} s .. {(interval.end_ns - origin) / 1e9:7.3f} s "
                    f"({interval.windows} windows)")
            if len(interval.modes) <= 1:
                lines.append(f"{span}: {interval.modes[0].format() if interval.modes else ''}")
                continue
            lines.append(f"{span}, {len(interval.modes)} modes:")
            lines += [f"  mode {number} ({mode.windows} windows): {mode.format()}"
                      for number, mode in enumerate(interval.modes, 1)]
        return "\n".join(lines)


#: ``custom_data`` keys by which an output bag says it was made from the intact part of a damaged recording.
PARTIAL_KEY = "frictiondamper.partial"
PARTIAL_REASON_KEY = "frictiondamper.partial_reason"


def partial_marking(custom_data: dict[str, str], reason: str) -> dict[str, str]:
    """``custom_data`` with the partial marking added (``reason``: what was salvaged and lost)."""
    return {**custom_data, PARTIAL_KEY: "true", PARTIAL_REASON_KEY: reason}


#: ``custom_data`` key by which an output bag names its recording's start [ns since the epoch]: the origin of
#: every time a summary, a report or a fleet row gives for it.
RECORDING_START_KEY = "frictiondamper.recording_start_ns"


def recording_marking(custom_data: dict[str, str], start_ns: int | None) -> dict[str, str]:
    """``custom_data`` with the recording's start added (none when the recording has no message)."""
    return custom_data if start_ns is None else {**custom_data, RECORDING_START_KEY: str(start_ns)}


def recording_start(bag_path: str | Path) -> int | None:
    """The start of the recording a monitor output bag comes from [ns since the epoch]: the one its
    ``custom_data`` names (an offline analysis), else the bag's own first message (a live recording of the node,
    made with its input), None for an empty bag.

    Raises
    ------
    BagError
        If the bag cannot be opened.
    """
    reader = BagReader(bag_path)
    named = reader.custom_data.get(RECORDING_START_KEY)
    return int(named) if named is not None and named.isdigit() else reader.start_time_ns


def partial_reason(bag_path: str | Path) -> str | None:
    """Why an output bag is partial (as its ``custom_data`` says), None for a whole one.

    Raises
    ------
    BagError
        If the bag cannot be opened.
    """
    custom = BagReader(bag_path).custom_data
    if custom.get(PARTIAL_KEY, "false").lower() != "true":
        return None
    return custom.get(PARTIAL_REASON_KEY) or "marked partial"


def read_diagnostics(bag_path: str | Path, topic: str = qualified(WINDOWS_TOPIC)) -> list[DiagnosticRecord]:
    """Every squeal_monitor window record on ``topic`` of a bag (default ``/squeal_monitor/windows``), in order."""
    records = []
    with BagReader(bag_path) as reader:
        for item in reader.messages(topics=[topic], deserialize=False):
            try:
                array = decode_diagnostic_array(item.data)
            except ValueError as error:
                raise BagError(f"{bag_path}: message at {item.log_time_ns} ns on {item.topic}: {error}") from None
            records += [DiagnosticRecord(array.stamp_ns, status.level, status.message, dict(status.values))
                        for status in array.statuses if status.name.startswith(NODE_NAME)]
    return records


def _median(values: Iterable[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return statistics.median(finite) if finite else math.nan


#: Two squeal windows whose main frequencies differ by more than this (relative) see different wheel modes; a mode's
#: drift between neighbouring windows is far below it (two_modes_drift: 35 Hz over seconds), two modes are apart by
#: far more (2.1 vs 4.9 kHz there).
MODE_SEPARATION = 0.05


def _mode_groups(run: list[DiagnosticRecord]) -> list[list[DiagnosticRecord]]:
    """The windows of a run grouped by wheel mode: sorted by frequency, a gap of more than
    :data:`MODE_SEPARATION` starts a new mode; most windows first."""
    ordered = sorted(run, key=lambda r: r.number(keys.mode_key(0, keys.FREQUENCY)))
    groups: list[list[DiagnosticRecord]] = []
    for record in ordered:
        frequency = record.number(keys.mode_key(0, keys.FREQUENCY))
        last = groups[-1][-1].number(keys.mode_key(0, keys.FREQUENCY)) if groups else math.nan
        if groups and not frequency > last * (1.0 + MODE_SEPARATION):
            groups[-1].append(record)
        else:
            groups.append([record])
    return sorted(groups, key=len, reverse=True)


def _mode(windows: list[DiagnosticRecord]) -> SquealMode:
    regimes = [r.values.get(keys.REGIME, "") for r in windows]
    return SquealMode(
        windows=len(windows),
        frequency=_median(r.number(keys.mode_key(0, keys.FREQUENCY)) for r in windows),
        displacement_amplitude=_median(r.number(keys.mode_key(0, keys.DISPLACEMENT_AMPLITUDE)) for r in windows),
        power=_median(r.number(keys.POWER) for r in windows),
        optimal_normal_force=_median(r.number(keys.OPTIMAL_NORMAL_FORCE) for r in windows),
        max_power=_median(r.number(keys.MAX_POWER) for r in windows),
        regime=max(set(regimes), key=regimes.count),
    )


def _interval(run: list[DiagnosticRecord]) -> SquealInterval:
    modes = tuple(_mode(group) for group in _mode_groups(run))
    main = modes[0]
    return SquealInterval(start_ns=run[0].stamp_ns, end_ns=run[-1].stamp_ns, windows=len(run),
                          frequency=main.frequency, displacement_amplitude=main.displacement_amplitude,
                          power=main.power, optimal_normal_force=main.optimal_normal_force,
                          max_power=main.max_power, regime=main.regime, modes=modes)


_NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def rejections(records: Iterable[DiagnosticRecord]) -> tuple[Rejection, ...]:
    """The records' reasons (messages alike but for their numbers are one reason), the most frequent first."""
    counts: dict[str, int] = {}
    first: dict[str, str] = {}
    for record in records:
        kind = _NUMBER.sub("#", record.message)
        counts[kind] = counts.get(kind, 0) + 1
        first.setdefault(kind, record.message)
    return tuple(Rejection(count, first[kind]) for kind, count in sorted(counts.items(), key=lambda kv: -kv[1]))


def summarise(records: list[DiagnosticRecord]) -> ReplaySummary:
    """Group consecutive squeal windows into intervals (each mode of an interval over its own windows); count
    levels (windows only, not rejected chunks); list why windows, or with no window at all chunks, were rejected."""
    windows = [r for r in records if r.values.get("kind") == "window"]
    levels: dict[int, int] = {}
    for record in windows:
        levels[record.level] = levels.get(record.level, 0) + 1
    intervals, run = [], []
    for record in [*windows, None]:
        if record is not None and record.squeal:
            run.append(record)
            continue
        if run:
            intervals.append(_interval(run))
            run = []
    rejected = [r for r in (windows or records) if r.level == 2]
    last = records[-1].values if records else {}
    return ReplaySummary(windows=len(windows), levels=levels, intervals=tuple(intervals),
                         dropped_chunks=int(last.get("dropped_chunks", 0)), gaps=int(last.get("gaps", 0)),
                         rejections=rejections(rejected))


def write_csv(records: list[DiagnosticRecord], path: str | Path) -> None:
    """One row per window (and per rejected chunk) with the numbers behind it."""
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow([column for column, _ in CSV_COLUMNS])
        for r in records:
            row = []
            for column, key in CSV_COLUMNS:
                if column == "stamp [s]":
                    row.append(f"{r.stamp_ns / 1e9:.6f}")
                elif column == "level":
                    row.append(("OK", "WARN", "ERROR", "STALE")[r.level] if 0 <= r.level <= 3 else str(r.level))
                elif column == "message":
                    row.append(r.message)
                else:
                    row.append(r.values.get(key, ""))
            writer.writerow(row)


def record_of(result: MonitorResult, key_values: list[tuple[str, str]] | None = None) -> DiagnosticRecord:
    """The window record of a result, as :func:`read_diagnostics` reads it back (``key_values``: the
    result's, when the caller has them already)."""
    values = result.key_values() if key_values is None else key_values
    return DiagnosticRecord(result.stamp_ns, int(result.level), result.message, dict(values))
