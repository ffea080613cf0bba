"""Squeal growth rate: the slope of the log amplitude over the last squeal windows (ROS-free).

For windows i = 1 … n with end times t_i [s] and displacement amplitudes X_i ± σ_i [m], the growth rate is the
weighted least-squares slope of y_i = ln X_i against t_i, with weights w_i = 1 / σ_y,i², σ_y,i = σ_i / X_i (the
estimator's CRLB, propagated to the log):

    λ = Σ w (t − t̄)(y − ȳ) / Σ w (t − t̄)²     [1/s]      (t̄, ȳ weighted means)
    σ_λ² = s² / Σ w (t − t̄)²,   s² = max(1, χ² / (n − 2))  (χ² = Σ w (y − ȳ − λ (t − t̄))²; s² = 1 for n = 2)

The CRLB only covers the estimator's noise: a squeal whose amplitude wanders from window to window (stick-slip,
modulation) scatters more, and the residual scale s² widens σ_λ accordingly. λ > 0: the squeal is building
(X ∝ e^{λt}); λ < 0: it is dying. A window without publishable squeal, or a stream restart, starts the history
afresh, so a slope never spans two squeal events.
"""

from __future__ import annotations

import collections
import math
from dataclasses import dataclass

import numpy as np

from frictiondamper_ros.monitor import record_keys as keys
from frictiondamper_ros.monitor.pipeline import MonitorResult

__all__ = ["DEFAULT_GROWTH_WINDOWS", "GrowthRate", "GrowthTracker", "log_amplitude_slope"]

#: Windows the slope is fitted over (8 windows of 4096 at hop 2048 and 51.2 kHz: the last 0.36 s).
DEFAULT_GROWTH_WINDOWS = 8


@dataclass(frozen=True)
class GrowthRate:
    """Slope of ln(amplitude) over the last windows.

    Attributes
    ----------
    rate : float
        λ [1/s].
    rate_std : float
        σ_λ [1/s].
    windows : int
        Windows fitted (≥ 2).
    span : float
        t_n − t_1 [s].
    """

    rate: float
    rate_std: float
    windows: int
    span: float

    def key_values(self) -> list[tuple[str, str]]:
        """For the window record."""
        return [(keys.GROWTH_RATE, f"{self.rate:.6g}"), (keys.GROWTH_RATE_STD, f"{self.rate_std:.3g}"),
                (keys.GROWTH_WINDOWS, str(self.windows)), (keys.GROWTH_SPAN, f"{self.span:.4g}")]


def log_amplitude_slope(times: np.ndarray, amplitudes: np.ndarray, amplitude_stds: np.ndarray) -> GrowthRate:
    """Weighted slope of ln(amplitude) against time (see the module docstring).

    Parameters
    ----------
    times : array [s], at least two distinct values.
    amplitudes : array [m], > 0.
    amplitude_stds : array [m], ≥ 0 (a zero σ is floored at 1e-12 of the amplitude).
    """
    t, x, s = (np.asarray(a, dtype=float) for a in (times, amplitudes, amplitude_stds))
    if t.ndim != 1 or not t.size == x.size == s.size or t.size < 2:
        raise ValueError("times, amplitudes and amplitude_stds must be 1-D of one length >= 2")
    if not (np.all(np.isfinite(t)) and np.all(x > 0.0) and np.all(np.isfinite(x)) and np.all(s >= 0.0)):
        raise ValueError("amplitudes must be finite and > 0, stds >= 0, times finite")
    y = np.log(x)
    sigma = np.maximum(s / x, 1e-12)
    w = 1.0 / sigma**2
    t_mean, y_mean = np.average(t, weights=w), np.average(y, weights=w)
    sxx = float(np.sum(w * (t - t_mean) ** 2))
    if not sxx > 0.0:
        raise ValueError("times must not all be equal")
    slope = float(np.sum(w * (t - t_mean) * (y - y_mean)) / sxx)
    scale = 1.0
    if t.size > 2:
        chi2 = float(np.sum(w * (y - y_mean - slope * (t - t_mean)) ** 2))
        scale = max(1.0, chi2 / (t.size - 2))
    return GrowthRate(slope, math.sqrt(scale / sxx), int(t.size), float(t[-1] - t[0]))


class GrowthTracker:
    """Keeps the last ``windows`` squeal windows' amplitudes and gives the growth rate after each.

    Parameters
    ----------
    windows : int
        History length (≥ 2).
    """

    def __init__(self, windows: int = DEFAULT_GROWTH_WINDOWS) -> None:
        if isinstance(windows, bool) or not isinstance(windows, int) or windows < 2:
            raise ValueError(f"windows must be an integer >= 2, got {windows!r}")
        self._history: collections.deque[tuple[float, float, float]] = collections.deque(maxlen=windows)

    def reset(self) -> None:
        self._history.clear()

    def update(self, stamp_ns: int, amplitude: float | None, amplitude_std: float | None) -> GrowthRate | None:
        """Add one window: its end time [ns] and amplitude ± σ [m], or None for a window without squeal (which
        clears the history). Returns the growth rate once two squeal windows are at hand, else None."""
        if amplitude is None or not (math.isfinite(amplitude) and amplitude > 0.0):
            self.reset()
            return None
        std = amplitude_std if amplitude_std is not None and math.isfinite(amplitude_std) else 0.0
        if self._history and stamp_ns / 1e9 <= self._history[-1][0]:
            self.reset()  # time went backwards or repeated: a new stream
        self._history.append((stamp_ns / 1e9, amplitude, std))
        if len(self._history) < 2:
            return None
        t, x, s = np.array(self._history).T
        return log_amplitude_slope(t - t[0], x, s)

    def observe(self, result: MonitorResult) -> GrowthRate | None:
        """Feed one pipeline result: a publishable squeal window adds its amplitude, any other window or a rejected
        chunk clears the history, a re-evaluation changes nothing. Returns the growth rate to publish with it."""
        if result.kind == "reconfigure":
            return None
        if result.kind != "window" or not result.publishable:
            self.reset()
            return None
        return self.update(result.stamp_ns, result.tone.displacement_amplitude, result.tone.displacement_amplitude_std)
