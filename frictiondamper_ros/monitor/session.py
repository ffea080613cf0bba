"""One squeal monitor's whole chain, ROS-free: what the live node and offline analysis both run.

A :class:`MonitorSession` takes the monitor's inputs and returns what to publish, as stamped
:class:`Record`\\ s (topic, stamp, CDR payload), and what to log, as :class:`LogEvent`\\ s:

- :meth:`~MonitorSession.process_chunk`: one ``vibration`` chunk through every stage, in this order::

      stream checks → windows → tone estimate → detection → model     (MonitorPipeline, per window)
        → growth → [calibration] → control → episode log              (WindowStage, per result)
        → outputs                                                     (the window's records)

- :meth:`~MonitorSession.apply_normal_force`: the actuator's ``damper/applied_normal_force``;
- :meth:`~MonitorSession.reconfigure`: a new, validated configuration (a parameter change);
- :meth:`~MonitorSession.advance`: the session's clock reached ``now``; closes every ``diagnostics_period`` that
  ended by then into one ``/diagnostics`` record (:mod:`frictiondamper_ros.monitor.status`). The node calls it from
  its timer (node clock, so ``use_sim_time`` applies), offline analysis at each chunk (recording clock).

The adapters only convert: the node messages ↔ arrays and records → publications, offline analysis bag messages →
calls and records → bag messages. So a recording made with control on replays to the commands the node sent.

Where a stage plugs in
----------------------
The stages after the model are :class:`WindowStage` objects, run in the order of :attr:`MonitorSession.stages`
(:func:`window_stages`). Each gets a :class:`WindowContext` per result and may read the result and what earlier
stages found, replace ``context.result`` (say, re-evaluated with a calibrated damper), and add key/values to the
window record, extra outputs and log events. **Calibration** goes between growth and control: its slot is the
``calibration`` argument of :func:`window_stages` and of ``MonitorSession(config, calibration=stage)`` (a stage made
by default there runs in the node and in offline analysis alike, neither adapter changes); it sees the growth rate
(``context.growth``) and the applied force (``context.applied_force``), and control then acts on whatever result
it leaves. A stage's own output topic goes
in :data:`~frictiondamper_ros.monitor.topics.OUTPUT_TYPES`: the node then publishes it and offline analysis writes
it, as every other record.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from frictiondamper_ros.monitor.calibration import CalibrationWindowStage
from frictiondamper_ros.monitor.config import MonitorConfig
from frictiondamper_ros.monitor.control import ControlDecision, ForceController
from frictiondamper_ros.monitor.growth import GrowthRate, GrowthTracker
from frictiondamper_ros.monitor.layout import Dimension
from frictiondamper_ros.monitor.outputs import (
    StatusIdentity,
    output_payloads,
    period_status_payload,
    status_identity,
)
from frictiondamper_ros.monitor.pipeline import Level, MonitorPipeline, MonitorResult
from frictiondamper_ros.monitor.status import PeriodicStatus
from frictiondamper_ros.monitor.topics import DIAGNOSTICS_TOPIC

__all__ = [
    "ControlStage",
    "EpisodeLog",
    "GrowthStage",
    "LogEvent",
    "MonitorSession",
    "Record",
    "SessionStep",
    "WindowContext",
    "WindowOutcome",
    "WindowStage",
    "window_stages",
]

#: A clock jump ahead of more than this many periods (sim time starting) closes one period up to the new time and
#: restarts the schedule there, instead of a status for every period skipped.
MAX_PERIODS_PER_ADVANCE = 10


@dataclass(frozen=True)
class Record:
    """One message to publish: the topic as the node declares it (:mod:`~frictiondamper_ros.monitor.topics`), the
    time it is about [ns] (a window's end, a period's end; offline, its log time) and its CDR bytes."""

    topic: str
    stamp_ns: int
    payload: bytes


@dataclass(frozen=True)
class LogEvent:
    """A line for the log: ``level`` as in :mod:`logging` (INFO, WARNING), at ``stamp_ns`` of the session's
    clock. ``repeats`` events (a rejected window) are throttled by the node; the others come once per occasion."""

    level: int
    message: str
    stamp_ns: int
    repeats: bool = False


@dataclass(frozen=True)
class WindowOutcome:
    """One result as the stages left it, and every key/value of its window record (for CSV and summaries)."""

    result: MonitorResult
    key_values: tuple[tuple[str, str], ...]
    growth: GrowthRate | None = None
    control: ControlDecision | None = None


@dataclass(frozen=True)
class SessionStep:
    """What one call of the session produced: records to publish in order, the results, the log events."""

    records: tuple[Record, ...] = ()
    outcomes: tuple[WindowOutcome, ...] = ()
    events: tuple[LogEvent, ...] = ()


@dataclass
class WindowContext:
    """What the stages after the model know of one result, and what they add to it (see the module docstring).

    Attributes
    ----------
    result : MonitorResult
        The pipeline's result; a stage may replace it (``dataclasses.replace``), later stages see the new one.
    config : MonitorConfig
        The configuration in force (its ``normal_force`` is the applied force once one is measured).
    applied_force : float or None
        The last ``damper/applied_normal_force`` [N], None before the first.
    growth, control
        What the growth and control stages found (None: nothing for this result).
    key_values : list
        Key/values a stage adds to the window record, after the result's own.
    outputs : list
        (topic, CDR bytes) a stage adds, published before the window record.
    events : list of LogEvent
    """

    result: MonitorResult
    config: MonitorConfig
    applied_force: float | None = None
    growth: GrowthRate | None = None
    control: ControlDecision | None = None
    key_values: list[tuple[str, str]] = field(default_factory=list)
    outputs: list[tuple[str, bytes]] = field(default_factory=list)
    events: list[LogEvent] = field(default_factory=list)


class WindowStage(Protocol):
    """A stage after the model: called once per result, in :attr:`MonitorSession.stages` order."""

    def process(self, context: WindowContext) -> None:
        """Read ``context``, and add to it (or replace its result)."""

    def reconfigure(self, before: MonitorConfig, config: MonitorConfig, now_ns: int) -> list[LogEvent]:
        """Take a new configuration (``before``: the previous one); log events to report."""


class GrowthStage:
    """``squeal/growth_rate``: the slope of ln amplitude over the last squeal windows
    (:mod:`frictiondamper_ros.monitor.growth`)."""

    def __init__(self, config: MonitorConfig) -> None:
        self._tracker = GrowthTracker(config.growth_windows)

    def process(self, context: WindowContext) -> None:
        context.growth = self._tracker.observe(context.result)
        if context.growth is not None:
            context.key_values += context.growth.key_values()

    def reconfigure(self, before: MonitorConfig, config: MonitorConfig, now_ns: int) -> list[LogEvent]:
        if config.growth_windows != before.growth_windows:
            self._tracker = GrowthTracker(config.growth_windows)
        return []


class ControlStage:
    """``damper/normal_force_command`` after every analysed window while ``control.enabled``
    (:mod:`frictiondamper_ros.monitor.control`); tracking only on a window whose numbers are published."""

    def __init__(self, config: MonitorConfig) -> None:
        self._controller = ForceController(config.control)

    def process(self, context: WindowContext) -> None:
        result, config = context.result, context.config
        if not config.control.enabled or result.kind != "window":
            return
        optimum = result.prediction.optimal_normal_force if result.publishable else None
        regime = result.prediction.regime if result.publishable else None
        context.control = self._controller.update(result.stamp_ns, optimum, regime, config.normal_force)
        context.key_values += context.control.key_values()

    def reconfigure(self, before: MonitorConfig, config: MonitorConfig, now_ns: int) -> list[LogEvent]:
        self._controller.reconfigure(config.control)
        if not config.control.enabled or before.control.enabled:
            return []
        self._controller.reset()  # starts from the applied force at the next window
        c = config.control
        return [LogEvent(logging.INFO, f"normal-force control enabled ({c.min_force:g} … {c.max_force:g} N, "
                                       f"{c.max_rate:g} N/s)", now_ns)]


class EpisodeLog:
    """One INFO line each when squeal is detected, when the command is first raised during it, and when it ends
    ("suppressed" once the command was raised, "ended" otherwise): the closed loop's story, once per episode."""

    def __init__(self) -> None:
        self._since_ns: int | None = None  # the squeal episode's first publishable window, None: no squeal
        self._raised_to: float | None = None  # the command when it was first raised in the episode
        self._last_command: float | None = None

    def process(self, context: WindowContext) -> None:
        result, decision = context.result, context.control
        if result.kind != "window":
            return
        if result.publishable and self._since_ns is None:
            self._since_ns, self._raised_to = result.stamp_ns, None
            context.events.append(LogEvent(logging.INFO, f"squeal detected: {result.message}", result.stamp_ns))
        if (decision is not None and self._since_ns is not None and self._raised_to is None
                and self._last_command is not None and decision.command > self._last_command):
            self._raised_to = decision.command
            context.events.append(LogEvent(
                logging.INFO, f"normal-force command raised: {self._last_command:.4g} → {decision.command:.4g} N "
                              f"(towards {decision.target:.4g} N)", result.stamp_ns))
        if decision is not None:
            self._last_command = decision.command
        if self._since_ns is not None and _quiet(result, context.config):
            duration = (result.stamp_ns - self._since_ns) / 1e9
            what = "suppressed" if self._raised_to is not None else "ended"
            context.events.append(LogEvent(logging.INFO, f"squeal {what} after {duration:.2f} s", result.stamp_ns))
            self._since_ns = None

    def reconfigure(self, before: MonitorConfig, config: MonitorConfig, now_ns: int) -> list[LogEvent]:
        return []


def _quiet(result: MonitorResult, config: MonitorConfig) -> bool:
    """A window that ends a squeal episode: analysed, and without a tone (or below the off threshold). A tonal
    window the detector has not (re)declared yet, after a rejected one reset it, does not."""
    if result.level != Level.OK or result.squeal or result.analysis is None:
        return False
    return not result.analysis.tones or result.analysis.tonality < config.off_threshold


def window_stages(config: MonitorConfig, calibration: WindowStage | None = None) -> list[WindowStage]:
    """The stages after the model, in order: growth, calibration (when given), control, episode log."""
    return [GrowthStage(config), *([calibration] if calibration is not None else []), ControlStage(config),
            EpisodeLog()]


class MonitorSession:
    """One monitor's chain from chunks to records (see the module docstring).

    Parameters
    ----------
    config : MonitorConfig, optional
        Validated configuration (default: the parameter table's defaults).
    start_ns : int
        The session clock's time at the start [ns]: the first ``/diagnostics`` period begins there.
    node_name : str
        The monitor's fully qualified node name, for the statuses' name (see
        :func:`~frictiondamper_ros.monitor.outputs.status_identity`).
    calibration : WindowStage, optional
        The calibration stage, run between growth and control (default: the monitor's own,
        :class:`~frictiondamper_ros.monitor.calibration.CalibrationWindowStage`, idle until ``calibration.enabled``).
    """

    def __init__(self, config: MonitorConfig | None = None, *, start_ns: int = 0, node_name: str | None = None,
                 calibration: WindowStage | None = None) -> None:
        self.pipeline = MonitorPipeline(config)
        config = self.pipeline.config
        self._node_name = node_name
        self.identity = self._identity(config)
        #: The calibration stage (default: :class:`~frictiondamper_ros.monitor.calibration.CalibrationWindowStage`,
        #: idle until ``calibration.enabled``).
        self.calibration = CalibrationWindowStage(config) if calibration is None else calibration
        if isinstance(self.calibration, CalibrationWindowStage):
            self.calibration.attach(self.pipeline, self.identity.name)
        #: The stages after the model, in the order they run.
        self.stages: list[WindowStage] = window_stages(config, self.calibration)
        self.applied_force: float | None = None
        self._status = PeriodicStatus(start_ns)
        self._period_end_ns = start_ns + _period_ns(config)

    @property
    def config(self) -> MonitorConfig:
        return self.pipeline.config

    def _identity(self, config: MonitorConfig) -> StatusIdentity:
        if self._node_name is None:
            return status_identity(hardware_id=config.hardware_id)
        return status_identity(self._node_name, config.hardware_id)

    # -- inputs -------------------------------------------------------------------------------------------------
    def process_chunk(self, data: np.ndarray, chunk_time_ns: int, dims: Sequence[Dimension] = (),
                      data_offset: int = 0, sequence_number: int | None = None, publisher: object = None, *,
                      now_ns: int | None = None) -> SessionStep:
        """One chunk (as :meth:`MonitorPipeline.process_chunk` takes it) through every stage; ``now_ns``: when it
        arrived on the session's clock (default: its own time). Raises what the pipeline raises on a chunk it
        cannot even look at (the node drops it)."""
        results = self.pipeline.process_chunk(data, chunk_time_ns, tuple(dims), data_offset, sequence_number,
                                              publisher)
        now_ns = chunk_time_ns if now_ns is None else now_ns
        step = self._through_stages(results, now_ns)
        self._status.note_data(now_ns)
        return step

    def apply_normal_force(self, normal_force: float) -> None:
        """The actuator's measured force [N]: the model's normal force from the next window (and the command's
        start when control is enabled). Raises ValueError for a non-positive or non-finite value."""
        self.pipeline.use_normal_force(normal_force)
        self.applied_force = float(normal_force)

    def reconfigure(self, config: MonitorConfig, now_ns: int) -> SessionStep:
        """Apply a new configuration at once (ValueError: the previous one stays entirely); a damper or force change
        re-evaluates the last squeal window (its records are in the step)."""
        before = self.pipeline.config
        result = self.pipeline.reconfigure(config)
        if self.applied_force is not None:
            self.pipeline.use_normal_force(self.applied_force)  # a parameter change must not undo the measurement
        self.identity = self._identity(config)
        events = [event for stage in self.stages for event in stage.reconfigure(before, self.config, now_ns)]
        if config.diagnostics_period != before.diagnostics_period:
            self._period_end_ns = now_ns + _period_ns(config)
        step = self._through_stages([result] if result is not None else [], now_ns)
        return SessionStep(step.records, step.outcomes, (*events, *step.events))

    def advance(self, now_ns: int) -> SessionStep:
        """The session's clock is at ``now_ns``: a ``/diagnostics`` record for every period that ended by then."""
        period_ns = _period_ns(self.config)
        records = []
        if now_ns < self._period_end_ns - period_ns:  # the clock went back (a bag played again): no period ended
            self._period_end_ns = now_ns + period_ns
        elif now_ns - self._period_end_ns > MAX_PERIODS_PER_ADVANCE * period_ns:
            records.append(self._period_record(now_ns))  # the clock jumped ahead: one period up to now
            self._period_end_ns = now_ns + period_ns
        while now_ns >= self._period_end_ns:
            records.append(self._period_record(self._period_end_ns))
            self._period_end_ns += period_ns
        return SessionStep(tuple(records))

    def finish(self, now_ns: int) -> SessionStep:
        """The end of the stream (offline analysis at the end of a recording): the calibration stage's event in
        progress, then the last, partial period up to ``now_ns``."""
        outputs, events = self.calibration.finish(now_ns) if hasattr(self.calibration, "finish") else ([], [])
        calibrated = tuple(Record(topic, now_ns, payload) for topic, payload in outputs)
        step = self.advance(now_ns)
        if now_ns > self._period_end_ns - _period_ns(self.config):
            return SessionStep((*calibrated, *step.records, self._period_record(now_ns)), (), tuple(events))
        return SessionStep((*calibrated, *step.records), (), tuple(events))

    # -- the stages after the model ------------------------------------------------------------------------
    def _through_stages(self, results: list[MonitorResult], now_ns: int) -> SessionStep:
        records: list[Record] = []
        outcomes: list[WindowOutcome] = []
        events: list[LogEvent] = []
        for result in results:
            context = WindowContext(result, self.config, self.applied_force)
            for stage in self.stages:
                stage.process(context)
            outcome = self._outcome(context)
            outcomes.append(outcome)
            records += [Record(topic, outcome.result.stamp_ns, payload)
                        for topic, payload in self._payloads(context, outcome)]
            self._status.add(context.result, now_ns)
            if context.result.level == Level.ERROR:
                events.append(LogEvent(logging.WARNING, context.result.message, context.result.stamp_ns,
                                       repeats=True))
            events += context.events
        return SessionStep(tuple(records), tuple(outcomes), tuple(events))

    @staticmethod
    def _outcome(context: WindowContext) -> WindowOutcome:
        values = (*context.result.key_values(), *context.key_values)
        return WindowOutcome(context.result, values, context.growth, context.control)

    def _payloads(self, context: WindowContext, outcome: WindowOutcome) -> list[tuple[str, bytes]]:
        payloads = output_payloads(context.result, self.identity, list(outcome.key_values), growth=context.growth,
                                   control=context.control)
        return [*payloads[:-1], *context.outputs, payloads[-1]]  # the window record stays last

    def _period_record(self, end_ns: int) -> Record:
        status = self._status.close_period(end_ns)
        return Record(DIAGNOSTICS_TOPIC, end_ns, period_status_payload(status, self.identity))


def _period_ns(config: MonitorConfig) -> int:
    """The diagnostics period [ns], truncated as rclpy truncates a timer's period."""
    return int(config.diagnostics_period * 1e9)

