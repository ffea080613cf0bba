"""Offline analysis of one recording: its vibration chunks through the monitor pipeline, in one process.

The pipeline is the very object the live node runs, and the outputs are encoded by the same functions
(:mod:`frictiondamper_ros.monitor.outputs`), so an offline output bag holds what the node would have published.
:func:`analyse_recording` is a plain function of a bag and a configuration: a worker analysing a fleet of
recordings calls it once per recording (parallelism is across recordings, never inside one).

What it refuses and what it marks:

- **Nothing to analyse is an error**, raised before any output is created: no vibration topic
  (:class:`NoVibrationTopicError`, naming the topics the bag has), no message on it, or none salvaged from a
  damaged recording (:class:`NothingToAnalyseError`).
- **Damage is always said.** Without ``recover`` a damaged recording raises :class:`BagError`. With it, the intact
  part is analysed and the result is *partial*: :attr:`RecordingAnalysis.salvage` says what was read and lost,
  :meth:`RecordingAnalysis.format` leads with it, and the output bag's ``custom_data`` holds
  ``frictiondamper.partial: "true"`` and the reason (:func:`~frictiondamper_ros.analysis.diagnostics.partial_reason`
  reads it back; ``frictiondamper report`` refuses such a bag without ``--partial``).
- **Outputs are complete or absent.** The output bag is staged (written under a hidden name and named only when
  finished) and the CSV written to a temporary name and renamed: a run that fails midway leaves neither, and an
  existing output it was to replace stays as it was.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np

from frictiondamper_ros.analysis.diagnostics import (
    DiagnosticRecord,
    ReplaySummary,
    partial_marking,
    record_of,
    recording_marking,
    summarise,
    write_csv,
)
from frictiondamper_ros.bag.cdr import decode_float32_multi_array
from frictiondamper_ros.bag.reader import BagError, BagReader, Salvage
from frictiondamper_ros.bag.writer import BagWriter
from frictiondamper_ros.errors import InputError
from frictiondamper_ros.monitor import MonitorConfig, MonitorPipeline
from frictiondamper_ros.monitor.growth import GrowthTracker
from frictiondamper_ros.monitor.layout import Dimension
from frictiondamper_ros.monitor.outputs import StatusIdentity, output_payloads, period_status_payload, status_identity
from frictiondamper_ros.monitor.status import PeriodicStatus
from frictiondamper_ros.monitor.topics import DIAGNOSTICS_TOPIC, OUTPUT_TYPES, VIBRATION_TOPIC, qualified


class NothingToAnalyseError(BagError):
    """A recording holds no vibration chunk to analyse: no message on the topic, or none salvaged."""


class NoVibrationTopicError(NothingToAnalyseError, InputError):
    """A recording has no vibration topic; :attr:`topics` are the topics it has (name -> type)."""

    def __init__(self, message: str, topics: dict[str, str]) -> None:
        super().__init__(message)
        self.topics = topics


class Chunk(NamedTuple):
    """One vibration chunk, in the order of :meth:`MonitorPipeline.process_chunk`'s arguments."""

    samples: np.ndarray  # the flat Float32MultiArray buffer (a read-only view of the message)
    time_ns: int  # the instant of its last sample: the recorded publish (source) time
    dims: tuple[Dimension, ...]  # layout.dim, outermost first
    data_offset: int  # layout.data_offset


@dataclass(frozen=True)
class RecordingAnalysis:
    """What :func:`analyse_recording` found in one recording.

    Attributes
    ----------
    bag : Path
        The recording analysed.
    start_time_ns : int
        Its first log time [ns since the epoch] (None without messages): the origin for bag-relative times.
    summary : ReplaySummary
        Windows by level, squeal intervals, stream counters (as :func:`summarise` gives for the output bag).
    records : tuple of DiagnosticRecord
        Every window's (and rejected chunk's) ``/diagnostics`` record, in order.
    output : Path or None
        The output bag, when one was written.
    end_time_ns : int or None
        Its last log time [ns since the epoch] (None without messages): with ``start_time_ns``, its duration.
    salvage : Salvage or None
        For a damaged recording read with ``recover``: what was read and lost, and where; None for a whole one.
    """

    bag: Path
    start_time_ns: int | None
    summary: ReplaySummary
    records: tuple[DiagnosticRecord, ...]
    output: Path | None
    end_time_ns: int | None = None
    salvage: Salvage | None = None

    @property
    def partial(self) -> bool:
        """Only the intact part of a damaged recording was analysed."""
        return self.salvage is not None

    def format(self) -> str:
        """The summary (times from the start of the recording), after a ``PARTIAL`` line for a partial one."""
        text = self.summary.format(origin_ns=self.start_time_ns)
        return text if self.salvage is None else f"PARTIAL recording ({self.salvage})\n{text}"


def vibration_chunks(bag: BagReader | str | Path, topic: str = VIBRATION_TOPIC, *,
                     recover: bool = False) -> Iterator[Chunk]:
    """The ``Float32MultiArray`` chunks on ``topic`` of a recording (open, or a path to open with ``recover``),
    decoded straight from their CDR bytes.

    A chunk's time is its recorded publish (source) time, the instant of its last sample, the same clock the node
    takes from the DDS source timestamp.

    Raises
    ------
    BagError
        If a message on ``topic`` is not a CDR Float32MultiArray (or the file is damaged).
    """
    reader = bag if isinstance(bag, BagReader) else BagReader(bag, recover=recover)
    for item in reader.messages(topics=[topic], deserialize=False):
        try:
            chunk = decode_float32_multi_array(item.data)
        except ValueError as error:
            raise BagError(f"{reader.path}: message at {item.log_time_ns} ns on {item.topic}: {error}") from None
        yield Chunk(chunk.data, item.publish_time_ns, chunk.dims, chunk.data_offset)


def vibration_topic(reader: BagReader, topic: str = VIBRATION_TOPIC) -> str:
    """The stored name of ``topic`` in a recording (``vibration`` and ``/vibration`` are the same when only one
    is stored), checked to hold messages.

    Raises
    ------
    NoVibrationTopicError
        If the recording has no such topic (the message names the topics it has).
    NothingToAnalyseError
        If a damaged recording read with ``recover`` has nothing salvageable at all, or the topic has no
        message (in the intact part, for a damaged recording read with ``recover``).
    """
    topics = reader.topics
    other = topic[1:] if topic.startswith("/") else "/" + topic
    name = topic if topic in topics else other if other in topics else None
    if name is None and reader.salvage is not None and reader.message_count == 0:
        raise NothingToAnalyseError(f"{reader.path}: nothing salvageable ({reader.salvage})")
    if name is None:
        have = ", ".join(f"{info.name} ({info.type_name or 'no schema'})" for info in topics.values())
        raise NoVibrationTopicError(f"{reader.path}: no topic /{topic.lstrip('/')} to analyse; the bag has "
                                    f"{have or 'no topics'}", {n: info.type_name for n, info in topics.items()})
    if topics[name].message_count == 0:
        salvage = reader.salvage
        if salvage is not None:
            raise NothingToAnalyseError(f"{reader.path}: nothing on {name} salvaged ({salvage})")
        raise NothingToAnalyseError(f"{reader.path}: no messages on {name} to analyse")
    return name


def _write_csv_whole(records: list[DiagnosticRecord], path: Path) -> None:
    """The CSV under a temporary name in the same directory, renamed once complete."""
    temporary = path.with_name(f".{path.name}.partial")
    try:
        write_csv(records, temporary)
        temporary.replace(path)
    finally:
        temporary.unlink(missing_ok=True)


class PeriodWriter:
    """Writes the ``/diagnostics`` summary of each period of recording time, as the node's timer does live."""

    def __init__(self, writer: BagWriter, identity: StatusIdentity, period_s: float) -> None:
        self._writer, self._identity, self._period_ns = writer, identity, round(period_s * 1e9)
        self._status: PeriodicStatus | None = None
        self._period_end_ns = 0

    def advance(self, now_ns: int) -> PeriodicStatus:
        """Close every period that ended by ``now_ns``; returns the status collecting the current one."""
        if self._status is None:
            self._status, self._period_end_ns = PeriodicStatus(now_ns), now_ns + self._period_ns
        while now_ns >= self._period_end_ns:
            self._write(self._period_end_ns)
            self._period_end_ns += self._period_ns
        return self._status

    def close(self, now_ns: int) -> None:
        """Write the last, partial period, ending at ``now_ns``."""
        if self._status is not None and now_ns > self._period_end_ns - self._period_ns:
            self._write(now_ns)

    def _write(self, end_ns: int) -> None:
        status = self._status.close_period(end_ns)
        self._writer.write(DIAGNOSTICS_TOPIC, period_status_payload(status, self._identity), end_ns, end_ns)


def analyse_recording(bag: str | Path, config: MonitorConfig | None = None, *, output: str | Path | None = None,
                      csv_path: str | Path | None = None, topic: str = VIBRATION_TOPIC, recover: bool = False,
                      overwrite: bool = False) -> RecordingAnalysis:
    """Run a recording's vibration chunks through :class:`MonitorPipeline`, in this process.

    Parameters
    ----------
    bag : path
        The recording (bag directory or ``.mcap`` file) with ``std_msgs/msg/Float32MultiArray`` on ``topic``.
    config : MonitorConfig, optional
        Pipeline configuration (default: the parameter table's defaults).
    output : path, optional
        Write the node's output topics to this bag directory, each message logged at its window's end time.
    csv_path : path, optional
        Also write the per-window CSV summary there.
    topic : str
        The vibration topic (default the node's).
    recover : bool
        Read the intact part of a damaged recording instead of failing; the analysis is then partial (see
        the module docstring).
    overwrite : bool
        Replace an existing output bag (once the new one is complete).

    Raises
    ------
    NoVibrationTopicError, NothingToAnalyseError
        If there is nothing to analyse (no output is created).
    BagError
        If the recording cannot be read (or is damaged, without ``recover``); no output is left behind.
    BagWriterError
        If the output bag cannot be written (:class:`~frictiondamper_ros.bag.writer.BagExistsError`: it exists).
    """
    config = config or MonitorConfig()
    pipeline = MonitorPipeline(config)
    growth = GrowthTracker(config.growth_windows)
    identity = status_identity(hardware_id=config.hardware_id)
    records: list[DiagnosticRecord] = []
    with BagReader(bag, recover=recover) as reader:
        stored_topic = vibration_topic(reader, topic)
        salvage = reader.salvage
        custom = recording_marking({} if salvage is None else partial_marking({}, str(salvage)), reader.start_time_ns)
        writer = BagWriter(output, overwrite=overwrite, staged=True, custom_data=custom) \
            if output is not None else None
        periods = PeriodWriter(writer, identity, config.diagnostics_period) if writer is not None else None
        output_topics = {name: qualified(name) for name in OUTPUT_TYPES}  # each output's stored name, once
        try:
            if writer is not None:
                for name, type_name in OUTPUT_TYPES.items():
                    writer.add_topic(output_topics[name], type_name)
            chunk = None
            for chunk in vibration_chunks(reader, stored_topic):
                status = periods.advance(chunk.time_ns) if periods is not None else None
                for result in pipeline.process_chunk(chunk.samples, chunk.time_ns, chunk.dims, chunk.data_offset):
                    values = result.key_values()
                    rate = growth.observe(result)
                    if writer is not None:
                        for name, payload in output_payloads(result, identity, values, growth=rate):
                            writer.write(output_topics[name], payload, result.stamp_ns, result.stamp_ns)
                        status.add(result, chunk.time_ns)
                    records.append(record_of(result, values if rate is None else values + rate.key_values()))
                if status is not None:
                    status.note_data(chunk.time_ns)
            if periods is not None and chunk is not None:
                periods.close(chunk.time_ns)
        except BaseException:
            if writer is not None:
                writer.abort()
            raise
        start_time_ns, end_time_ns = reader.start_time_ns, reader.end_time_ns
    if csv_path is not None:
        try:
            _write_csv_whole(records, Path(csv_path))
        except BaseException:
            if writer is not None:
                writer.abort()
            raise
    if writer is not None:
        writer.close()
    return RecordingAnalysis(Path(bag), start_time_ns, summarise(records), tuple(records),
                             Path(output) if output is not None else None, end_time_ns, salvage)
