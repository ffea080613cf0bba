"""Offline replay: a recording's vibration chunks through the monitor pipeline, as fast as it goes.

The pipeline is the very object the live node runs, and the outputs are converted by the same functions
(:mod:`frictiondamper_ros.messages`), so an offline output bag holds what the node would have published. Summaries
are read back from an output bag's ``/diagnostics``, whichever path (offline or live over DDS) wrote it.
"""

from __future__ import annotations

import csv
import math
import statistics
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

from frictiondamper_ros.bag.cdr import decode_float32_multi_array
from frictiondamper_ros.bag.reader import BagError, BagReader
from frictiondamper_ros.bag.writer import BagWriter
from frictiondamper_ros.messages import DIAGNOSTICS_TOPIC, OUTPUT_TYPES, output_payloads
from frictiondamper_ros.monitor import MonitorConfig, MonitorResult
from frictiondamper_ros.prefetch import Chunk, PrefetchingPipeline, collector_paused, cpus_available

VIBRATION_TOPIC = "vibration"

#: Columns of the per-window CSV summary: (column, diagnostics key).
CSV_COLUMNS = (
    ("stamp [s]", None),
    ("level", None),
    ("squeal", "squeal"),
    ("frequency [Hz]", "mode0.frequency [Hz]"),
    ("frequency_std [Hz]", "mode0.frequency_std [Hz]"),
    ("displacement_amplitude [m]", "mode0.displacement_amplitude [m]"),
    ("regime", "regime"),
    ("normalized_friction", "normalized_friction"),
    ("energy_per_cycle [J]", "energy_per_cycle [J]"),
    ("power [W]", "power [W]"),
    ("power_std [W]", "power_std [W]"),
    ("optimal_normal_force [N]", "optimal_normal_force [N]"),
    ("optimal_normal_force_std [N]", "optimal_normal_force_std [N]"),
    ("max_power [W]", "max_power [W]"),
    ("message", None),
)


@dataclass(frozen=True)
class DiagnosticRecord:
    """One ``/diagnostics`` status read back from an output bag."""

    stamp_ns: int
    level: int
    message: str
    values: dict[str, str]

    @property
    def squeal(self) -> bool:
        return self.values.get("squeal") == "true" and "power [W]" in self.values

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


def read_diagnostics(bag_path: str | Path) -> list[DiagnosticRecord]:
    """Every squeal_monitor status on ``/diagnostics`` of a bag, in recorded order."""
    records = []
    with BagReader(bag_path) as reader:
        for item in reader.messages(topics=[DIAGNOSTICS_TOPIC]):
            stamp = item.message.header.stamp
            for status in item.message.status:
                if not status.name.startswith("squeal_monitor"):
                    continue
                level = status.level[0] if isinstance(status.level, bytes) else int(status.level)
                records.append(DiagnosticRecord(stamp.sec * 1_000_000_000 + stamp.nanosec, level, status.message,
                                                {kv.key: kv.value for kv in status.values}))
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
                frequency=_median(r.number("mode0.frequency [Hz]") for r in run),
                displacement_amplitude=_median(r.number("mode0.displacement_amplitude [m]") for r in run),
                power=_median(r.number("power [W]") for r in run),
                optimal_normal_force=_median(r.number("optimal_normal_force [N]") for r in run),
                max_power=_median(r.number("max_power [W]") for r in run),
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
    """The ``/diagnostics`` record of a result, as :func:`read_diagnostics` reads it back (``key_values``: the
    result's, when the caller has them already)."""
    values = result.key_values() if key_values is None else key_values
    return DiagnosticRecord(result.stamp_ns, int(result.level), result.message, dict(values))


def vibration_chunks(bag_path: str | Path, topic: str = VIBRATION_TOPIC, *, recover: bool = False) -> Iterator[Chunk]:
    """The ``Float32MultiArray`` chunks on ``topic`` as the pipeline takes them: (samples, time [ns], dims, offset).

    A chunk's time is its recorded publish (source) time, the instant of its last sample, the same clock the node
    takes from the DDS source timestamp. Chunks are decoded straight from their CDR bytes, without copies.
    """
    with BagReader(bag_path, recover=recover) as reader:
        for item in reader.messages(topics=[topic], deserialize=False, views=True):
            try:
                chunk = decode_float32_multi_array(item.data)
            except ValueError as error:
                raise BagError(f"{bag_path}: message at {item.log_time_ns} ns on {item.topic}: {error}") from None
            yield chunk.data, item.publish_time_ns, chunk.dims, chunk.data_offset


def replay_offline(bag_path: str | Path, output_path: str | Path, config: MonitorConfig | None = None, *,
                   topic: str = VIBRATION_TOPIC, csv_path: str | Path | None = None,
                   recover: bool = False, overwrite: bool = False, parallel: bool | None = None) -> ReplaySummary:
    """Run a bag's vibration chunks through :class:`MonitorPipeline` and write the outputs to a new bag.

    Parameters
    ----------
    bag_path : path
        Input recording (bag directory or ``.mcap`` file) with ``std_msgs/msg/Float32MultiArray`` on ``topic``.
    output_path : path
        Output bag directory: the node's topics, each message logged at its window's end time.
    config : MonitorConfig, optional
        Pipeline configuration (default: the parameter table's defaults).
    csv_path : path, optional
        Also write the per-window CSV summary there.
    recover : bool
        Read the intact part of a damaged input instead of failing.
    parallel : bool, optional
        Analyse windows in a second process as well (:mod:`frictiondamper_ros.prefetch`; the output is the same
        byte for byte). Default: when more than one CPU is available.

    Returns
    -------
    ReplaySummary
        The same summary :func:`summarise` gives for the output bag (and for a live recording).

    Notes
    -----
    Chunks are taken as :func:`vibration_chunks` gives them.
    """
    config = config or MonitorConfig()
    if parallel is None:
        parallel = cpus_available() > 1
    hardware_id = "/" + topic.lstrip("/")  # as the node names the resolved topic it listens to
    records: list[DiagnosticRecord] = []

    def chunks() -> Iterator[Chunk]:
        return vibration_chunks(bag_path, topic, recover=recover)

    with collector_paused(), PrefetchingPipeline(config, chunks, parallel) as pipeline, \
            BagWriter(output_path, overwrite=overwrite) as writer:
        for name, type_name in OUTPUT_TYPES.items():
            writer.add_topic(name, type_name)
        for data, time_ns, dims, data_offset in chunks():
            for result in pipeline.process_chunk(data, time_ns, dims, data_offset):
                values = result.key_values()
                for name, payload in output_payloads(result, hardware_id, values):
                    writer.write(name, payload, result.stamp_ns, result.stamp_ns)
                records.append(record_of(result, values))
    if csv_path is not None:
        write_csv(records, csv_path)
    return summarise(records)
