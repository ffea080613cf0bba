"""Offline analysis of one recording: its vibration chunks through the monitor pipeline, in one process.

The pipeline is the very object the live node runs, and the outputs are encoded by the same functions
(:mod:`frictiondamper_ros.monitor.outputs`), so an offline output bag holds what the node would have published.
:func:`analyse_recording` is a plain function of a bag and a configuration: a worker analysing a fleet of
recordings calls it once per recording (parallelism is across recordings, never inside one).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np

from frictiondamper_ros.analysis.diagnostics import DiagnosticRecord, ReplaySummary, record_of, summarise, write_csv
from frictiondamper_ros.bag.cdr import decode_float32_multi_array
from frictiondamper_ros.bag.reader import BagError, BagReader
from frictiondamper_ros.bag.writer import BagWriter
from frictiondamper_ros.monitor import MonitorConfig, MonitorPipeline
from frictiondamper_ros.monitor.growth import GrowthTracker
from frictiondamper_ros.monitor.layout import Dimension
from frictiondamper_ros.monitor.outputs import StatusIdentity, output_payloads, period_status_payload, status_identity
from frictiondamper_ros.monitor.status import PeriodicStatus
from frictiondamper_ros.monitor.topics import DIAGNOSTICS_TOPIC, OUTPUT_TYPES, VIBRATION_TOPIC, qualified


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
    """

    bag: Path
    start_time_ns: int | None
    summary: ReplaySummary
    records: tuple[DiagnosticRecord, ...]
    output: Path | None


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
        Read the intact part of a damaged recording instead of failing.
    overwrite : bool
        Replace an existing output bag.

    Raises
    ------
    BagError
        If the recording cannot be read; :class:`~frictiondamper_ros.bag.writer.BagWriterError` if the output
        bag cannot be written.
    """
    config = config or MonitorConfig()
    pipeline = MonitorPipeline(config)
    growth = GrowthTracker(config.growth_windows)
    identity = status_identity(hardware_id=config.hardware_id)
    records: list[DiagnosticRecord] = []
    with BagReader(bag, recover=recover) as reader:
        writer = BagWriter(output, overwrite=overwrite) if output is not None else None
        periods = PeriodWriter(writer, identity, config.diagnostics_period) if writer is not None else None
        try:
            if writer is not None:
                for name, type_name in OUTPUT_TYPES.items():
                    writer.add_topic(qualified(name), type_name)
            chunk = None
            for chunk in vibration_chunks(reader, topic):
                status = periods.advance(chunk.time_ns) if periods is not None else None
                for result in pipeline.process_chunk(chunk.samples, chunk.time_ns, chunk.dims, chunk.data_offset):
                    values = result.key_values()
                    rate = growth.observe(result)
                    if writer is not None:
                        for name, payload in output_payloads(result, identity, values, growth=rate):
                            writer.write(qualified(name), payload, result.stamp_ns, result.stamp_ns)
                        status.add(result, chunk.time_ns)
                    records.append(record_of(result, values if rate is None else values + rate.key_values()))
                if status is not None:
                    status.note_data(chunk.time_ns)
            if periods is not None and chunk is not None:
                periods.close(chunk.time_ns)
        finally:
            if writer is not None:
                writer.close()
        start_time_ns = reader.start_time_ns
    if csv_path is not None:
        write_csv(records, csv_path)
    return RecordingAnalysis(Path(bag), start_time_ns, summarise(records), tuple(records),
                             Path(output) if output is not None else None)
