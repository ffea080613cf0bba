"""Closed loop with live calibration (ROS-free): the wheel rig and a monitor session whose configured ring friction
may be wrong (issue 23 item 4).

The run, in the rig's time: a first squeal event at the initial force with control off (onset, then a plateau);
at ``event_end`` the rig's self-excitation stops, so the squeal dies and the event ends (its calibration follows
``calibration.delay`` later); at ``loop_start`` the self-excitation comes back as ``loop_negative_damping``, and
at ``control_start`` (once that squeal is established) the monitor's control is enabled. A squeal the ring can
kill is then suppressed and the command relaxes to its minimum; a stronger one saturates (van der Pol) and the
command settles at the optimum for its amplitude, which rests on the monitor's μs: that is the steady force the
calibration must get right.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from frictiondamper_ros.monitor import MonitorConfig
from frictiondamper_ros.monitor.session import MonitorSession
from frictiondamper_ros.monitor.topics import CALIBRATION_TOPIC
from frictiondamper_ros.scenario.rig import RigConfig, WheelRig

__all__ = ["CalibratedLoop", "run_calibrated_loop"]


@dataclass(frozen=True, eq=False)
class CalibratedLoop:
    """Per rig chunk: end time [s], true amplitude [m], applied force [N]; the times [s] of ~/calibration
    records; ``control_start`` [s]."""

    time: np.ndarray
    amplitude: np.ndarray
    applied_force: np.ndarray
    calibration_times: tuple[float, ...]
    control_start: float

    def steady_force(self, last: float = 1.0) -> float:
        """Mean applied force over the run's last ``last`` seconds [N]."""
        return float(np.mean(self.applied_force[self.time > self.time[-1] - last]))

    def suppression_time(self, detection: float) -> float:
        """Seconds from ``control_start`` until the amplitude stays below ``detection`` [m] (NaN if it never does)."""
        above = np.flatnonzero((self.amplitude >= detection) & (self.time >= self.control_start))
        if above.size == 0:
            return 0.0
        last = above[-1]
        return float(self.time[last + 1] - self.control_start) if last + 1 < self.time.size else float("nan")


def run_calibrated_loop(rig: Mapping[str, Any], monitor: Mapping[str, Any], *, event_end: float,
                        loop_start: float, loop_negative_damping: float, control_start: float,
                        duration: float) -> CalibratedLoop:
    """The run of the module docstring: ``rig`` and ``monitor`` are flat parameter maps (wheel_rig's and
    squeal_monitor's names); the monitor's control starts disabled whatever ``monitor`` says."""
    base = RigConfig.from_parameters(rig)
    wheel_rig = WheelRig(base)
    config = MonitorConfig.from_parameters(monitor)
    session = MonitorSession(replace(config, control=replace(config.control, enabled=False)))
    phases = [(event_end, {"excitation.negative_damping_ratio": 0.0}),
              (loop_start, {"excitation.negative_damping_ratio": loop_negative_damping}), (control_start, None)]
    rows, calibrations = [], []
    for _ in range(round(duration / base.chunk_duration)):
        chunk = wheel_rig.next_chunk()
        stamp_ns = round(chunk.end_time * 1e9)
        while phases and chunk.end_time >= phases[0][0]:
            _, change = phases.pop(0)
            if change is not None:
                wheel_rig.reconfigure(RigConfig.from_parameters({**rig, **change}))
            else:
                session.reconfigure(replace(session.config, control=replace(session.config.control, enabled=True)),
                                    stamp_ns)
        session.apply_normal_force(chunk.applied_force)
        step = session.process_chunk(chunk.acceleration, stamp_ns)
        calibrations += [chunk.end_time for record in step.records if record.topic == CALIBRATION_TOPIC]
        for outcome in step.outcomes:
            if outcome.control is not None:
                wheel_rig.actuator.set_command(outcome.control.command)
        rows.append((chunk.end_time, chunk.wheel_amplitude, chunk.applied_force))
    t, x, n = (np.array(column) for column in zip(*rows, strict=True))
    return CalibratedLoop(t, x, n, tuple(calibrations), control_start)
