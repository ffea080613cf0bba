"""The squeal monitor's parameter table: name, default (hence type), description with units, range or choices.

:data:`PARAMETERS` is the one source of the node's ROS parameters: the node declares them from it, the recorder's
parameter probe (:mod:`frictiondamper_ros.ros.monitor_parameters`) asks a running monitor for the names in it,
docs/parameters.md is written from it, and :class:`~frictiondamper_ros.monitor.config.MonitorConfig` builds and
validates a configuration from it. Each value on its own is checked here (:meth:`ParameterSpec.check`); the rules
between parameters, and those of the stages they configure, are :meth:`MonitorConfig.from_parameters`'s.

This module imports no physics, signal processing or scipy (``.importlinter`` holds it to that): reading the table
costs what the table costs, so that the recorder starts without loading what only the monitor runs on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from frictiondamper_ros.monitor.calibration_settings import CalibrationSettings
from frictiondamper_ros.monitor.control import ControlConfig

__all__ = ["PARAMETERS", "QUANTITIES", "SPECS", "ParameterSpec", "Value"]

Value = bool | int | float | str

QUANTITIES = ("acceleration", "velocity", "displacement")


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter: name, default, description (with units), inclusive range or choices, live-changeable or not."""

    name: str
    default: Value
    description: str
    minimum: float | None = None
    maximum: float | None = None
    choices: tuple[str, ...] = ()
    read_only: bool = False
    above_minimum: bool = False  # the minimum itself is refused: (minimum, maximum]
    below_maximum: bool = False  # the maximum itself is refused: [minimum, maximum)

    @property
    def kind(self) -> type:
        return type(self.default)

    def check(self, value: Any) -> Value:
        """Return ``value`` converted to this parameter's type, or raise ValueError naming the parameter."""
        if self.kind is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if not isinstance(value, self.kind) or (self.kind is int and isinstance(value, bool)):
            raise ValueError(f"{self.name} must be of type {self.kind.__name__}, got {value!r}")
        if self.kind is float and not math.isfinite(value):
            raise ValueError(f"{self.name} must be a finite number, got {value!r}")
        if self.choices and value not in self.choices:
            raise ValueError(f"{self.name} must be one of {', '.join(self.choices)}, got {value!r}")
        low = -math.inf if self.minimum is None else self.minimum
        high = math.inf if self.maximum is None else self.maximum
        if self.kind in (int, float) and not (
                (low < value if self.above_minimum else low <= value)
                and (value < high if self.below_maximum else value <= high)):
            raise ValueError(f"{self.name} must be in {'(' if self.above_minimum else '['}{low:g}, {high:g}"
                             f"{')' if self.below_maximum else ']'}, got {value!r}")
        return value


PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec("sample_rate", 51200.0, "Sample rate of the vibration stream [Hz]; a change restarts the stream.",
                  1000.0, 1.0e6),
    ParameterSpec("measured_quantity", "acceleration",
                  "What the samples measure: acceleration [m/s^2], velocity [m/s] or displacement [m].",
                  choices=QUANTITIES),
    ParameterSpec("channel", 0, "Channel index to analyse when the Float32MultiArray layout has a channel dimension.",
                  0, 1023),
    ParameterSpec("window_size", 4096, "Samples per analysis window [samples].", 256, 1 << 20),
    ParameterSpec("hop", 2048, "Samples between the starts of consecutive windows [samples].", 1, 1 << 20),
    ParameterSpec("max_chunk_size", 65536, "Largest accepted chunk [samples]; larger chunks are rejected.",
                  1, 1 << 24),
    ParameterSpec("gap_tolerance", 0.05,
                  "Chunk-time jump beyond the samples' own duration that counts as a gap and restarts the "
                  "stream [s].", 0.0, 10.0),
    ParameterSpec("sample_rate_tolerance", 0.05,
                  "Relative mismatch between the configured and the observed sample rate (a line fitted through the "
                  "last 64 chunk times) above which windows are rejected [-]; 0 disables the check of chunk times "
                  "against the sample rate (also the timing_jitter one).", 0.0, 1.0),
    ParameterSpec("timing_jitter", 0.004,
                  "Jitter of chunk times tolerated [s], +/- about the timeline of the sample rate: a chunk whose "
                  "time is more than twice this off that timeline is an error for every window it touches.",
                  0.0, 1.0),
    ParameterSpec("sensor_range", 1.0e4,
                  "Full scale of the sensor, in the measured quantity's unit (m/s^2, m/s or m): a chunk with a "
                  "sample beyond it is rejected.", 1.0e-9, 3.0e38),
    ParameterSpec("band.min_frequency", 400.0, "Lower edge of the squeal search band [Hz].", 1.0, 1.0e5),
    ParameterSpec("band.max_frequency", 10000.0, "Upper edge of the squeal search band [Hz] (clipped below Nyquist).",
                  1.0, 1.0e6),
    ParameterSpec("max_tones", 2, "Wheel modes reported per window [-].", 1, 2),
    ParameterSpec("detection.on_threshold", 15.0,
                  "Tonality at or above which a window counts as squealing [dB].", -20.0, 100.0),
    ParameterSpec("detection.off_threshold", 10.0,
                  "Tonality below which a window counts as quiet [dB]; must not exceed on_threshold.", -20.0, 100.0),
    ParameterSpec("detection.on_windows", 2, "Consecutive squealing windows that declare squeal [-].", 1, 100),
    ParameterSpec("detection.off_windows", 3, "Consecutive quiet windows that end squeal [-].", 1, 100),
    ParameterSpec("damper.mass", 2.0, "Modal mass of the ring damper [kg].", 0.0, 1.0e4, above_minimum=True),
    ParameterSpec("damper.natural_frequency", 800.0,
                  "Natural frequency of the ring mode coupled to the wheel mode [Hz]; 0 for a free ring.",
                  0.0, 1.0e5),
    ParameterSpec("damper.damping_ratio", 0.01, "Viscous damping ratio of the ring [-], below 1.", 0.0, 1.0,
                  below_maximum=True),
    ParameterSpec("damper.static_friction_coefficient", 0.5, "Static friction coefficient ring/wheel [-].",
                  0.0, 10.0, above_minimum=True),
    ParameterSpec("damper.dynamic_friction_coefficient", 0.35,
                  "Dynamic friction coefficient ring/wheel [-]; must not exceed the static one.", 0.0, 10.0,
                  above_minimum=True),
    ParameterSpec("damper.normal_force", 1500.0, "Normal force pressing the ring against the wheel [N].",
                  0.0, 1.0e7, above_minimum=True),
    ParameterSpec("queue_depth", 50, "Depth of the vibration subscription's queue [chunks].", 1, 10000,
                  read_only=True),
    ParameterSpec("hardware_id", "", "Sensor or wheel id reported as the hardware_id of the monitor's statuses."),
    ParameterSpec("diagnostics_period", 1.0,
                  "Period of the summary status on /diagnostics [s]; a period without data is an ERROR.",
                  0.05, 3600.0),
    # Squeal growth rate and normal-force control (frictiondamper_ros.monitor.growth, .control; the control
    # defaults are ControlConfig's, defined once there).
    ParameterSpec("growth.windows", 8, "Squeal windows the growth rate (slope of ln amplitude) is fitted over [-].",
                  2, 1000),
    ParameterSpec("control.enabled", ControlConfig.enabled,
                  "Publish damper/normal_force_command, tracking the optimal normal force while squeal is detected."),
    ParameterSpec("control.min_force", ControlConfig.min_force,
                  "Smallest normal-force command [N]; the command relaxes to it without squeal.", 0.0, 1.0e7,
                  above_minimum=True),
    ParameterSpec("control.max_force", ControlConfig.max_force, "Largest normal-force command [N].", 0.0, 1.0e7),
    ParameterSpec("control.max_rate", ControlConfig.max_rate, "Largest rate of change of the command [N/s].",
                  1.0e-3, 1.0e7),
    ParameterSpec("control.gain", ControlConfig.gain, "Command = gain x optimal normal force while tracking [-].",
                  0.1, 10.0),
    ParameterSpec("control.hold_time", ControlConfig.hold_time,
                  "Time without publishable squeal for which the command is held before it relaxes [s].", 0.0, 60.0),
    # Calibration (frictiondamper_ros.monitor.calibration; the defaults are CalibrationSettings', defined once in
    # .calibration_settings), and the wheel mode it takes as known, named as the wheel_rig's parameters.
    ParameterSpec("calibration.enabled", CalibrationSettings.enabled,
                  "Calibrate the ring's friction and the squeal's negative damping after each squeal event "
                  "(~/calibration, a calibration status on /diagnostics)."),
    ParameterSpec("calibration.events", CalibrationSettings.events,
                  "Events the tracked friction coefficient is made of [-].", 1, 1000),
    ParameterSpec("calibration.forgetting", CalibrationSettings.forgetting,
                  "Weight factor per event of age of the tracked friction coefficient [-]; a change beyond 3 sigma "
                  "restarts the track.", 0.0, 1.0, above_minimum=True),
    ParameterSpec("calibration.apply", CalibrationSettings.apply,
                  "Predictions and the control command use the calibrated friction once it is identified."),
    ParameterSpec("calibration.quiet_windows", CalibrationSettings.quiet_windows,
                  "Windows without a squealing tone that end an event [-].", 1, 10000),
    ParameterSpec("calibration.delay", CalibrationSettings.delay,
                  "Stream time after an event's end at which its calibration is applied [s]; identified meanwhile "
                  "off the window path (a WARN when the machine needed longer).", 0.0, 60.0),
    ParameterSpec("wheel.modal_mass", 20.0, "Modal mass M of the wheel mode at the ring [kg] (calibration's model).",
                  1.0e-3, 1.0e5),
    ParameterSpec("wheel.natural_frequency", 3200.0, "Natural frequency of the wheel mode [Hz] (calibration's model).",
                  10.0, 1.0e5),
    ParameterSpec("wheel.damping_ratio", 0.001, "Structural damping ratio of the wheel mode [-] (calibration's "
                  "model).", 0.0, 0.5),
    ParameterSpec("excitation.saturation_velocity", 0.05, "Van der Pol saturation velocity v_s [m/s] (calibration's "
                  "model).", 1.0e-6, 100.0),
)

SPECS: dict[str, ParameterSpec] = {spec.name: spec for spec in PARAMETERS}
