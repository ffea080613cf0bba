"""Calibration in the monitor: the live stage, its settings and the wheel model it takes as known.

The identification itself is :func:`frictiondamper_ros.physics.coupled.identify`. It needs the wheel mode and the
van der Pol saturation velocity, which the monitor's parameter table carries as ``wheel.*`` and
``excitation.saturation_velocity`` (the wheel_rig's names, so that one parameter file can describe both), and the
stage's ``calibration.*`` settings (:class:`~frictiondamper_ros.monitor.calibration_settings.CalibrationSettings`;
their specs are in :data:`~frictiondamper_ros.monitor.parameter_table.PARAMETERS`).
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Mapping
from concurrent.futures import BrokenExecutor, Executor, Future
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from frictiondamper_ros.errors import FrictionDamperError
from frictiondamper_ros.monitor.calibration_settings import CalibrationSettings
from frictiondamper_ros.monitor.calibration_worker import WorkerProcess
from frictiondamper_ros.physics.coupled import (
    IDENTIFIED,
    MIN_EVENT_SNR,
    NOT_IDENTIFIABLE,
    POOR_FIT,
    Calibration,
    Estimate,
    FitQuality,
    KnownParameters,
    Wheel,
    WindowSeries,
    identify,
)
from frictiondamper_ros.physics.dimensional import Damper

if TYPE_CHECKING:
    from frictiondamper_ros.monitor.config import MonitorConfig

__all__ = ["CALIBRATED_PARAMETERS", "CalibrationModel", "CalibrationRecord", "CalibrationSettings",
           "CalibrationStage", "CalibrationWindowStage", "known_parameters", "monitor_parameters"]

#: What a calibration identifies, by the parameter name it is written under.
CALIBRATED_PARAMETERS = ("damper.static_friction_coefficient", "damper.dynamic_friction_coefficient",
                         "excitation.negative_damping_ratio")
#: Of those, what is the event's, not the monitor's: a calibrated file loads into the monitor without it.
EVENT_PARAMETERS = ("excitation.negative_damping_ratio",)


@dataclass(frozen=True)
class CalibrationModel:
    """The wheel mode calibration takes as known: M [kg], f_w [Hz], ζ_w [-], and the van der Pol v_s [m/s]."""

    modal_mass: float
    natural_frequency: float
    damping_ratio: float
    saturation_velocity: float


def monitor_parameters(values: Mapping[str, Any]) -> dict[str, Any]:
    """``values`` without the event's calibrated parameters (:data:`EVENT_PARAMETERS`), which the monitor does not
    take: what a ``calibrate -o`` file gives
    :meth:`~frictiondamper_ros.monitor.config.MonitorConfig.from_parameters`."""
    return {name: value for name, value in values.items() if name not in EVENT_PARAMETERS}


def known_parameters(config: MonitorConfig) -> KnownParameters:
    """The configured wheel and ring of a calibration (ValueError names a bad combination)."""
    model = config.model
    wheel = Wheel(model.modal_mass, model.natural_frequency, model.damping_ratio)
    return KnownParameters(wheel, model.saturation_velocity, config.damper)


@dataclass(frozen=True)
class CalibrationRecord:
    """What the stage says after an event: that event's identification and the tracked values.

    Attributes: ``stamp_ns`` (the event's end), ``event`` (its number since start), ``calibration`` (that event's
    :class:`~frictiondamper_ros.physics.coupled.Calibration`), ``static_friction`` (tracked μs across events),
    ``negative_damping`` (the event's ζ_n, or the last identified one), ``applied`` (whether predictions use μs now),
    ``change`` (a one-line note when μs jumped, "" otherwise).
    """

    stamp_ns: int
    event: int
    calibration: Calibration
    static_friction: Estimate
    negative_damping: Estimate | None
    applied: bool
    change: str

    def key_values(self) -> list[tuple[str, str]]:
        """The record as (key, value) strings for ``/diagnostics`` and ``~/calibration``."""
        mu, zeta = self.static_friction, self.negative_damping
        items = [("calibration.event", str(self.event)), ("calibration.applied", str(self.applied).lower()),
                 ("calibration.static_friction_coefficient", f"{mu.value:.6g}"),
                 ("calibration.static_friction_coefficient_std", f"{mu.sigma:.3g}"),
                 ("calibration.static_friction_status", mu.status),
                 ("calibration.static_friction_reason", mu.reason),
                 ("calibration.fit", self.calibration.fit.status),
                 ("calibration.fit_reason", self.calibration.fit.reason),
                 ("calibration.friction_law", self.calibration.fit.friction_law.status),
                 ("calibration.friction_law_reason", self.calibration.fit.friction_law.reason)]
        if zeta is not None:
            items += [("calibration.negative_damping_ratio", f"{zeta.value:.6g}"),
                      ("calibration.negative_damping_ratio_std", f"{zeta.sigma:.3g}"),
                      ("calibration.negative_damping_status", zeta.status)]
        if self.change:
            items.append(("calibration.change", self.change))
        return items


class CalibrationStage:
    """ROS-free live calibration: windows in, a :class:`CalibrationRecord` after each squeal event.

    Feed every analysed window with :meth:`observe` (its time, the dominant tone or None, the applied force). Windows
    with a tone above :data:`~frictiondamper_ros.physics.coupled.identification.MIN_EVENT_SNR` σ are collected;
    ``quiet_windows`` without one end the event, which is identified on its own windows (ζ_n of an earlier event for
    one without onset). Its μs joins the tracked value (:class:`CalibrationSettings`). :attr:`damper` is the damper
    predictions should use: the calibrated one with ``apply`` and an identified μs, else the configured one. Nothing
    is ever reported without its status.

    An identification costs 0.3–0.8 s, far more than a hop, so it runs on ``executor`` (default: one worker
    process, :class:`~frictiondamper_ros.monitor.calibration_worker.WorkerProcess`, started when calibration is
    enabled; a worker thread would hold the window path's interpreter lock,
    which stretched single windows to 200 ms), and its record comes from :meth:`observe` at the first window stamped
    ≥ the event's end + ``calibration.delay``, or at the next event's end if that is sooner. There the stage waits
    for the worker if it is not done (:attr:`last_wait` [s] says how long), so the records depend on the stream
    alone, never on the machine's speed; until then the previous record stands.
    """

    def __init__(self, known: KnownParameters, settings: CalibrationSettings, window_duration: float,
                 executor: Executor | None = None) -> None:
        self.known, self.settings, self.window_duration = known, settings, float(window_duration)
        self._executor, self._own_executor = executor, executor is None
        #: (due stamp [ns], the event's end [ns], its number, the identification in progress), or None
        self._pending: tuple[int, int, int, Future] | None = None
        #: Wall time [s] the last record waited for its identification at its due window (0 when it was ready).
        self.last_wait = 0.0
        self._rows: list[tuple[float, float, float, float, float, str]] = []
        self._quiet = 0
        self._events = 0
        self._history: list[Estimate] = []  # per-event μs, oldest first, since the last change
        self._tracked: Estimate | None = None
        self._zeta: Estimate | None = None
        self.last_record: CalibrationRecord | None = None
        self._start_worker()

    def _start_worker(self) -> None:
        """The default worker process, started (and its imports done) as soon as calibration is enabled."""
        if self._executor is None and self.settings.enabled:
            self._executor = WorkerProcess()
            self._executor.submit(_ready)

    @property
    def damper(self) -> Damper:
        """The damper to predict with: μs tracked (μd at the configured ratio) with ``apply``, else configured."""
        mu = self._tracked
        if not (self.settings.apply and mu is not None and mu.status == IDENTIFIED):
            return self.known.ring
        return replace(self.known.ring, static_friction_coefficient=mu.value,
                       dynamic_friction_coefficient=self.known.ring.gamma * mu.value)

    def reconfigure(self, settings: CalibrationSettings) -> None:
        self.settings = settings
        self._start_worker()
        if not settings.enabled:
            self._rows.clear()
            self._quiet = 0

    @property
    def pending_event(self) -> int | None:
        """The number of the event being identified, whose record is not out yet, or None."""
        return None if self._pending is None else self._pending[2]

    def observe(self, stamp_ns: int, tone, normal_force: float, flag: str = "") -> CalibrationRecord | None:
        """One analysed window (``tone``: a :class:`~frictiondamper_ros.signals.Tone` or None); a record when an
        event's calibration is due (:class:`CalibrationStage`)."""
        if self._pending is not None and stamp_ns >= self._pending[0]:
            return self._collect()
        if not self.settings.enabled:
            return None
        loud = tone is not None and tone.displacement_amplitude > MIN_EVENT_SNR * tone.displacement_amplitude_std
        if loud:
            self._rows.append((stamp_ns / 1e9, tone.displacement_amplitude, tone.displacement_amplitude_std,
                               tone.frequency, float(normal_force), flag))
            self._quiet = 0
            return None
        if not self._rows:
            return None
        self._quiet += 1
        if tone is not None:  # a tone below the event threshold still belongs to the event's tail
            self._rows.append((stamp_ns / 1e9, tone.displacement_amplitude, tone.displacement_amplitude_std,
                               tone.frequency, float(normal_force), flag))
        if self._quiet < self.settings.quiet_windows:
            return None
        earlier = self._collect() if self._pending is not None else None  # the next event needs its ζ_n
        self._end_event(stamp_ns)
        return earlier

    def flush(self, stamp_ns: int) -> list[CalibrationRecord]:
        """The end of a recording: the pending record and the event in progress's, waited for (none, one or two)."""
        records = [self._collect()] if self._pending is not None else []
        if self.settings.enabled and self._rows:
            self._end_event(stamp_ns)
            records.append(self._collect())
        return records

    def _end_event(self, stamp_ns: int) -> None:
        """Hand the event's windows to the worker; its record is due ``calibration.delay`` later."""
        rows, self._rows, self._quiet = self._rows, [], 0
        columns = list(zip(*rows, strict=True))
        series = WindowSeries(*(np.asarray(c, dtype=float) for c in columns[:5]), self.window_duration,
                              tuple(columns[5]))
        self._events += 1
        self._start_worker()
        future = self._executor.submit(_identified, series, self.known, self._zeta)
        self._pending = (stamp_ns + round(self.settings.delay * 1e9), stamp_ns, self._events, future)

    def _collect(self) -> CalibrationRecord:
        """The pending event's record (waiting for the worker if it is not done): μs tracked, ζ_n kept."""
        _, stamp_ns, event, future = self._pending
        self._pending = None
        ready, start = future.done(), time.perf_counter()
        try:
            calibration = future.result()
        except BrokenExecutor as error:  # the worker died (killed, out of memory): this event is lost, not the node
            calibration = _failed(f"calibration worker failed: {error}")
            if self._own_executor:
                self._executor = None
        self.last_wait = 0.0 if ready else time.perf_counter() - start
        if calibration.negative_damping.status in (IDENTIFIED, POOR_FIT):
            self._zeta = calibration.negative_damping
        change = self._track(calibration.static_friction)
        applied = self.damper is not self.known.ring
        self.last_record = CalibrationRecord(stamp_ns, event, calibration,
                                             self._tracked or calibration.static_friction, self._zeta, applied,
                                             change)
        return self.last_record

    def _track(self, mu: Estimate) -> str:
        """Join an event's μs to the tracked value; returns a change note when it restarted the track."""
        if mu.status != IDENTIFIED or not (math.isfinite(mu.sigma) and mu.sigma > 0.0):
            return ""
        change = ""
        tracked = self._tracked
        if tracked is not None and abs(mu.value - tracked.value) > 3.0 * math.hypot(mu.sigma, tracked.sigma):
            change = f"μs changed from {tracked.value:.4g} to {mu.value:.4g} (> 3 σ): tracking restarted"
            self._history = []
        self._history = [*self._history, mu][-self.settings.events:]
        ages = np.arange(len(self._history))[::-1]
        weights = self.settings.forgetting ** ages / np.array([e.sigma for e in self._history]) ** 2
        values = np.array([e.value for e in self._history])
        mean = float(np.sum(weights * values) / np.sum(weights))
        spread = math.sqrt(float(np.sum(weights**2 * np.array([e.sigma for e in self._history]) ** 2))) / float(
            np.sum(weights))
        self._tracked = Estimate(mean, spread, IDENTIFIED,
                                 f"tracked over {len(self._history)} event(s), forgetting {self.settings.forgetting:g}")
        return change


def _identified(series: WindowSeries, known: KnownParameters, zeta: Estimate | None) -> Calibration:
    """The worker's job: :func:`identify`, a failure turned into a record with its reason (never a crash of the
    monitor, never a number without its status)."""
    try:
        return identify(series, known, zeta)
    except FrictionDamperError as error:
        return _failed(f"calibration failed: {error}")


def _failed(reason: str) -> Calibration:
    """A calibration of nothing, every estimate not identifiable for ``reason``."""
    unknown = Estimate(math.nan, math.nan, NOT_IDENTIFIABLE, reason)
    return Calibration((), unknown, unknown, unknown,
                       FitQuality(math.nan, math.nan, math.nan, NOT_IDENTIFIABLE, reason), (reason,))


def _ready() -> bool:
    """The worker's first job: nothing, so that its start and its imports are done before the first event ends."""
    return True


class CalibrationWindowStage:
    """:class:`CalibrationStage` as the session's calibration stage (between growth and control).

    Per analysed window it feeds the stage the dominant tone and the applied force. After each event, at the window
    its calibration is due (``calibration.delay`` after its end; a WARN log line when the worker was late): a
    ``~/calibration`` record (the event's identification, the tracked μs), a calibration status on ``/diagnostics``
    (OK identified, WARN otherwise, the reason as its message) and an INFO log line. Every window record then
    carries the ``calibration.*`` key/values of the last event, and ``calibration.pending`` (the event's number)
    while one is being identified. With ``calibration.apply`` and an identified μs the
    pipeline evaluates the next windows with the calibrated damper (:meth:`MonitorPipeline.use_damper`), so
    predictions and the control command use it, and the records say ``calibration.applied: true``.

    ``pipeline``: the session's, set by :meth:`attach` (the session is built with the stage). ``executor``: where
    identifications run (:class:`CalibrationStage`).
    """

    def __init__(self, config: MonitorConfig, executor: Executor | None = None) -> None:
        self.stage = CalibrationStage(known_parameters(config), config.calibration,
                                      config.window_size / config.sample_rate, executor)
        self._pipeline = None
        self._identity = ""

    def attach(self, pipeline, status_name: str = "squeal_monitor: squeal") -> None:
        """The pipeline whose damper ``apply`` replaces, and the name of the monitor's statuses."""
        self._pipeline, self._identity = pipeline, status_name.replace(": squeal", ": calibration")

    def process(self, context) -> None:
        result = context.result
        if result.kind != "window" or result.analysis is None or not result.analysis.valid:
            return
        tone = result.analysis.tones[0] if result.analysis.tones else None
        force = context.applied_force if context.applied_force is not None else context.config.normal_force
        record = self.stage.observe(result.stamp_ns, tone, force)
        if record is not None:
            self._publish(context, record, result.stamp_ns)
            self._apply()
        last = self.stage.last_record
        if last is not None:
            context.key_values += last.key_values()
        if self.stage.pending_event is not None:
            context.key_values.append(("calibration.pending", str(self.stage.pending_event)))

    def finish(self, now_ns: int) -> tuple[list[tuple[str, bytes]], list]:
        """The end of the stream (a recording's end): the event in progress is calibrated; its outputs and log
        events."""
        from types import SimpleNamespace

        context = SimpleNamespace(outputs=[], events=[])
        for record in self.stage.flush(now_ns):
            self._publish(context, record, now_ns)
            self._apply()
        return context.outputs, context.events

    def _publish(self, context, record: CalibrationRecord, now_ns: int) -> None:
        from frictiondamper_ros.bag import cdr
        from frictiondamper_ros.monitor.session import LogEvent
        from frictiondamper_ros.monitor.topics import CALIBRATION_TOPIC, DIAGNOSTICS_TOPIC

        mu = record.static_friction
        level = 0 if mu.status == IDENTIFIED else 1
        message = (f"calibration after event {record.event}: μs {mu.value:.4g} ± {mu.sigma:.2g} ({mu.status}: "
                   f"{mu.reason})" + (f"; {record.change}" if record.change else "")
                   + ("; applied" if record.applied else ""))
        status = cdr.DiagnosticStatusFields(level, self._identity or "squeal_monitor: calibration", message, "",
                                            record.key_values())
        payload = cdr.diagnostic_array(record.stamp_ns, [status])  # about the event: stamped at its end
        context.outputs += [(CALIBRATION_TOPIC, payload), (DIAGNOSTICS_TOPIC, payload)]
        context.events.append(LogEvent(logging.INFO, message, now_ns))
        if self.stage.last_wait > 0.0:
            context.events.append(LogEvent(logging.WARNING, (
                f"calibration of event {record.event} took longer than calibration.delay "
                f"({self.stage.settings.delay:g} s): the monitor waited {self.stage.last_wait:.3g} s for it"), now_ns))

    def _apply(self) -> None:
        if self._pipeline is not None and self.stage.damper is not self.stage.known.ring:
            self._pipeline.use_damper(self.stage.damper)

    def reconfigure(self, before: MonitorConfig, config: MonitorConfig, now_ns: int) -> list:
        """New settings and model; the calibrated damper outlives a parameter change while ``apply`` holds."""
        self.stage.known = known_parameters(config)
        self.stage.reconfigure(config.calibration)
        self._apply()
        return []
