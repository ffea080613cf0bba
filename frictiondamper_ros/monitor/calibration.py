"""Calibration in the monitor: the model parameters it needs beyond the damper's, and the live stage.

The identification itself is :func:`frictiondamper_ros.physics.coupled.identify`. It needs the wheel mode and the
van der Pol saturation velocity, which the monitor's own parameter table does not carry; they are named as the
wheel_rig's (``wheel.*``, ``excitation.saturation_velocity``) so that one parameter file can describe both.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from frictiondamper_ros.errors import FrictionDamperError
from frictiondamper_ros.monitor.config import MonitorConfig, ParameterSpec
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

__all__ = ["CALIBRATED_PARAMETERS", "CALIBRATION_PARAMETERS", "MODEL_PARAMETERS", "CalibrationRecord",
           "CalibrationSettings", "CalibrationStage", "known_parameters", "split_model_parameters"]

#: The wheel-side parameters calibration takes as known (defaults: the reference wheel of the coupled model).
MODEL_PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec("wheel.modal_mass", 20.0, "Modal mass M of the wheel mode at the ring [kg].", 1.0e-3, 1.0e5),
    ParameterSpec("wheel.natural_frequency", 3200.0, "Natural frequency of the wheel mode [Hz].", 10.0, 1.0e5),
    ParameterSpec("wheel.damping_ratio", 0.001, "Structural damping ratio of the wheel mode [-].", 0.0, 0.5),
    ParameterSpec("excitation.saturation_velocity", 0.05, "Van der Pol saturation velocity v_s [m/s].",
                  1.0e-6, 100.0),
)
_MODEL_SPECS = {spec.name: spec for spec in MODEL_PARAMETERS}

#: What a calibration identifies, by the parameter name it is written under.
CALIBRATED_PARAMETERS = ("damper.static_friction_coefficient", "damper.dynamic_friction_coefficient",
                         "excitation.negative_damping_ratio")


def split_model_parameters(values: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """(the monitor's parameters, the calibration model's, validated and with defaults) from one flat mapping;
    ``excitation.negative_damping_ratio`` (a calibrated value) is dropped from the monitor's."""
    model = {name: spec.check(values.get(name, spec.default)) for name, spec in _MODEL_SPECS.items()}
    monitor = {k: v for k, v in values.items() if k not in _MODEL_SPECS and k != "excitation.negative_damping_ratio"}
    return monitor, model


def known_parameters(config: MonitorConfig, model: Mapping[str, Any]) -> KnownParameters:
    """The configured wheel and ring of a calibration (ValueError names a bad combination)."""
    wheel = Wheel(model["wheel.modal_mass"], model["wheel.natural_frequency"], model["wheel.damping_ratio"])
    return KnownParameters(wheel, model["excitation.saturation_velocity"], config.damper)


#: The live stage's parameters, for the monitor's parameter table when the stage is wired into the session (names
#: and ranges as :class:`CalibrationSettings` checks them).
CALIBRATION_PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec("calibration.enabled", False, "Calibrate the ring's friction and the squeal's negative damping "
                  "after each squeal event."),
    ParameterSpec("calibration.events", 5, "Events the tracked friction coefficient is made of [-].", 1, 1000),
    ParameterSpec("calibration.forgetting", 0.7, "Weight factor per event of age of the tracked friction "
                  "coefficient [-], in (0, 1]; a change beyond 3 sigma restarts the track.", 1.0e-3, 1.0),
    ParameterSpec("calibration.apply", False, "Predictions and the control command use the calibrated friction "
                  "once it is identified."),
    ParameterSpec("calibration.quiet_windows", 5, "Windows without a squealing tone that end an event [-].", 1,
                  10000),
)


@dataclass(frozen=True)
class CalibrationSettings:
    """The live stage's settings (the node's ``calibration.*`` parameters once wired).

    Attributes
    ----------
    enabled : bool
        Collect windows and calibrate after each event.
    events : int
        Events whose μs the tracked value is made of (the most recent), ≥ 1.
    forgetting : float
        Weight factor per event of age in (0, 1]: the tracked μs is Σ λ^age μ_i / σ_i² over Σ λ^age / σ_i²,
        so slow drift is followed; a new event more than 3 σ off the tracked value restarts it (a change).
    apply : bool
        Predictions and control use the calibrated μs (μd at the configured ratio) once it is identified.
    quiet_windows : int
        Consecutive windows without a squealing tone that end an event, ≥ 1.
    """

    enabled: bool = False
    events: int = 5
    forgetting: float = 0.7
    apply: bool = False
    quiet_windows: int = 5

    @classmethod
    def from_parameters(cls, values: Mapping[str, Any]) -> CalibrationSettings:
        """From flat ``calibration.*`` values (missing: defaults); ValueError names what is wrong."""
        checked = {spec.name.split(".", 1)[1]: spec.check(values.get(spec.name, spec.default))
                   for spec in CALIBRATION_PARAMETERS}
        return cls(**checked)

    def __post_init__(self) -> None:
        if not 1 <= self.events <= 1000 or not 1 <= self.quiet_windows <= 10000:
            raise ValueError("calibration.events and calibration.quiet_windows must be at least 1")
        if not 0.0 < self.forgetting <= 1.0:
            raise ValueError(f"calibration.forgetting must be in (0, 1], got {self.forgetting!r}")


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
                 ("calibration.fit", self.calibration.fit.status)]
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
    is ever reported without its status. An identification costs ≈ 0.3 s per event: live, run :meth:`observe`'s
    event end off the per-window path (the session's worker), not inside one window's budget.
    """

    def __init__(self, known: KnownParameters, settings: CalibrationSettings, window_duration: float) -> None:
        self.known, self.settings, self.window_duration = known, settings, float(window_duration)
        self._rows: list[tuple[float, float, float, float, float, str]] = []
        self._quiet = 0
        self._events = 0
        self._history: list[Estimate] = []  # per-event μs, oldest first, since the last change
        self._tracked: Estimate | None = None
        self._zeta: Estimate | None = None
        self.last_record: CalibrationRecord | None = None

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
        if not settings.enabled:
            self._rows.clear()
            self._quiet = 0

    def observe(self, stamp_ns: int, tone, normal_force: float, flag: str = "") -> CalibrationRecord | None:
        """One analysed window (``tone``: a :class:`~frictiondamper_ros.signals.Tone` or None); a record when it
        ends an event."""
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
        return self._end_event(stamp_ns)

    def _end_event(self, stamp_ns: int) -> CalibrationRecord:
        rows, self._rows, self._quiet = self._rows, [], 0
        columns = list(zip(*rows, strict=True))
        series = WindowSeries(*(np.asarray(c, dtype=float) for c in columns[:5]), self.window_duration,
                              tuple(columns[5]))
        self._events += 1
        try:
            calibration = identify(series, self.known, self._zeta)
        except FrictionDamperError as error:  # never a crash of the monitor, never a number without its status
            reason = f"calibration failed: {error}"
            unknown = Estimate(math.nan, math.nan, NOT_IDENTIFIABLE, reason)
            calibration = Calibration((), unknown, unknown, unknown,
                                      FitQuality(math.nan, math.nan, math.nan, NOT_IDENTIFIABLE, reason), (reason,))
        if calibration.negative_damping.status in (IDENTIFIED, POOR_FIT):
            self._zeta = calibration.negative_damping
        change = self._track(calibration.static_friction)
        applied = self.damper is not self.known.ring
        self.last_record = CalibrationRecord(stamp_ns, self._events, calibration,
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
