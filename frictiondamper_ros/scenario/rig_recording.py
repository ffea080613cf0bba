"""A wheel-rig run written to a bag, ROS-free: the rig's accelerometer, its applied force and its truth.

:func:`record_rig_run` advances :class:`~.rig.WheelRig` chunk by chunk under a force schedule (the actuator is
commanded at the listed instants) and writes what the wheel_rig node publishes: ``/vibration`` (Float32MultiArray,
log time = the chunk's last sample), ``/damper/applied_normal_force`` [N] and the truth topics ``/rig/wheel_amplitude``
[m], ``/rig/frequency`` [Hz], ``/rig/ring_power`` [W] (Float64, one per chunk). The rig's parameters, which a
calibration is to find, go to the bag's metadata ``custom_data`` as ``frictiondamper.truth.<name>``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from frictiondamper_ros.bag import cdr
from frictiondamper_ros.bag.writer import BagWriter
from frictiondamper_ros.scenario.rig import RigConfig, WheelRig
from frictiondamper_ros.scenario.simulator import FLOAT32_MULTI_ARRAY, FLOAT64

__all__ = ["RIG_TRUTH_PREFIX", "RigRecording", "record_rig_run", "record_scenario", "rig_truth"]

#: custom_data key prefix of the rig's parameters in a recording's metadata.
RIG_TRUTH_PREFIX = "frictiondamper.truth."
#: The rig's epoch in the bag [ns]: a fixed, plausible wall-clock start (2026-01-01T00:00:00Z).
START_NS = 1_767_225_600_000_000_000
_TRUTH_TOPICS = ("/rig/wheel_amplitude", "/rig/frequency", "/rig/ring_power")


@dataclass(frozen=True)
class RigRecording:
    """What :func:`record_rig_run` wrote: the bag, its chunk count and duration [s], the rig's parameters."""

    path: Path
    chunks: int
    duration: float
    truth: dict[str, Any]


def record_rig_run(parameters: Mapping[str, Any], schedule: Sequence[tuple[float, float]], duration: float,
                   output: str | Path, *, overwrite: bool = False) -> RigRecording:
    """Run the rig for ``duration`` [s], commanding force N [N] from time t [s] for each (t, N) of ``schedule``.

    ValueError for a bad parameter, schedule or duration (nothing written).
    """
    config = RigConfig.from_parameters(parameters)
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0.0):
        raise ValueError(f"duration must be in (0, inf) s, got {duration!r}")
    steps = sorted((float(t), float(n)) for t, n in schedule)
    if any(not (math.isfinite(t) and math.isfinite(n) and n > 0.0) for t, n in steps):
        raise ValueError("schedule: each (time [s], force [N]) must be finite with force > 0")
    rig = WheelRig(config)
    truth = config.to_parameters()
    custom = {RIG_TRUTH_PREFIX + name: repr(value) for name, value in truth.items()}
    custom[RIG_TRUTH_PREFIX + "schedule"] = repr(steps)
    chunks = math.ceil(duration / config.chunk_duration)
    with BagWriter(output, overwrite=overwrite, custom_data=custom, staged=True) as bag:
        bag.add_topic("/vibration", FLOAT32_MULTI_ARRAY)
        for name in ("/damper/applied_normal_force", *_TRUTH_TOPICS):
            bag.add_topic(name, FLOAT64)
        pending = list(steps)
        for _ in range(chunks):
            now = rig.chunks_produced * config.chunk_duration
            while pending and pending[0][0] <= now:
                rig.actuator.set_command(pending.pop(0)[1])
            chunk = rig.next_chunk()
            stamp = START_NS + round(chunk.end_time * 1e9)
            bag.write("/vibration", cdr.float32_multi_array(chunk.acceleration, "samples"), stamp, stamp)
            for name, value in zip(("/damper/applied_normal_force", *_TRUTH_TOPICS),
                                   (chunk.applied_force, chunk.wheel_amplitude, chunk.frequency, chunk.ring_power),
                                   strict=True):
                bag.write(name, cdr.float64(value), stamp, stamp)
    return RigRecording(Path(output), chunks, chunks * config.chunk_duration, truth)


def rig_truth(custom_data: Mapping[str, str]) -> dict[str, Any]:
    """The rig parameters a recording's metadata ``custom_data`` carries (empty if none)."""
    import ast

    return {key[len(RIG_TRUTH_PREFIX):]: ast.literal_eval(value) for key, value in custom_data.items()
            if key.startswith(RIG_TRUTH_PREFIX)}


def record_scenario(scenario: str | Path, output: str | Path, *, overwrite: bool = False) -> RigRecording:
    """:func:`record_rig_run` of a scenario file: ``duration`` [s], ``schedule`` [[t s, N], ...] and ``rig``
    (nested wheel_rig parameters), as in ``bags/calibration/scenario.yaml``. ValueError names what is wrong."""
    import yaml

    from frictiondamper_ros.monitor.config import flatten_parameters

    try:
        document = yaml.safe_load(Path(scenario).read_text())
    except (OSError, yaml.YAMLError) as error:
        raise ValueError(f"{scenario}: cannot read: {error}") from None
    if not isinstance(document, Mapping) or not isinstance(document.get("rig", {}), Mapping):
        raise ValueError(f"{scenario}: expected a mapping with duration, schedule and rig")
    return record_rig_run(flatten_parameters(document.get("rig", {})), document.get("schedule") or [],
                          document.get("duration"), output, overwrite=overwrite)
