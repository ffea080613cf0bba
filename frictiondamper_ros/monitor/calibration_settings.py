"""The live calibration stage's settings, the node's ``calibration.*`` parameters (no physics import).

Kept out of :mod:`frictiondamper_ros.monitor.calibration` (the stage, which identifies with the physics) so that
the parameter table (:mod:`frictiondamper_ros.monitor.parameter_table`) takes its defaults from here without loading
the physics. ``frictiondamper_ros.monitor.calibration`` exports the class too.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["CalibrationSettings"]


@dataclass(frozen=True)
class CalibrationSettings:
    """The live stage's settings: the node's ``calibration.*`` parameters.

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
    delay : float
        Stream time [s] after an event's end at which its calibration is applied: the first window stamped at or
        after it. The identification (0.3–0.8 s on a 2-core machine) runs meanwhile on a background worker, off the
        window path; the default leaves more than twice the worst of that. Being stream time, the point is the same
        live and offline, so a replay gives the live records; a machine slower than the delay waits there (a WARN).
    """

    enabled: bool = False
    events: int = 5
    forgetting: float = 0.7
    apply: bool = False
    quiet_windows: int = 5
    delay: float = 2.0

    def __post_init__(self) -> None:
        if not 1 <= self.events <= 1000 or not 1 <= self.quiet_windows <= 10000:
            raise ValueError("calibration.events and calibration.quiet_windows must be at least 1")
        if not 0.0 < self.forgetting <= 1.0:
            raise ValueError(f"calibration.forgetting must be in (0, 1], got {self.forgetting!r}")
        if not 0.0 <= self.delay <= 60.0:
            raise ValueError(f"calibration.delay must be in [0, 60] s, got {self.delay!r}")
