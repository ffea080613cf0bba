"""Normal-force control of the ring damper from the monitor's windows (ROS-free).

The law is the coupled-wheel result (:func:`frictiondamper_ros.physics.coupled.suppression_condition`, README
"Coupled wheel + ring"): with the normal force tracking the optimum of the measured squeal, N = N_opt(X, f), the ring
dissipates e_d,max m ω² X² per cycle at every amplitude, against the wheel's net input π (c_n − c_w) ω X² (1 − …);
when m ω_w e_d,max ≥ π (c_n − c_w) the squeal therefore falls at every amplitude, down to the residual stick-slip
cycle X_res(N_min) of the smallest force. A force above N_opt(X) (the ring sticks longer) or below it (it slides
with less force) dissipates less: the optimum is the only force the result justifies, so there is no integral or
proportional gain to tune; ``gain`` (default 1) only scales N_opt, e.g. to stay on the sticking side of a flat
optimum.

Per analysed window (never per rejected chunk or re-evaluation), with Δt the time since the previous window:

track   a publishable squeal window (squeal detected, valid model state, not ERROR) whose regime is not
        "uncertain": target = clip(gain · N_opt, min_force, max_force); the command moves towards it by at most
        max_rate · Δt.
hold    a publishable window in the "uncertain" regime (the paper's γ < 1 stick-slip/sliding ambiguity: which
        branch the ring is on, hence whether N_opt helps, is not known), or a window without publishable squeal
        (quiet, rejected, no model state) within ``hold_time`` of the last tracked one: the command stays.
relax   no publishable squeal for ``hold_time``: the command moves towards min_force by at most max_rate · Δt.
        At N_min the residual cycle X_res(N_min) is the smallest the ring allows, and a new squeal grows from
        there, where tracking catches it again (the condition holds at every amplitude).

The command is always inside [min_force, max_force] and never changes faster than max_rate. Δt is capped at
:data:`MAX_STEP_INTERVAL`: after a pause in the stream the command does not jump.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from frictiondamper_ros.monitor import record_keys as keys

__all__ = ["MAX_STEP_INTERVAL", "ControlConfig", "ControlDecision", "ForceController"]

#: Longest time step the rate limit is applied over [s].
MAX_STEP_INTERVAL = 0.25

Action = Literal["track", "hold", "relax"]


@dataclass(frozen=True)
class ControlConfig:
    """Validated control settings (the ``control.*`` parameters of :mod:`frictiondamper_ros.monitor.parameter_table`).

    Attributes
    ----------
    enabled : bool
    min_force, max_force : float
        Command limits [N], 0 < min_force ≤ max_force.
    max_rate : float
        Largest command change [N/s], > 0.
    gain : float
        Command = gain · N_opt [-], > 0.
    hold_time : float
        Time without publishable squeal before relaxing [s], ≥ 0.
    """

    enabled: bool = False
    min_force: float = 5.0
    max_force: float = 5000.0
    max_rate: float = 200.0
    gain: float = 1.0
    hold_time: float = 0.2

    def __post_init__(self) -> None:
        if not 0.0 < self.min_force <= self.max_force < math.inf:
            raise ValueError(f"control.min_force must be in (0, control.max_force], got {self.min_force!r} "
                             f"(max_force {self.max_force!r})")
        for name, value in (("max_rate", self.max_rate), ("gain", self.gain)):
            if not 0.0 < value < math.inf:
                raise ValueError(f"control.{name} must be in (0, inf), got {value!r}")
        if not 0.0 <= self.hold_time < math.inf:
            raise ValueError(f"control.hold_time must be in [0, inf) s, got {self.hold_time!r}")

    def clip(self, force: float) -> float:
        return min(self.max_force, max(self.min_force, force))


@dataclass(frozen=True)
class ControlDecision:
    """The command after one window: value [N], what was done, and the target it moved towards [N] (None: held)."""

    command: float
    action: Action
    target: float | None

    def key_values(self) -> list[tuple[str, str]]:
        """For the window record."""
        items = [(keys.CONTROL_ACTION, self.action), (keys.NORMAL_FORCE_COMMAND, f"{self.command:.9g}")]
        if self.target is not None:
            items.append((keys.CONTROL_TARGET, f"{self.target:.9g}"))
        return items


class ForceController:
    """The law of the module docstring, one decision per analysed window.

    Parameters
    ----------
    config : ControlConfig
    """

    def __init__(self, config: ControlConfig) -> None:
        self.config = config
        self._command: float | None = None
        self._last_ns: int | None = None
        self._last_track_ns: int | None = None

    @property
    def command(self) -> float | None:
        """The last command [N], None before the first window."""
        return self._command

    def reconfigure(self, config: ControlConfig) -> None:
        """New limits and gains; the current command is clipped into the new limits at the next window."""
        self.config = config

    def reset(self, start_force: float | None = None) -> None:
        """Forget the history; the next window starts from ``start_force`` [N] (e.g. the applied force)."""
        self._command = None if start_force is None else float(start_force)
        self._last_ns = self._last_track_ns = None

    def update(self, stamp_ns: int, optimal_normal_force: float | None, regime: str | None,
               start_force: float) -> ControlDecision:
        """Decide the command after the window ending at ``stamp_ns`` [ns].

        Parameters
        ----------
        optimal_normal_force : float or None
            N_opt [N] of a publishable squeal window; None when the window has no publishable squeal.
        regime : str or None
            The ring's predicted regime for that window.
        start_force : float
            Where the command starts when there is none yet [N] (the actuator's applied force).
        """
        c = self.config
        previous = c.clip(start_force if self._command is None or not math.isfinite(self._command)
                          else self._command)
        dt = 0.0 if self._last_ns is None else min(max(stamp_ns - self._last_ns, 0) / 1e9, MAX_STEP_INTERVAL)
        self._last_ns = stamp_ns
        step = c.max_rate * dt
        usable = optimal_normal_force is not None and math.isfinite(optimal_normal_force)
        if usable and regime != "uncertain":
            self._last_track_ns = stamp_ns
            target = c.clip(c.gain * optimal_normal_force)
            action: Action = "track"
        elif usable or (self._last_track_ns is not None
                        and (stamp_ns - self._last_track_ns) / 1e9 < c.hold_time):
            if usable:
                self._last_track_ns = stamp_ns
            self._command = previous
            return ControlDecision(previous, "hold", None)
        else:
            target, action = c.min_force, "relax"
        command = c.clip(previous + min(step, max(-step, target - previous)))
        self._command = command
        return ControlDecision(command, action, target)
