"""Offline analysis of one recording: its inputs through a monitor session, in one process.

The session (:class:`~frictiondamper_ros.monitor.session.MonitorSession`) is the very object the live node runs,
every stage of it, so an offline output bag holds what the node would have published: this module only reads the
bag, feeds the session and writes its records.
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

import contextlib
import logging
from collections.abc import Iterator
from dataclasses import dataclass, field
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
from frictiondamper_ros.bag import cdr
from frictiondamper_ros.bag.cdr import decode_float32_multi_array
from frictiondamper_ros.bag.reader import BagError, BagMessage, BagReader, Salvage
from frictiondamper_ros.bag.writer import BagWriter
from frictiondamper_ros.errors import InputError
from frictiondamper_ros.monitor import MonitorConfig
from frictiondamper_ros.monitor.config import SPECS
from frictiondamper_ros.monitor.layout import Dimension
from frictiondamper_ros.monitor.recorded_parameters import (
    CHANGES_KEY,
    PARAMETERS_KEY,
    ParameterChange,
    RecordedParameters,
)
from frictiondamper_ros.monitor.session import LogEvent, MonitorSession, SessionStep
from frictiondamper_ros.monitor.topics import (
    APPLIED_NORMAL_FORCE_TOPIC,
    NODE_NAME,
    OUTPUT_TYPES,
    PARAMETER_EVENTS_TOPIC,
    VIBRATION_TOPIC,
    qualified,
)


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
    config : MonitorConfig or None
        The configuration at the end of the recording (after its recorded parameter changes).
    events : tuple of LogEvent
        What the session logged (squeal detected, command raised, squeal suppressed, ignored inputs), in order.
    parameters_recorded : bool
        The analysis ran on the monitor parameters the recording carries (not on a given configuration).
    """

    bag: Path
    start_time_ns: int | None
    summary: ReplaySummary
    records: tuple[DiagnosticRecord, ...]
    output: Path | None
    end_time_ns: int | None = None
    salvage: Salvage | None = None
    config: MonitorConfig | None = None
    events: tuple[LogEvent, ...] = ()
    parameters_recorded: bool = False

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
        yield _chunk(reader, item)


def _chunk(reader: BagReader, item: BagMessage) -> Chunk:
    try:
        chunk = decode_float32_multi_array(item.data)
    except ValueError as error:
        raise BagError(f"{reader.path}: message at {item.log_time_ns} ns on {item.topic}: {error}") from None
    return Chunk(chunk.data, item.publish_time_ns, chunk.dims, chunk.data_offset)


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


def analyse_recording(bag: str | Path, config: MonitorConfig | None = None, *, output: str | Path | None = None,
                      csv_path: str | Path | None = None, topic: str = VIBRATION_TOPIC, recover: bool = False,
                      overwrite: bool = False, use_recorded_parameters: bool = True) -> RecordingAnalysis:
    """Run a recording through a :class:`~frictiondamper_ros.monitor.session.MonitorSession`, in this process.

    The session gets the recording's inputs in log-time order, as the node got them: the vibration chunks, the
    recorded ``damper/applied_normal_force`` (the model's force from then on) and the monitor's parameter changes
    the recording carries (:mod:`frictiondamper_ros.monitor.recorded_parameters`), so a recording made with control
    on replays to the commands the node sent.

    Parameters
    ----------
    bag : path
        The recording (bag directory or ``.mcap`` file) with ``std_msgs/msg/Float32MultiArray`` on ``topic``.
    config : MonitorConfig, optional
        The start-up configuration (default: the monitor parameters the recording carries, else the parameter
        table's defaults). The recorded parameter changes apply on top of either.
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
    use_recorded_parameters : bool
        Use the monitor parameters and changes the recording carries (False: ``config`` or the defaults alone).

    Raises
    ------
    NoVibrationTopicError, NothingToAnalyseError
        If there is nothing to analyse (no output is created).
    BagError
        If the recording cannot be read (or is damaged, without ``recover``), or its recorded parameters are
        invalid; no output is left behind.
    BagWriterError
        If the output bag cannot be written (:class:`~frictiondamper_ros.bag.writer.BagExistsError`: it exists).
    """
    with BagReader(bag, recover=recover) as reader:
        stored_topic = vibration_topic(reader, topic)
        recorded = recorded_parameters(reader) if use_recorded_parameters else None
        parameters = (config or (recorded.config() if recorded is not None else MonitorConfig())).to_parameters()
        salvage = reader.salvage
        custom = recording_marking({} if salvage is None else partial_marking({}, str(salvage)), reader.start_time_ns)
        writer = BagWriter(output, overwrite=overwrite, staged=True, custom_data=custom) \
            if output is not None else None
        try:
            replay = _replay(reader, stored_topic, parameters, recorded.changes if recorded is not None else (),
                             writer)
        except BaseException:
            if writer is not None:
                writer.abort()
            raise
        start_time_ns, end_time_ns = reader.start_time_ns, reader.end_time_ns
    if csv_path is not None:
        try:
            _write_csv_whole(replay.records, Path(csv_path))
        except BaseException:
            if writer is not None:
                writer.abort()
            raise
    if writer is not None:
        writer.close()
    return RecordingAnalysis(Path(bag), start_time_ns, summarise(replay.records), tuple(replay.records),
                             Path(output) if output is not None else None, end_time_ns, salvage,
                             replay.config, tuple(replay.events), recorded is not None and config is None)


def recorded_parameters(reader: BagReader) -> RecordedParameters | None:
    """The monitor parameters a recording carries in its ``custom_data`` (None: none).

    Raises
    ------
    BagError
        If they are malformed or invalid (the message names the entry and the rule).
    """
    try:
        return RecordedParameters.from_custom_data(reader.custom_data)
    except ValueError as error:
        raise BagError(f"{reader.path}: recorded monitor parameters: {error}") from None


def recorded_parameter_entries(bag: str | Path) -> dict[str, str]:
    """The ``custom_data`` entries that carry a recording's monitor parameters, as text (for a fleet's analysis
    key: a recording re-parameterised is analysed again); empty when it carries none or cannot be read."""
    try:
        with BagReader(bag, recover=True) as reader:
            custom = reader.custom_data
    except BagError:
        return {}
    return {key: custom[key] for key in (PARAMETERS_KEY, CHANGES_KEY) if key in custom}


@dataclass
class _Replay:
    """What :func:`_replay` collected: the window records, the log events, the last configuration."""

    config: MonitorConfig
    records: list[DiagnosticRecord] = field(default_factory=list)
    events: list[LogEvent] = field(default_factory=list)


def _replay(reader: BagReader, stored_topic: str, parameters: dict, changes: tuple[ParameterChange, ...],
            writer: BagWriter | None) -> _Replay:
    """Feed the recording to a :class:`MonitorSession` in log-time order: its vibration chunks, the applied normal
    force, the parameter changes; write the session's records to ``writer``."""
    config = MonitorConfig.from_parameters(parameters)
    with contextlib.closing(vibration_chunks(reader, stored_topic)) as chunks:
        first = next(chunks, None)
    session = MonitorSession(config, start_ns=first.time_ns if first is not None else 0)
    replay = _Replay(config)
    output_topics = {name: qualified(name) for name in OUTPUT_TYPES}  # each output's stored name, once
    if writer is not None:
        for name, type_name in OUTPUT_TYPES.items():
            writer.add_topic(output_topics[name], type_name)

    def take(step: SessionStep) -> None:
        if writer is not None:
            for record in step.records:
                writer.write(output_topics[record.topic], record.payload, record.stamp_ns, record.stamp_ns)
        replay.records.extend(record_of(outcome.result, list(outcome.key_values)) for outcome in step.outcomes)
        replay.events.extend(step.events)

    last_ns = None
    for item in _inputs(reader, stored_topic, changes):
        if isinstance(item, ParameterChange):
            parameters = {**parameters, **item.values}
            take(session.reconfigure(_changed_config(reader, parameters, item), item.log_time_ns))
        elif isinstance(item, Chunk):
            take(session.advance(item.time_ns))
            take(session.process_chunk(item.samples, item.time_ns, item.dims, item.data_offset))
            last_ns = item.time_ns
        else:
            _apply_force(session, item, replay.events)
    if last_ns is not None:
        take(session.finish(last_ns))
    replay.config = session.config
    return replay


def _inputs(reader: BagReader, stored_topic: str, changes: tuple[ParameterChange, ...]
            ) -> Iterator[Chunk | ParameterChange | BagMessage]:
    """The session's inputs in log-time order: chunks, applied-force messages, and the parameter changes (a change
    at the log time of a message comes before it): the metadata's, or else the monitor's recorded
    ``/parameter_events`` (a recording made with ``ros2 bag record -a``), each at its log time."""
    pending = list(changes)
    force_topic = qualified(APPLIED_NORMAL_FORCE_TOPIC)
    wanted = [force_topic] + ([] if changes else [PARAMETER_EVENTS_TOPIC])
    topics = [stored_topic, *(topic for topic in wanted if topic in reader.topics)]
    for item in reader.messages(topics=topics, deserialize=False):
        while pending and pending[0].log_time_ns <= item.log_time_ns:
            yield pending.pop(0)
        if item.topic == stored_topic:
            yield _chunk(reader, item)
        elif item.topic == PARAMETER_EVENTS_TOPIC:
            yield from _monitor_change(reader, item)
        else:
            yield item
    yield from pending


def _monitor_change(reader: BagReader, item: BagMessage) -> Iterator[ParameterChange]:
    """The monitor's parameter values a recorded ``/parameter_events`` message sets (those of another node: none)."""
    try:
        event = cdr.decode_parameter_event(item.data)
    except ValueError as error:
        raise BagError(f"{reader.path}: message at {item.log_time_ns} ns on {item.topic}: {error}") from None
    if event.node.rsplit("/", 1)[-1] != NODE_NAME:
        return
    values = {name: value for name, value in (*event.new_parameters, *event.changed_parameters) if name in SPECS}
    if values:
        yield ParameterChange(item.log_time_ns, values)


def _changed_config(reader: BagReader, parameters: dict, change: ParameterChange) -> MonitorConfig:
    try:
        return MonitorConfig.from_parameters(parameters)
    except ValueError as error:
        raise BagError(f"{reader.path}: the recorded parameter change at {change.log_time_ns} ns cannot be "
                       f"applied: {error}") from None


def _apply_force(session: MonitorSession, item: BagMessage, events: list[LogEvent]) -> None:
    """A recorded ``damper/applied_normal_force``: the model's force from now on, as the node takes it."""
    try:
        session.apply_normal_force(cdr.decode_float64(item.data))
    except ValueError as error:  # the node ignores it with a warning, and so does the replay
        events.append(LogEvent(logging.WARNING, f"{item.topic} ignored: {error}", item.log_time_ns, repeats=True))
