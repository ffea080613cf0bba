"""What the squeal monitor reported, read back from its window records: records, squeal intervals, CSV.

Whichever path wrote an output bag (offline analysis, or the live node recorded over DDS), its ``~/windows`` records
(``/squeal_monitor/windows`` for a monitor in the root namespace) hold every window's numbers; these functions decode
them straight from CDR (no rclpy) and summarise them.
"""

from __future__ import annotations

import csv
import math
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
    ("squeal", keys.SQUEAL),
    ("frequency [Hz]", keys.mode_key(0, keys.FREQUENCY)),
    ("frequency_std [Hz]", keys.mode_key(0, keys.FREQUENCY_STD)),
    ("displacement_amplitude [m]", keys.mode_key(0, keys.DISPLACEMENT_AMPLITUDE)),
    ("regime", keys.REGIME),
    ("normalized_friction", keys.NORMALIZED_FRICTION),
    ("energy_per_cycle [J]", keys.ENERGY_PER_CYCLE),
    ("power [W]", keys.POWER),
    ("power_std [W]", keys.POWER_STD),
    ("optimal_normal_force [N]", keys.OPTIMAL_NORMAL_FORCE),
    ("optimal_normal_force_std [N]", keys.OPTIMAL_NORMAL_FORCE_STD),
    ("max_power [W]", keys.MAX_POWER),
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
class SquealInterval:
    """A run of consecutive squeal windows, with the median of its numbers."""

    start_ns: int  # end of the first squeal window
    end_ns: int  # end of the last squeal window
    windows: int
    frequency: float  # Hz
    displacement_amplitude: float  # m
    power: float  # W
    optimal_normal_force: float  # N
    max_power: float  # W
    regime: str


@dataclass(frozen=True)
class ReplaySummary:
    """What a replay found: windows by level, squeal intervals, and the stream counters at the end."""

    windows: int
    levels: dict[int, int]
    intervals: tuple[SquealInterval, ...]
    dropped_chunks: int
    gaps: int

    def format(self, origin_ns: int | None = None) -> str:
        """A short human-readable report; times relative to ``origin_ns`` (default: the first interval)."""
        lines = [f"{self.windows} windows analysed: {self.levels.get(0, 0)} quiet, {self.levels.get(1, 0)} squeal, "
                 f"{self.levels.get(2, 0)} rejected; {self.dropped_chunks} chunks dropped, {self.gaps} gaps"]
        if not self.intervals:
            lines.append("no squeal detected")
        origin = origin_ns if origin_ns is not None else (self.intervals[0].start_ns if self.intervals else 0)
        for interval in self.intervals:
            lines.append(
                f"squeal {(interval.start_ns - origin) / 1e9:7.3f} s .. {(interval.end_ns - origin) / 1e9:7.3f} s "
                f"({interval.windows} windows): {interval.frequency:8.1f} Hz, "
                f"X0 {interval.displacement_amplitude * 1e6:6.3f} um, predicted power {interval.power:8.3f} W "
                f"({interval.regime}), optimal normal force {interval.optimal_normal_force:7.1f} N "
                f"for {interval.max_power:8.3f} W"
            )
        return "\n".join(lines)


#: ``custom_data`` keys by which an output bag says it was made from the intact part of a damaged recording.
PARTIAL_KEY = "frictiondamper.partial"
PARTIAL_REASON_KEY = "frictiondamper.partial_reason"


def partial_marking(custom_data: dict[str, str], reason: str) -> dict[str, str]:
    """``custom_data`` with the partial marking added (``reason``: what was salvaged and lost)."""
    return {**custom_data, PARTIAL_KEY: "true", PARTIAL_REASON_KEY: reason}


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


def summarise(records: list[DiagnosticRecord]) -> ReplaySummary:
    """Group consecutive squeal windows into intervals; count levels (windows only, not rejected chunks)."""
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
            regimes = [r.values.get("regime", "") for r in run]
            intervals.append(SquealInterval(
                start_ns=run[0].stamp_ns, end_ns=run[-1].stamp_ns, windows=len(run),
                frequency=_median(r.number(keys.mode_key(0, keys.FREQUENCY)) for r in run),
                displacement_amplitude=_median(r.number(keys.mode_key(0, keys.DISPLACEMENT_AMPLITUDE)) for r in run),
                power=_median(r.number(keys.POWER) for r in run),
                optimal_normal_force=_median(r.number(keys.OPTIMAL_NORMAL_FORCE) for r in run),
                max_power=_median(r.number(keys.MAX_POWER) for r in run),
                regime=max(set(regimes), key=regimes.count),
            ))
            run = []
    last = records[-1].values if records else {}
    return ReplaySummary(windows=len(windows), levels=levels, intervals=tuple(intervals),
                         dropped_chunks=int(last.get("dropped_chunks", 0)), gaps=int(last.get("gaps", 0)))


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
