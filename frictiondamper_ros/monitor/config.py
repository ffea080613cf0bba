"""Configuration of the squeal monitor: the parameter table, validated in one place.

The table :data:`~frictiondamper_ros.monitor.parameter_table.PARAMETERS` (its own light module, exported here too)
is the single source of the node's ROS parameters (names, defaults, descriptions with units, ranges);
:class:`MonitorConfig` is the validated configuration the ROS-free pipeline runs on. The node's parameter callback
and offline replay both go through :meth:`MonitorConfig.from_parameters`, so a value accepted live is accepted
offline and the other way round.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

import yaml

from frictiondamper_ros.errors import InputError, MissingPathError
from frictiondamper_ros.monitor.calibration import CalibrationModel, CalibrationSettings
from frictiondamper_ros.monitor.control import ControlConfig
from frictiondamper_ros.monitor.parameter_table import PARAMETERS, QUANTITIES, SPECS, ParameterSpec, Value
from frictiondamper_ros.physics.dimensional import Damper
from frictiondamper_ros.signals import ChunkTimeline, SquealDetector, StreamBuffer, ToneEstimator

__all__ = ["HOLD_SECONDS", "PARAMETERS", "QUANTITIES", "SPECS", "ChangeDecision", "MonitorConfig", "ParameterSpec",
           "StreamParts", "Value", "flatten_parameters", "load_parameter_file", "resolve_changes"]

#: The configuration's scalar fields and the parameter each comes from (the band and the damper are built below).
SCALAR_FIELDS: dict[str, str] = {
    "sample_rate": "sample_rate",
    "measured_quantity": "measured_quantity",
    "channel": "channel",
    "window_size": "window_size",
    "hop": "hop",
    "max_chunk_size": "max_chunk_size",
    "gap_tolerance": "gap_tolerance",
    "sample_rate_tolerance": "sample_rate_tolerance",
    "timing_jitter": "timing_jitter",
    "sensor_range": "sensor_range",
    "max_tones": "max_tones",
    "on_threshold": "detection.on_threshold",
    "off_threshold": "detection.off_threshold",
    "on_windows": "detection.on_windows",
    "off_windows": "detection.off_windows",
    "normal_force": "damper.normal_force",
    "queue_depth": "queue_depth",
    "hardware_id": "hardware_id",
    "diagnostics_period": "diagnostics_period",
    "growth_windows": "growth.windows",
}
BAND_PARAMETERS = ("band.min_frequency", "band.max_frequency")
#: The :class:`Damper` fields, each from the parameter ``damper.<field>``.
DAMPER_FIELDS = ("mass", "natural_frequency", "damping_ratio", "static_friction_coefficient",
                 "dynamic_friction_coefficient")
#: The :class:`ControlConfig` fields, each from the parameter ``control.<field>``.
CONTROL_FIELDS = ("enabled", "min_force", "max_force", "max_rate", "gain", "hold_time")
#: The :class:`CalibrationSettings` fields, each from the parameter ``calibration.<field>``.
CALIBRATION_FIELDS = ("enabled", "events", "forgetting", "apply", "quiet_windows", "delay")
#: Calibration's wheel model: parameter name -> :class:`CalibrationModel` field.
MODEL_FIELDS = {"wheel.modal_mass": "modal_mass", "wheel.natural_frequency": "natural_frequency",
                "wheel.damping_ratio": "damping_ratio", "excitation.saturation_velocity": "saturation_velocity"}


def _default(name: str) -> Value:
    return SPECS[name].default


def _default_damper() -> Damper:
    return Damper(**{name: _default(f"damper.{name}") for name in DAMPER_FIELDS})


@dataclass(frozen=True)
class MonitorConfig:
    """Validated configuration of :class:`~frictiondamper_ros.monitor.pipeline.MonitorPipeline` (SI units).

    Every default is the parameter table's (:data:`PARAMETERS`), so ``MonitorConfig()`` is
    ``MonitorConfig.from_parameters({})``.
    """

    sample_rate: float = _default("sample_rate")
    measured_quantity: str = _default("measured_quantity")
    channel: int = _default("channel")
    window_size: int = _default("window_size")
    hop: int = _default("hop")
    max_chunk_size: int = _default("max_chunk_size")
    gap_tolerance: float = _default("gap_tolerance")
    sample_rate_tolerance: float = _default("sample_rate_tolerance")
    timing_jitter: float = _default("timing_jitter")
    sensor_range: float = _default("sensor_range")
    band: tuple[float, float] = tuple(_default(name) for name in BAND_PARAMETERS)
    max_tones: int = _default("max_tones")
    on_threshold: float = _default("detection.on_threshold")
    off_threshold: float = _default("detection.off_threshold")
    on_windows: int = _default("detection.on_windows")
    off_windows: int = _default("detection.off_windows")
    damper: Damper = field(default_factory=_default_damper)
    normal_force: float = _default("damper.normal_force")
    queue_depth: int = _default("queue_depth")
    hardware_id: str = _default("hardware_id")
    diagnostics_period: float = _default("diagnostics_period")
    growth_windows: int = _default("growth.windows")
    control: ControlConfig = field(default_factory=ControlConfig)
    calibration: CalibrationSettings = field(default_factory=CalibrationSettings)
    model: CalibrationModel = field(default_factory=lambda: CalibrationModel(
        **{field_name: _default(name) for name, field_name in MODEL_FIELDS.items()}))

    @classmethod
    def from_parameters(cls, values: Mapping[str, Value] | None = None) -> MonitorConfig:
        """Build from flat ROS-style names (``"damper.mass"``); missing names take their defaults.

        Raises
        ------
        ValueError
            Naming the parameter, or the rule between parameters, that the values break.
        """
        values = dict(values or {})
        unknown = sorted(set(values) - set(SPECS))
        if unknown:
            raise ValueError(f"unknown parameter(s): {', '.join(unknown)}")
        p = {name: spec.check(values.get(name, spec.default)) for name, spec in SPECS.items()}
        if p["band.min_frequency"] >= p["band.max_frequency"]:
            raise ValueError("band.min_frequency must be below band.max_frequency")
        if p["band.min_frequency"] >= p["sample_rate"] / 2:
            raise ValueError("band.min_frequency must be below the Nyquist frequency sample_rate / 2")
        if p["detection.off_threshold"] > p["detection.on_threshold"]:
            raise ValueError("detection.off_threshold must not exceed detection.on_threshold")
        if p["damper.dynamic_friction_coefficient"] > p["damper.static_friction_coefficient"]:
            raise ValueError(
                "damper.dynamic_friction_coefficient must not exceed damper.static_friction_coefficient"
            )
        if p["window_size"] > p["max_chunk_size"] * 64:
            raise ValueError("window_size must not exceed 64 * max_chunk_size")
        try:
            damper = Damper(**{name: p[f"damper.{name}"] for name in DAMPER_FIELDS})
        except ValueError as error:
            raise ValueError(f"damper.{error}") from None
        if p["damper.normal_force"] <= 0.0:
            raise ValueError(f"damper.normal_force must be in (0, inf) N, got {p['damper.normal_force']!r}")
        control = ControlConfig(**{name: p[f"control.{name}"] for name in CONTROL_FIELDS})
        calibration = CalibrationSettings(**{name: p[f"calibration.{name}"] for name in CALIBRATION_FIELDS})
        model = CalibrationModel(**{field_name: p[name] for name, field_name in MODEL_FIELDS.items()})
        config = cls(band=tuple(p[name] for name in BAND_PARAMETERS), damper=damper, control=control,
                     calibration=calibration, model=model,
                     **{attribute: p[name] for attribute, name in SCALAR_FIELDS.items()})
        # Every rule of the estimator, the stream buffer, the detector and the timeline, by building them as the
        # pipeline will: a configuration accepted here cannot fail when it is applied.
        config.stream_parts()
        return config

    def stream_parts(self) -> StreamParts:
        """New estimator, stream buffer, squeal detector and chunk timeline for this configuration.

        Raises
        ------
        ValueError
            If one of them refuses its settings (say, a band of fewer than 4 usable bins).
        """
        estimator = ToneEstimator(self.sample_rate, quantity=self.measured_quantity,
                                  band=(self.band[0], min(self.band[1], 0.49 * self.sample_rate)),
                                  max_tones=self.max_tones, window_size=self.window_size)
        return StreamParts(estimator, StreamBuffer(self.window_size, self.hop), self.squeal_detector(),
                           self.chunk_timeline())

    def squeal_detector(self) -> SquealDetector:
        return SquealDetector(on_threshold=self.on_threshold, off_threshold=self.off_threshold,
                              on_windows=self.on_windows, off_windows=self.off_windows)

    def chunk_timeline(self) -> ChunkTimeline:
        return ChunkTimeline(self.sample_rate, jitter=self.timing_jitter, rate_tolerance=self.sample_rate_tolerance)

    def to_parameters(self) -> dict[str, Value]:
        """The flat ROS-style parameter values of this configuration (inverse of :meth:`from_parameters`), in the
        parameter table's order."""
        values: dict[str, Value] = {name: getattr(self, attribute) for attribute, name in SCALAR_FIELDS.items()}
        values.update(zip(BAND_PARAMETERS, self.band, strict=True))
        values.update({f"damper.{name}": getattr(self.damper, name) for name in DAMPER_FIELDS})
        values.update({f"control.{name}": getattr(self.control, name) for name in CONTROL_FIELDS})
        values.update({f"calibration.{name}": getattr(self.calibration, name) for name in CALIBRATION_FIELDS})
        values.update({name: getattr(self.model, field_name) for name, field_name in MODEL_FIELDS.items()})
        return {spec.name: values[spec.name] for spec in PARAMETERS}

    def stream_settings(self) -> tuple:
        """The settings a stream of samples is tied to: when they change, buffered samples are discarded."""
        return (self.sample_rate, self.measured_quantity, self.channel, self.window_size, self.hop, self.band,
                self.max_tones)

    def timing_settings(self) -> tuple:
        """The settings of the chunk-time checks: when they change, the checks start afresh (no stale verdict)."""
        return (self.gap_tolerance, self.sample_rate_tolerance, self.timing_jitter)

    def detection_settings(self) -> tuple:
        return (self.on_threshold, self.off_threshold, self.on_windows, self.off_windows)


class StreamParts(NamedTuple):
    """What a configuration's stream runs on (:meth:`MonitorConfig.stream_parts`)."""

    estimator: ToneEstimator
    buffer: StreamBuffer
    detector: SquealDetector
    timeline: ChunkTimeline


#: How long a change refused only by a rule between parameters is held [s]: a following change within this time
#: that makes it consistent applies both (see :func:`resolve_changes`).
HOLD_SECONDS = 1.0


@dataclass(frozen=True)
class ChangeDecision:
    """What to do with one request of live parameter changes (:func:`resolve_changes`).

    Attributes
    ----------
    apply : dict
        The values to set now, converted to their parameters' types (the request's, plus held ones it completes).
    held : dict
        The values held after this request (refused so far, waiting for a change that makes them consistent).
    refused : str or None
        Why the request is refused, or None when ``apply`` holds it.
    """

    apply: dict[str, Value]
    held: dict[str, Value]
    refused: str | None


def resolve_changes(current: Mapping[str, Value], held: Mapping[str, Value],
                    incoming: Mapping[str, Value]) -> ChangeDecision:
    """Decide a request of live parameter changes against the current values and the held ones.

    ``ros2 param load`` sends one parameter per request, so a file that is consistent as a whole can pass through
    inconsistent intermediate states, depending on its order (static friction 0.3 checked against the old dynamic
    0.35 before dynamic 0.2 arrives). Here a request is

    1. applied together with the held values, if all of them with the current ones form a valid configuration;
    2. else applied alone (the held values stay held), if it forms a valid configuration with the current values;
    3. else refused. When each of its values is valid on its own (only a rule between parameters is broken), it is
       held: the caller keeps it for :data:`HOLD_SECONDS`, and a later request that makes it consistent applies it.

    The node's parameters are only ever a valid configuration: a held value is not a parameter value, and nothing is
    predicted from it. A lone ``ros2 param set`` of an inconsistent value is refused (and expires unused).
    """
    try:
        checked: dict[str, Value] = {}
        for name, value in incoming.items():
            spec = SPECS.get(name)
            if spec is None:
                raise ValueError(f"unknown parameter {name}")
            if spec.read_only:
                raise ValueError(f"{name} is read-only: it is fixed at start-up")
            checked[name] = spec.check(value)
    except ValueError as error:
        return ChangeDecision({}, dict(held), str(error))
    together = {**held, **checked}
    try:
        MonitorConfig.from_parameters({**current, **together})
        return ChangeDecision(together, {}, None)
    except ValueError:
        pass
    try:
        MonitorConfig.from_parameters({**current, **checked})
    except ValueError as error:
        return ChangeDecision({}, together, f"{error} (held for {HOLD_SECONDS:g} s: applied if a following change "
                                            f"makes it consistent, as in a parameter file loaded one by one)")
    return ChangeDecision(checked, {name: value for name, value in held.items() if name not in checked}, None)


def flatten_parameters(tree: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Flatten nested YAML mappings into ROS's dotted parameter names."""
    flat: dict[str, Any] = {}
    for key, value in tree.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(flatten_parameters(value, prefix=f"{name}."))
        else:
            flat[name] = value
    return flat


def load_parameter_file(path: str | Path, node_name: str = "squeal_monitor") -> dict[str, Any]:
    """Read a ROS 2 parameter file (``node: ros__parameters: ...``) into flat parameter values.

    Accepts the node's own section, a ``/**`` wildcard section, or both (the node's own wins), like rcl does.
    Raises :class:`~frictiondamper_ros.errors.MissingPathError` for a missing file and
    :class:`~frictiondamper_ros.errors.InputError` (a ValueError) for one that is not a parameter file.
    """
    path = Path(path)
    try:
        document = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise MissingPathError(f"{path}: no such parameter file") from None
    except (OSError, yaml.YAMLError) as error:
        raise InputError(f"{path}: cannot read parameter file: {error}") from None
    if not isinstance(document, Mapping):
        raise InputError(f"{path}: not a ROS 2 parameter file (expected a mapping of node names)")
    values: dict[str, Any] = {}
    for section in ("/**", node_name, f"/{node_name}"):
        body = document.get(section)
        if isinstance(body, Mapping) and isinstance(body.get("ros__parameters"), Mapping):
            values.update(flatten_parameters(body["ros__parameters"]))
    if not values:
        raise InputError(f"{path}: no 'ros__parameters' for node {node_name!r}")
    return values
