"""Fleet results as a Parquet dataset (pyarrow): one windows file per recording, and a summary table.

Layout of a results directory ``OUT``::

    OUT/recordings.parquet          one row per recording of the last run (SUMMARY_SCHEMA), failures included
    OUT/windows/<identifier>.parquet one row per analysis window of one recording (WINDOW_SCHEMA)
    OUT/bags/<identifier>/          the monitor's output bag of each recording (with ``--bags``)

Every file is written under a hidden temporary name and renamed into place, so a reader (or an interrupted run)
only ever sees complete files; readers of ``OUT/windows/`` as a dataset (pandas, polars, ``pyarrow.dataset``)
skip hidden files. The windows file carries its analysis key and its recording's summary row in the Parquet
key-value metadata, which is how a later run recognises work already done without reading the rows.

The window rows are the monitor's ``/diagnostics`` numbers (:class:`~frictiondamper_ros.analysis.DiagnosticRecord`):
what the node publishes and ``frictiondamper analyse -o`` writes, at the precision it publishes them. Columns are
snake case with the unit as a suffix (``power_w``); each field's metadata holds its unit and diagnostics key.
"""

from __future__ import annotations

import json
import math
import os
import uuid
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from frictiondamper_ros.analysis.diagnostics import DiagnosticRecord, ReplaySummary
from frictiondamper_ros.monitor import record_keys as keys

SUMMARY_FILE = "recordings.parquet"
WINDOWS_FOLDER = "windows"
BAGS_FOLDER = "bags"
KEY_METADATA = b"frictiondamper.key"
SUMMARY_METADATA = b"frictiondamper.summary"

#: Floating-point window columns: (column, diagnostics key, unit). mode0 is the strongest wheel mode.
WINDOW_NUMBERS: tuple[tuple[str, str, str], ...] = (
    ("tonality_db", keys.TONALITY, "dB"),
    ("noise_std", keys.NOISE_STD, "measured quantity"),
    *((f"mode{m}_{column}", keys.mode_key(m, key), unit) for m in (0, 1) for column, key, unit in (
        ("frequency_hz", keys.FREQUENCY, "Hz"),
        ("frequency_std_hz", keys.FREQUENCY_STD, "Hz"),
        ("amplitude", keys.AMPLITUDE, "measured quantity"),
        ("amplitude_std", keys.AMPLITUDE_STD, "measured quantity"),
        ("displacement_amplitude_m", keys.DISPLACEMENT_AMPLITUDE, "m"),
        ("displacement_amplitude_std_m", keys.DISPLACEMENT_AMPLITUDE_STD, "m"),
        ("snr_db", keys.SNR, "dB"),
    )),
    ("normalized_friction", keys.NORMALIZED_FRICTION, "1"),  # f_s
    ("frequency_ratio", keys.FREQUENCY_RATIO, "1"),  # r
    ("damping_ratio", keys.DAMPING_RATIO, "1"),  # zeta
    ("friction_ratio", keys.FRICTION_RATIO, "1"),  # gamma
    ("normalized_energy", keys.NORMALIZED_ENERGY, "1"),  # e_d
    ("energy_per_cycle_j", keys.ENERGY_PER_CYCLE, "J"),
    ("energy_per_cycle_std_j", keys.ENERGY_PER_CYCLE_STD, "J"),
    ("power_w", keys.POWER, "W"),
    ("power_std_w", keys.POWER_STD, "W"),
    ("optimal_normal_force_n", keys.OPTIMAL_NORMAL_FORCE, "N"),
    ("optimal_normal_force_std_n", keys.OPTIMAL_NORMAL_FORCE_STD, "N"),
    ("max_power_w", keys.MAX_POWER, "W"),
    ("max_power_std_w", keys.MAX_POWER_STD, "W"),
    ("full_stick_normal_force_n", keys.FULL_STICK_NORMAL_FORCE, "N"),
    ("sliding_onset_normal_force_n", keys.SLIDING_ONSET_NORMAL_FORCE, "N"),
)
#: Integer window columns (the stream counters when the window was reported): (column, diagnostics key).
WINDOW_COUNTERS = (("dropped_chunks", keys.DROPPED_CHUNKS), ("gaps", keys.GAPS),
                   ("stream_restarts", keys.STREAM_RESTARTS))


def _field(name: str, kind: pa.DataType, unit: str = "", key: str = "", nullable: bool = True) -> pa.Field:
    metadata = {k: v for k, v in (("unit", unit), ("diagnostics_key", key)) if v}
    return pa.field(name, kind, nullable=nullable, metadata=metadata or None)


WINDOW_SCHEMA = pa.schema([
    _field("recording", pa.string(), nullable=False),
    _field("topic", pa.string(), nullable=False),
    _field("stamp", pa.timestamp("ns", tz="UTC"), nullable=False),  # end of the window (its last sample)
    _field("time_s", pa.float64(), "s", nullable=False),  # stamp since the recording's first message
    _field("kind", pa.string(), key="kind", nullable=False),  # "window", or "chunk" for a rejected chunk
    _field("level", pa.int8(), nullable=False),  # 0 OK, 1 WARN (squeal), 2 ERROR
    _field("squeal", pa.bool_(), key="squeal", nullable=False),
    _field("unresolved", pa.bool_(), key="unresolved"),
    _field("regime", pa.string(), key="regime"),
    *(_field(column, pa.float64(), unit, key) for column, key, unit in WINDOW_NUMBERS),
    *(_field(column, pa.int64(), key=key) for column, key in WINDOW_COUNTERS),
    _field("message", pa.string(), nullable=False),
])

INTERVAL_TYPE = pa.struct([
    ("start_s", pa.float64()), ("end_s", pa.float64()), ("windows", pa.int64()), ("frequency_hz", pa.float64()),
    ("displacement_amplitude_m", pa.float64()), ("power_w", pa.float64()), ("optimal_normal_force_n", pa.float64()),
    ("max_power_w", pa.float64()), ("regime", pa.string()),
])

SUMMARY_SCHEMA = pa.schema([
    _field("recording", pa.string(), nullable=False),
    _field("path", pa.string(), nullable=False),
    # "analysed", "unanalysable" (no window could be analysed: error says why), "skipped" (analysed before, same key)
    # or "failed" (not read: error says why)
    _field("status", pa.string(), nullable=False),
    _field("error", pa.string()),
    _field("partial", pa.bool_()),  # only the intact part of a damaged recording was analysed (with --recover)
    _field("salvage", pa.string()),  # what was read and lost of a partial one
    _field("key", pa.string()),
    _field("start_time", pa.timestamp("ns", tz="UTC")),
    _field("duration_s", pa.float64(), "s"),
    _field("windows", pa.int64()),
    _field("quiet_windows", pa.int64()),
    _field("squeal_windows", pa.int64()),
    _field("rejected_windows", pa.int64()),
    _field("dropped_chunks", pa.int64()),
    _field("gaps", pa.int64()),
    _field("squeal_fraction", pa.float64(), "1"),
    _field("squeal_interval_count", pa.int64()),
    _field("squeal_intervals", pa.list_(INTERVAL_TYPE)),
    _field("dominant_frequencies_hz", pa.list_(pa.float64()), "Hz"),
    _field("power_median_w", pa.float64(), "W"),
    _field("power_p95_w", pa.float64(), "W"),
    _field("optimal_normal_force_median_n", pa.float64(), "N"),
    _field("optimal_normal_force_p95_n", pa.float64(), "N"),
    _field("windows_file", pa.string()),  # relative to the results directory
    _field("output_bag", pa.string()),  # relative to the results directory, with --bags
    _field("analysis_s", pa.float64(), "s"),  # wall time the worker spent on it
    _field("package_version", pa.string()),
])


def _number(values: Mapping[str, str], key: str) -> float | None:
    text = values.get(key)
    if text is None:
        return None
    number = float(text)
    return number if math.isfinite(number) else None


def window_table(records: Sequence[DiagnosticRecord], recording: str, topic: str, origin_ns: int) -> pa.Table:
    """The rows of :data:`WINDOW_SCHEMA` for one recording's ``/diagnostics`` records (times from ``origin_ns``)."""
    columns: dict[str, list[Any]] = {
        "recording": [recording] * len(records),
        "topic": [topic] * len(records),
        "stamp": [r.stamp_ns for r in records],
        "time_s": [(r.stamp_ns - origin_ns) / 1e9 for r in records],
        "kind": [r.values.get("kind", "window") for r in records],
        "level": [r.level for r in records],
        "squeal": [r.values.get("squeal") == "true" for r in records],
        "unresolved": [None if "unresolved" not in r.values else r.values["unresolved"] == "true" for r in records],
        "regime": [r.values.get("regime") for r in records],
        "message": [r.message for r in records],
    }
    for column, key, _ in WINDOW_NUMBERS:
        columns[column] = [_number(r.values, key) for r in records]
    for column, key in WINDOW_COUNTERS:
        columns[column] = [int(r.values[key]) if key in r.values else None for r in records]
    return pa.Table.from_pydict({name: columns[name] for name in WINDOW_SCHEMA.names}, schema=WINDOW_SCHEMA)


def dominant_frequencies(frequencies: Iterable[float], *, tolerance: float = 0.01, share: float = 0.05,
                         limit: int = 3) -> list[float]:
    """The squealing modes' frequencies [Hz]: the medians of clusters of ``frequencies`` (neighbours closer than
    ``tolerance`` relative, at least 1 Hz) holding at least ``share`` of them (and two), most first, at most
    ``limit``."""
    ordered = np.sort(np.asarray([f for f in frequencies if f is not None and math.isfinite(f)], dtype=float))
    if ordered.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(ordered) > np.maximum(tolerance * ordered[:-1], 1.0)) + 1
    clusters = sorted(np.split(ordered, breaks), key=len, reverse=True)
    least = max(2, share * ordered.size)
    return [float(np.median(cluster)) for cluster in clusters[:limit] if cluster.size >= least]


def _percentile(values: Sequence[float | None], q: float) -> float | None:
    finite = [v for v in values if v is not None and math.isfinite(v)]
    return float(np.percentile(finite, q)) if finite else None


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def summary_row(*, recording: str, path: str, key: str, summary: ReplaySummary, windows: pa.Table,
                start_time_ns: int | None, end_time_ns: int | None, windows_file: str, output_bag: str | None,
                analysis_s: float, version: str, salvage: str | None = None) -> dict[str, Any]:
    """One analysed recording's row of :data:`SUMMARY_SCHEMA` (JSON-ready: times as ns integers, no NaN): status
    ``unanalysable`` (the reason in ``error``, no squeal fraction) when no window could be analysed, ``partial``
    with the ``salvage`` text for the intact part of a damaged recording."""
    origin = start_time_ns or 0
    analysed = windows.filter(pc.equal(windows["kind"], "window"))
    predicted = analysed.filter(pc.and_(analysed["squeal"], pc.is_valid(analysed["power_w"])))
    power = predicted["power_w"].to_pylist()
    force = predicted["optimal_normal_force_n"].to_pylist()
    squeal_windows = summary.levels.get(1, 0)
    return {
        "recording": recording, "path": path, "status": "unanalysable" if summary.unanalysable else "analysed",
        "error": summary.verdict() if summary.unanalysable else None, "partial": salvage is not None,
        "salvage": salvage, "key": key,
        "start_time": start_time_ns,
        "duration_s": None if start_time_ns is None or end_time_ns is None else (end_time_ns - start_time_ns) / 1e9,
        "windows": summary.windows, "quiet_windows": summary.levels.get(0, 0), "squeal_windows": squeal_windows,
        "rejected_windows": summary.levels.get(2, 0), "dropped_chunks": summary.dropped_chunks, "gaps": summary.gaps,
        "squeal_fraction": None if summary.unanalysable else squeal_windows / summary.windows,
        "squeal_interval_count": len(summary.intervals),
        "squeal_intervals": [
            {"start_s": (i.start_ns - origin) / 1e9, "end_s": (i.end_ns - origin) / 1e9, "windows": i.windows,
             "frequency_hz": _finite(i.frequency), "displacement_amplitude_m": _finite(i.displacement_amplitude),
             "power_w": _finite(i.power), "optimal_normal_force_n": _finite(i.optimal_normal_force),
             "max_power_w": _finite(i.max_power), "regime": i.regime}
            for i in summary.intervals
        ],
        "dominant_frequencies_hz": dominant_frequencies(
            predicted["mode0_frequency_hz"].to_pylist() + predicted["mode1_frequency_hz"].to_pylist()),
        "power_median_w": _percentile(power, 50), "power_p95_w": _percentile(power, 95),
        "optimal_normal_force_median_n": _percentile(force, 50), "optimal_normal_force_p95_n": _percentile(force, 95),
        "windows_file": windows_file, "output_bag": output_bag, "analysis_s": analysis_s, "package_version": version,
    }


def failure_row(*, recording: str, path: str, error: str, key: str | None = None, analysis_s: float | None = None,
                version: str = "") -> dict[str, Any]:
    """The summary row of a recording that could not be analysed (every number null, ``error`` set)."""
    row: dict[str, Any] = dict.fromkeys(SUMMARY_SCHEMA.names)
    row.update(recording=recording, path=path, status="failed", error=error, key=key, analysis_s=analysis_s,
               package_version=version or None, squeal_intervals=[], dominant_frequencies_hz=[])
    return row


def temporary_sibling(path: Path) -> Path:
    """A hidden, unique name next to ``path`` to write it under before renaming it into place."""
    return path.with_name(f".{path.name}.{uuid.uuid4().hex[:12]}.tmp")


def write_parquet(table: pa.Table, path: str | os.PathLike[str], metadata: Mapping[bytes, bytes] | None = None
                  ) -> Path:
    """Write ``table`` (with extra key-value ``metadata``) to ``path`` atomically: a temporary file, renamed."""
    path = Path(path)
    if metadata:
        table = table.replace_schema_metadata({**(table.schema.metadata or {}), **metadata})
    temporary = temporary_sibling(path)
    try:
        pq.write_table(table, temporary, compression="zstd")
        os.replace(temporary, path)
    finally:
        temporary.unlink(missing_ok=True)
    return path


def write_windows(path: Path, windows: pa.Table, key: str, row: Mapping[str, Any]) -> Path:
    """Write a recording's windows file, its analysis ``key`` and summary ``row`` in the file's metadata."""
    return write_parquet(windows, path, {KEY_METADATA: key.encode(),
                                         SUMMARY_METADATA: json.dumps(row, allow_nan=False).encode()})


def stored_summary(path: Path, key: str | None) -> dict[str, Any] | None:
    """The summary row stored in the windows file ``path`` if it holds the analysis ``key`` (or any key, if None),
    else None."""
    try:
        metadata = pq.read_schema(path).metadata or {}
    except (OSError, pa.ArrowException):
        return None
    if (key is not None and metadata.get(KEY_METADATA) != key.encode()) or SUMMARY_METADATA not in metadata:
        return None
    return json.loads(metadata[SUMMARY_METADATA])


def summary_table(rows: Sequence[Mapping[str, Any]]) -> pa.Table:
    """The rows as a :data:`SUMMARY_SCHEMA` table."""
    return pa.Table.from_pylist([dict(row) for row in rows], schema=SUMMARY_SCHEMA)


@dataclass(frozen=True)
class FleetResults:
    """A results directory read back: the summary table, and the squeal windows with a prediction of every
    analysed recording (columns :data:`FLEET_WINDOW_COLUMNS`)."""

    directory: Path
    summary: pa.Table
    squeal_windows: pa.Table

    def rows(self) -> list[dict[str, Any]]:
        """The summary rows as dicts (times as ns integers: Python's datetime has no nanoseconds)."""
        schema = pa.schema([field.with_type(pa.int64()) if pa.types.is_timestamp(field.type) else field
                            for field in self.summary.schema])
        return self.summary.cast(schema).to_pylist()

    def window_columns(self) -> dict[str, np.ndarray]:
        """The squeal windows' numeric columns as float arrays (NaN where null)."""
        return {name: self.squeal_windows[name].to_numpy(zero_copy_only=False).astype(float)
                for name in FLEET_WINDOW_COLUMNS if pa.types.is_floating(WINDOW_SCHEMA.field(name).type)}


#: The window columns the fleet report needs.
FLEET_WINDOW_COLUMNS = ("recording", "time_s", "mode0_frequency_hz", "mode1_frequency_hz", "power_w",
                        "optimal_normal_force_n", "regime")


def is_results_directory(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a fleet results directory (it holds :data:`SUMMARY_FILE`)."""
    return (Path(path) / SUMMARY_FILE).is_file()


def read_results(directory: str | os.PathLike[str]) -> FleetResults:
    """Read a results directory: ``recordings.parquet`` and, from the windows files it lists, the squeal windows
    that carry a damper prediction."""
    import pyarrow.dataset as ds

    directory = Path(directory)
    summary = pq.read_table(directory / SUMMARY_FILE)
    files = [str(directory / name) for name in summary["windows_file"].to_pylist() if name]
    schema = WINDOW_SCHEMA
    if files:
        dataset = ds.dataset(files, schema=schema, format="parquet")
        windows = dataset.to_table(columns=list(FLEET_WINDOW_COLUMNS),
                                   filter=(ds.field("kind") == "window") & ds.field("squeal")
                                   & ds.field("power_w").is_valid())
    else:
        windows = schema.empty_table().select(list(FLEET_WINDOW_COLUMNS))
    return FleetResults(directory, summary, windows)
