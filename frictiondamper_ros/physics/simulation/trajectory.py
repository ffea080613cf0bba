"""A simulated motion of the friction damper: :func:`simulate_motion` → :class:`Trajectory` (López et al. 2004).

:func:`simulate_motion` runs the exact event-driven propagation of :mod:`.events` from an arbitrary initial state;
:class:`Trajectory` holds its stick and slip phases and evaluates the block's state, the energy per base period
(Eqs. 19, 20) and the switching instants from the phase solutions of :mod:`..kernel`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from frictiondamper_ros.physics.kernel import Segment, slip_basis_array, stick_state
from frictiondamper_ros.physics.parameters import OperatingPoint, require_finite
from frictiondamper_ros.physics.simulation.events import (
    TWO_PI,
    ArrestRule,
    FrictionConstants,
    check_arrest,
    check_point,
    friction_constants,
    propagate,
    segment_budget,
)

__all__ = ["Trajectory", "simulate_motion"]


def _states_on_segments(
    co: FrictionConstants, segments: tuple[Segment, ...], tau: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    starts = np.array([s.tau_start for s in segments])
    index = np.clip(np.searchsorted(starts, tau, side="right") - 1, 0, len(segments) - 1)
    x = np.empty_like(tau)
    v = np.empty_like(tau)
    kinds = np.array([s.kind == "slip" for s in segments])
    tau_s = starts[index]
    x_s = np.array([s.x_start for s in segments])[index]
    v_s = np.array([s.v_start for s in segments])[index]
    force = np.array([co.f_d * s.direction for s in segments])[index]
    slip = kinds[index]
    stick = ~slip
    if np.any(stick):
        x[stick], v[stick] = stick_state(tau_s[stick], x_s[stick], tau[stick], np.sin, np.cos)
    if np.any(slip):
        p, g, gp, G1 = slip_basis_array(co.slip, tau[slip] - tau_s[slip])
        x[slip] = x_s[slip] * p + v_s[slip] * g + force[slip] * G1
        v[slip] = -co.slip.k * x_s[slip] * g + v_s[slip] * gp + force[slip] * g
    return x, v


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A simulated motion: the sequence of stick and slip phases from ``tau0`` to ``tau_end``.

    Attributes
    ----------
    point : OperatingPoint
        Operating point (f_s, γ, r, ζ).
    arrest : {"static", "dynamic"}
        Rule applied at zeros of relative velocity with f_d < |F_req| ≤ f_s (module docstring).
    segments : tuple of Segment
        Consecutive phases; the last one is cut at ``tau_end`` (it may continue physically).
    tau0, tau_end : float
        Simulated interval.
    """

    point: OperatingPoint
    arrest: str
    segments: tuple[Segment, ...]
    tau0: float
    tau_end: float

    def state_at(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Block state (x, v = dx/dτ) at the instants ``tau`` (exact, from the phase solutions; Figs. 3, 4).

        Raises ValueError when an instant lies outside [tau0, tau_end].
        """
        tau = np.asarray(tau, dtype=float)
        outside = tau.size and (tau.min() < self.tau0 - 1e-12 or tau.max() > self.tau_end + 1e-12)
        if not np.all(np.isfinite(tau)) or outside:
            raise ValueError(f"tau must lie in [{self.tau0:g}, {self.tau_end:g}]")
        flat = tau.ravel()
        x, v = _states_on_segments(friction_constants(self.point), self.segments, flat)
        return x.reshape(tau.shape), v.reshape(tau.shape)

    def energy_per_period(self) -> np.ndarray:
        """e_d over each complete base period [tau0 + 2πk, tau0 + 2π(k+1)], normalized by m ω0² X0² (Eqs. 19, 20)."""
        count = math.floor((self.tau_end - self.tau0) / TWO_PI + 1e-9)
        co = friction_constants(self.point)
        bounds = self.tau0 + TWO_PI * np.arange(count + 1)
        out = np.zeros(count)
        if count == 0:
            return out
        xb, _ = _states_on_segments(co, self.segments, bounds)
        f_d = self.point.f_d
        for seg in self.segments:
            if seg.kind != "slip":
                continue
            first = math.floor((seg.tau_start - self.tau0) / TWO_PI)
            last = math.floor((seg.tau_end - self.tau0) / TWO_PI - 1e-12)
            first = max(first, 0)
            last = min(last, count - 1)
            for k in range(first, last + 1):
                lo, hi = bounds[k], bounds[k + 1]
                if seg.tau_start >= lo:
                    a_tau, a_x = seg.tau_start, seg.x_start
                else:
                    a_tau, a_x = lo, xb[k]
                if seg.tau_end <= hi:
                    b_tau, b_x = seg.tau_end, seg.x_end
                else:
                    b_tau, b_x = hi, xb[k + 1]
                if b_tau > a_tau:
                    out[k] += f_d * abs((math.sin(b_tau) - b_x) - (math.sin(a_tau) - a_x))
        return out

    def friction_sign_changes(self) -> np.ndarray:
        """Instants τ where the friction force changes sign while slipping (slip → reversed slip events).

        In continuous sliding these are the velocity extrema of the block (times t1 of Sec. 2.1); their spacings
        divided by π (half cycle) and 2π (full cycle) are the quantities of Fig. 4.
        """
        times = [
            a.tau_end
            for a, b in zip(self.segments[:-1], self.segments[1:], strict=True)
            if a.kind == "slip" and b.kind == "slip" and a.direction != b.direction
        ]
        return np.array(times)

    def switching_instants(self) -> np.ndarray:
        """All event instants τ (ends of every phase except the last, which is cut at tau_end)."""
        return np.array([s.tau_end for s in self.segments[:-1]])

    def lockup_instants(self) -> np.ndarray:
        """Instants τ where the block locks to the base (slip → stick)."""
        return np.array(
            [
                a.tau_end
                for a, b in zip(self.segments[:-1], self.segments[1:], strict=True)
                if a.kind == "slip" and b.kind == "stick"
            ]
        )


def simulate_motion(
    point: OperatingPoint,
    *,
    x0: float = 0.0,
    v0: float = 1.0,
    tau0: float = 0.0,
    stuck: bool = False,
    periods: float = 50.0,
    arrest: ArrestRule = "static",
) -> Trajectory:
    """Simulate the damper exactly from an arbitrary initial state over ``periods`` base periods.

    Parameters
    ----------
    point : OperatingPoint
        Non-dimensional operating point (f_s, γ, r, ζ), Eq. (A.1) and Sec. 4.
    x0, v0 : float
        Initial block displacement x2/X0 and velocity dx/dτ = ẋ2/(ω0 X0). ``v0`` is ignored (set to the base
        velocity cos tau0) when ``stuck`` is true.
    tau0 : float
        Initial non-dimensional time ω0 t (base displacement sin τ).
    stuck : bool
        Start stuck to the base. If the stick cannot hold (|F_req| > f_s) the block breaks away at once. A
        non-stuck start with zero relative velocity is resolved by the arrest rule.
    periods : float
        Simulated length in base periods (> 0).
    arrest : {"static", "dynamic"}
        Rule at a zero of relative velocity with f_d < |F_req| ≤ f_s (module docstring, Appendix A).

    Returns
    -------
    Trajectory

    Raises
    ------
    ValueError
        Bad arrest rule, non-positive or non-finite ``periods``, non-finite initial state.
    """
    check_point(point)
    check_arrest(arrest)
    x0 = require_finite("x0", x0)
    v0 = require_finite("v0", v0)
    tau0 = require_finite("tau0", tau0)
    periods = require_finite("periods", periods)
    if periods <= 0.0:
        raise ValueError(f"periods must be in (0, inf), got {periods!r}")
    if not isinstance(stuck, bool | np.bool_):
        raise ValueError(f"stuck must be a bool, got {stuck!r}")
    co = friction_constants(point)
    tau_end = tau0 + TWO_PI * periods
    segments = propagate(co, arrest, tau0, x0, v0, bool(stuck), tau_end, segment_budget(periods, co))
    return Trajectory(point, arrest, tuple(segments), tau0, tau_end)
