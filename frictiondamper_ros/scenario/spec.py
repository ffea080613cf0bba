"""Squeal scenarios: a small YAML file describing, segment by segment, what a wheel accelerometer sees.

Example (``bags/curve_squeal/scenario.yaml``)::

    name: curve_squeal
    start_time: 2026-03-02T08:15:00Z   # time of the first sample: ISO 8601 (UTC) or seconds since the epoch
    seed: 1                            # default seed (``frictiondamper simulate --seed`` overrides it)
    sample_rate: 51200.0               # Hz
    chunk_samples: 1024                # samples per Float32MultiArray message
    squeal_threshold: 20.0             # m/s², fundamental amplitude from which a mode is squeal in truth
    rolling_noise: {rms: 3.0, corner_frequency: 1500.0, order: 2}   # broadband, low-pass coloured [m/s², Hz]
    sensor_noise_rms: 0.3              # m/s², white
    modes:
      - {name: axial_0_3, harmonics: [0.12, 0.04]}   # 2nd, 3rd ... harmonic amplitude / fundamental
    segments:
      - duration: 1.5                  # s; no mode listed: rolling without squeal
      - duration: 0.4
        modes:
          axial_0_3: {frequency: 3215.0, amplitude: [5.0, 400.0], growth: exponential}
      - duration: 2.5
        modes:
          axial_0_3: {frequency: [3215.0, 3240.0], amplitude: 400.0,
                      modulation_depth: 0.15, modulation_frequency: 1.3}
      - duration: 0.2
        dropout: true                  # the sensor link loses these chunks (no messages)

A value given as ``[start, end]`` ramps over the segment (linearly, or geometrically with ``growth:
exponential``); a single number holds. A segment may override ``rolling_noise_rms`` (also a ramp). The
amplitude of a mode is that of its fundamental, ``A(t) = ramp(t) * (1 + m sin(2π f_m (t - t_segment)))`` with
modulation depth ``m`` and frequency ``f_m``. A mode not listed in a segment is silent there.
"""

from __future__ import annotations

import calendar
import datetime
import decimal
import math
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

__all__ = [
    "Mode",
    "ModeSegment",
    "Ramp",
    "RollingNoise",
    "Scenario",
    "ScenarioSegment",
    "load_scenario",
    "parse_scenario",
]

_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")


@dataclass(frozen=True)
class Ramp:
    """A value over a segment: ``start`` at its beginning, ``end`` at its end.

    ``growth="linear"`` interpolates linearly, ``"exponential"`` geometrically (both ends > 0).
    """

    start: float
    end: float
    growth: str = "linear"

    def at(self, fraction: Any) -> Any:
        """Value at ``fraction`` in [0, 1] of the segment (scalar or numpy array)."""
        if self.start == self.end:
            return self.start + 0.0 * fraction
        if self.growth == "exponential":
            return self.start * (self.end / self.start) ** fraction
        return self.start + (self.end - self.start) * fraction


@dataclass(frozen=True)
class ModeSegment:
    """A mode within one segment: frequency [Hz], fundamental amplitude [m/s²] and its modulation."""

    frequency: Ramp
    amplitude: Ramp
    modulation_depth: float = 0.0
    modulation_frequency: float = 0.0


@dataclass(frozen=True)
class ScenarioSegment:
    """A stretch of the scenario [s]; ``rolling_noise_rms`` None keeps the scenario's level."""

    duration: float
    modes: Mapping[str, ModeSegment]
    rolling_noise_rms: Ramp | None = None
    dropout: bool = False


@dataclass(frozen=True)
class Mode:
    """A squeal mode: a name (ROS name token) and harmonic amplitudes relative to the fundamental (2nd, 3rd...)."""

    name: str
    harmonics: tuple[float, ...] = ()


@dataclass(frozen=True)
class RollingNoise:
    """Broadband rolling noise: RMS [m/s²] after a Butterworth low-pass of ``order`` at ``corner_frequency`` [Hz]."""

    rms: float
    corner_frequency: float
    order: int = 2


@dataclass(frozen=True)
class Scenario:
    """A whole scenario (see the module docstring for the file format)."""

    name: str
    start_time_ns: int
    sample_rate: float
    chunk_samples: int
    seed: int
    squeal_threshold: float
    rolling_noise: RollingNoise
    sensor_noise_rms: float
    modes: tuple[Mode, ...]
    segments: tuple[ScenarioSegment, ...]
    description: str = ""
    topic: str = "vibration"
    layout_label: str = "samples"

    @property
    def duration(self) -> float:
        """Total duration of the segments [s]."""
        return math.fsum(segment.duration for segment in self.segments)


class _Fields:
    """Reads a mapping, naming the path of each field in errors."""

    def __init__(self, node: Any, where: str, source: str) -> None:
        if not isinstance(node, Mapping):
            raise ValueError(f"{source}: {where or 'the scenario'} must be a mapping, got {type(node).__name__}")
        self.node, self.where, self.source = node, where, source
        self.used: set[str] = set()

    def path(self, key: str) -> str:
        return f"{self.where}.{key}" if self.where else key

    def fail(self, key: str, expectation: str, value: Any) -> ValueError:
        return ValueError(f"{self.source}: {self.path(key)} must be {expectation}, got {value!r}")

    def get(self, key: str, default: Any = ...) -> Any:
        self.used.add(key)
        if key not in self.node:
            if default is ...:
                raise ValueError(f"{self.source}: {self.path(key)} is missing")
            return default
        return self.node[key]

    def number(self, key: str, default: Any = ..., *, low: float | None = None, high: float | None = None,
               low_open: bool = False, high_open: bool = False) -> float:
        value = self.get(key, default)
        return self.check(key, value, low, high, low_open, high_open)

    def integer(self, key: str, default: Any = ..., *, low: int, high: int | None = None) -> int:
        """An integer (not a bool) in [low, high] (no upper bound when ``high`` is None)."""
        value = self.get(key, default)
        expectation = f"an integer >= {low}" if high is None else f"an integer in [{low}, {high}]"
        if isinstance(value, bool) or not isinstance(value, int) or value < low or (high is not None and value > high):
            raise self.fail(key, expectation, value)
        return value

    def check(self, key: str, value: Any, low: float | None, high: float | None, low_open: bool = False,
              high_open: bool = False) -> float:
        left = "(" if low_open else "["
        right = ")" if high_open else "]"
        expectation = f"a number in {left}{'-inf' if low is None else low}, {'inf' if high is None else high}{right}"
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            raise self.fail(key, expectation, value)
        if low is not None and (value < low or (low_open and value == low)):
            raise self.fail(key, expectation, value)
        if high is not None and (value > high or (high_open and value == high)):
            raise self.fail(key, expectation, value)
        return float(value)

    def ramp(self, key: str, growth: str, **bounds: Any) -> Ramp:
        """A number (held) or a ``[start, end]`` pair, each within ``bounds`` (those of :meth:`check`)."""
        value = self.get(key)
        if isinstance(value, Sequence) and not isinstance(value, str):
            if len(value) != 2:
                raise self.fail(key, "a number or a [start, end] pair", value)
            start, end = (self.check(key, v, **bounds) for v in value)
        else:
            start = end = self.check(key, value, **bounds)
        if growth == "exponential" and (start <= 0 or end <= 0):
            raise self.fail(key, "> 0 at both ends with growth: exponential", value)
        return Ramp(start, end, growth)

    def finish(self) -> None:
        unknown = sorted(set(self.node) - self.used)
        if unknown:
            raise ValueError(f"{self.source}: unknown field(s) {', '.join(self.path(str(k)) for k in unknown)}")


def _start_time_ns(fields: _Fields) -> int:
    value = fields.get("start_time")
    if isinstance(value, str):
        try:
            value = datetime.datetime.fromisoformat(value.replace("Z", "+00:00"))
        except ValueError:
            raise fields.fail("start_time", "an ISO 8601 time or seconds since the epoch", value) from None
    if isinstance(value, datetime.date) and not isinstance(value, datetime.datetime):
        value = datetime.datetime(value.year, value.month, value.day)
    if isinstance(value, datetime.datetime):
        if value.tzinfo is not None:
            value = value.astimezone(datetime.UTC).replace(tzinfo=None)
        seconds = calendar.timegm(value.timetuple())
        nanoseconds = seconds * 1_000_000_000 + value.microsecond * 1000
    elif isinstance(value, int) and not isinstance(value, bool):
        nanoseconds = value * 1_000_000_000
    elif isinstance(value, float) and math.isfinite(value):
        nanoseconds = round(decimal.Decimal(repr(value)) * 1_000_000_000)  # as written, not as binary
    else:
        raise fields.fail("start_time", "an ISO 8601 time or seconds since the epoch", value)
    if not 0 <= nanoseconds < 2**63:
        raise fields.fail("start_time", "after 1970 and before 2262", value)
    return nanoseconds


def _scenario_name(top: _Fields) -> str:
    """The scenario's ``name``: a non-empty string."""
    name = top.get("name")
    if not isinstance(name, str) or not name:
        raise top.fail("name", "a non-empty string", name)
    return name


def _rolling_noise(top: _Fields, nyquist: float) -> RollingNoise:
    """The ``rolling_noise`` section: RMS, a low-pass corner below Nyquist and the filter order."""
    rolling = _Fields(top.get("rolling_noise"), "rolling_noise", top.source)
    order = rolling.integer("order", 2, low=1, high=8)
    noise = RollingNoise(
        rms=rolling.number("rms", low=0.0),
        corner_frequency=rolling.number("corner_frequency", low=1.0, high=nyquist, high_open=True),
        order=order,
    )
    rolling.finish()
    return noise


def _mode(fields: _Fields) -> Mode:
    """One entry of ``modes``: a ROS name token and harmonic amplitudes in [0, 1] relative to the fundamental."""
    name = fields.get("name")
    if not isinstance(name, str) or not _NAME.match(name):
        raise fields.fail("name", "a name of letters, digits and _ starting with a letter", name)
    harmonics = fields.get("harmonics", [])
    if not isinstance(harmonics, list):
        raise fields.fail("harmonics", "a list of relative amplitudes", harmonics)
    mode = Mode(name, tuple(fields.check(f"harmonics[{k}]", h, 0.0, 1.0) for k, h in enumerate(harmonics)))
    fields.finish()
    return mode


def _modes(top: _Fields) -> tuple[Mode, ...]:
    """The ``modes`` list, each mode validated, their names distinct."""
    raw_modes = top.get("modes", [])
    if not isinstance(raw_modes, list):
        raise top.fail("modes", "a list", raw_modes)
    modes = tuple(_mode(_Fields(raw, f"modes[{i}]", top.source)) for i, raw in enumerate(raw_modes))
    names = [mode.name for mode in modes]
    if len(set(names)) != len(names):
        raise top.fail("modes", "modes with distinct names", names)
    return modes


def _mode_segment(mode: _Fields, nyquist: float) -> ModeSegment:
    """A mode within a segment: frequency below Nyquist, amplitude with its growth law, modulation."""
    growth = mode.get("growth", "linear")
    if growth not in ("linear", "exponential"):
        raise mode.fail("growth", "linear or exponential", growth)
    frequency = mode.ramp("frequency", "linear", low=0.0, high=nyquist, low_open=True, high_open=True)
    amplitude = mode.ramp("amplitude", growth, low=0.0, high=1e5)
    segment = ModeSegment(
        frequency=frequency,
        amplitude=amplitude,
        modulation_depth=mode.number("modulation_depth", 0.0, low=0.0, high=1.0, high_open=True),
        modulation_frequency=mode.number("modulation_frequency", 0.0, low=0.0, high=nyquist),
    )
    mode.finish()
    return segment


def _segment_modes(fields: _Fields, names: Sequence[str], nyquist: float) -> dict[str, ModeSegment]:
    """A segment's ``modes`` mapping: each key one of the scenario's ``names``, each value a mode segment."""
    raw_segment_modes = fields.get("modes", {})
    segment_fields = _Fields(raw_segment_modes, fields.path("modes"), fields.source)
    segment_modes = {}
    for mode_name in raw_segment_modes:
        if mode_name not in names:
            raise ValueError(f"{fields.source}: {segment_fields.path(str(mode_name))} is not a mode listed in modes")
        mode = _Fields(segment_fields.get(mode_name), segment_fields.path(mode_name), fields.source)
        segment_modes[mode_name] = _mode_segment(mode, nyquist)
    return segment_modes


def _segment(fields: _Fields, names: Sequence[str], nyquist: float) -> ScenarioSegment:
    """One entry of ``segments``: duration, dropout, rolling-noise level and the modes sounding in it."""
    duration = fields.number("duration", low=0.0, low_open=True, high=3600.0)
    dropout = fields.get("dropout", False)
    if not isinstance(dropout, bool):
        raise fields.fail("dropout", "true or false", dropout)
    level = None  # absent: the scenario's level; `rolling_noise_rms: null` is an error, as in any other field
    if "rolling_noise_rms" in fields.node:
        level = fields.ramp("rolling_noise_rms", "linear", low=0.0, high=None)
    segment_modes = _segment_modes(fields, names, nyquist)
    fields.finish()
    return ScenarioSegment(duration, segment_modes, level, dropout)


def _segments(top: _Fields, names: Sequence[str], nyquist: float) -> tuple[ScenarioSegment, ...]:
    """The ``segments`` list: non-empty, each segment validated against the scenario's mode ``names``."""
    raw_segments = top.get("segments")
    if not isinstance(raw_segments, list) or not raw_segments:
        raise top.fail("segments", "a non-empty list", raw_segments)
    return tuple(_segment(_Fields(raw, f"segments[{i}]", top.source), names, nyquist)
                 for i, raw in enumerate(raw_segments))


def _text(top: _Fields, key: str, default: str) -> str:
    """An optional string field (``description``, ``topic``, ``layout_label``)."""
    value = top.get(key, default)
    if not isinstance(value, str):
        raise top.fail(key, "a string", value)
    return value


def parse_scenario(node: Any, source: str = "scenario") -> Scenario:
    """Validate a scenario mapping (as loaded from YAML) into a :class:`Scenario`.

    Raises
    ------
    ValueError
        One line naming the file, the field and its valid range.
    """
    top = _Fields(node, "", source)
    name = _scenario_name(top)
    sample_rate = top.number("sample_rate", 51200.0, low=1000.0, high=1e7)
    nyquist = sample_rate / 2
    chunk_samples = top.integer("chunk_samples", 1024, low=16, high=2**20)
    seed = top.integer("seed", 0, low=0)
    rolling_noise = _rolling_noise(top, nyquist)
    modes = _modes(top)
    segments = _segments(top, [mode.name for mode in modes], nyquist)
    description = _text(top, "description", "")
    topic = _text(top, "topic", "vibration")
    layout_label = _text(top, "layout_label", "samples")
    scenario = Scenario(
        name=name,
        start_time_ns=_start_time_ns(top),
        sample_rate=sample_rate,
        chunk_samples=chunk_samples,
        seed=seed,
        squeal_threshold=top.number("squeal_threshold", low=0.0, low_open=True),
        rolling_noise=rolling_noise,
        sensor_noise_rms=top.number("sensor_noise_rms", 0.0, low=0.0),
        modes=modes,
        segments=segments,
        description=description.strip(),
        topic=topic,
        layout_label=layout_label,
    )
    top.finish()
    if scenario.duration * sample_rate < chunk_samples:
        raise ValueError(f"{source}: segments last {scenario.duration} s, less than one chunk")
    return scenario


def load_scenario(path: str | os.PathLike[str]) -> Scenario:
    """Read and validate a scenario YAML file.

    Raises
    ------
    ValueError
        If the file does not parse or a field is invalid (one line naming the file and the field).
    """
    path = Path(path)
    try:
        node = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as error:
        raise ValueError(f"{path}: cannot read ({error.strerror or error})") from error
    except yaml.YAMLError as error:
        raise ValueError(f"{path}: not valid YAML ({error})") from error
    return parse_scenario(node, str(path))
