"""Brute-force reference integrator of the friction damper — for cross-checking and benchmarking ONLY.

This module deliberately knows nothing of the closed-form phase solutions used by
:mod:`frictiondamper_ros.physics.simulator`: it integrates the equations of motion numerically with a generic
high-order Runge–Kutta method (:func:`scipy.integrate.solve_ivp`, DOP853) and locates the stick/slip switching
events with solve_ivp's event detection. It exists so that tests can check the exact simulator against an
independent computation, and so that benchmarks have a generic-integration baseline. Do not use it in the product:
it is orders of magnitude slower and less accurate than the exact simulator.

Equations (non-dimensional, errata box of the paper; τ = ω0 t, x = x2/X0, v = dx/dτ, u = cos τ − v):
slip x'' + 2ζ r x' + r² x = f_d·s with s = sign(u); stick x'' = −sin τ while |−sin τ + 2ζ r v + r² x| ≤ f_s.
The arrest rule at u = 0 is the same as the simulator's (see its module docstring). The dissipated energy
f_d ∫ |u| dτ is integrated as a third state component.

Events are looked for between steps of at most 1/64 of the fastest period, so that brief excursions of an event
function are not stepped over; a slip that keeps ending where it starts (grazing) is stepped over a 1e-6 interval.
Accuracy: with rtol = atol = 1e-12 (the defaults here) the local error control of DOP853 keeps the global error of
the state over tens of periods at the 1e-10 level, and events are located on the 7th-order dense output to about
the same accuracy, so e_d over a period agrees with the exact value to ~1e-9 relative or better (the tests ask for
1e-7, observed 1e-11). With the step cap the tolerances hardly matter: on the cases of benchmarks/bench_model.py
rtol = atol = 1e-8, 1e-9, 1e-10 and 1e-12 all give the steady e_d within ~1e-13 of the exact simulator, in the same
time (the cap, not the error control, sets the step), so the benchmark uses 1e-9. What limits the steady e_d of a
slowly converging orbit is the settling test of :func:`reference_steady_state` (``tol``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from frictiondamper_ros.physics.parameters import OperatingPoint, require_finite

__all__ = ["ReferenceResult", "reference_simulate", "reference_steady_state"]

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True, eq=False)
class ReferenceResult:
    """Output of the brute-force integration.

    Attributes
    ----------
    energy_per_period : numpy.ndarray
        e_d over each base period [tau0 + 2πk, tau0 + 2π(k+1)] (normalized by m ω0² X0²).
    boundary_states : numpy.ndarray
        (periods + 1, 2) array of (x, v) at the period boundaries.
    event_times : numpy.ndarray
        Instants τ of all stick/slip switching events.
    lockups : int
        Number of slip → stick events.
    """

    energy_per_period: np.ndarray
    boundary_states: np.ndarray
    event_times: np.ndarray
    lockups: int


def reference_simulate(
    point: OperatingPoint,
    *,
    x0: float = 0.0,
    v0: float = 1.0,
    tau0: float = 0.0,
    stuck: bool = False,
    periods: int = 50,
    arrest: str = "static",
    rtol: float = 1e-12,
    atol: float = 1e-12,
) -> ReferenceResult:
    """Integrate the stick/slip equations with solve_ivp (DOP853) and events for an integer number of periods.

    Same initial-state conventions as :func:`frictiondamper_ros.physics.simulator.simulate`.
    """
    if arrest not in ("static", "dynamic"):
        raise ValueError(f"arrest must be one of 'static', 'dynamic', got {arrest!r}")
    if not isinstance(periods, int | np.integer) or periods < 1:
        raise ValueError(f"periods must be an integer in [1, inf), got {periods!r}")
    x = require_finite("x0", x0)
    v = require_finite("v0", v0)
    tau = require_finite("tau0", tau0)
    k, c, f_s, f_d = point.r**2, 2.0 * point.zeta * point.r, point.f_s, point.f_d
    # solve_ivp only looks for events at its step ends, so a brief excursion of an event function between two
    # steps would be missed: cap the step at 1/64 of the fastest period (base or natural).
    max_step = TWO_PI / max(1.0, point.r) / 64.0

    def required(t: float, x_: float, v_: float) -> float:
        return -math.sin(t) + c * v_ + k * x_

    def arrest_outcome(t: float, x_: float) -> int:
        F = required(t, x_, math.cos(t))
        if abs(F) <= f_d:
            return 0
        if abs(F) > f_s or arrest == "dynamic":
            return 1 if F > 0 else -1
        return 0

    direction = 0
    if stuck:
        v = math.cos(tau)
    else:
        u = math.cos(tau) - v
        direction = arrest_outcome(tau, x) if u == 0.0 else (1 if u > 0 else -1)

    energy = np.zeros(periods)
    states = np.zeros((periods + 1, 2))
    states[0] = (x, v)
    events: list[float] = []
    lockups = 0
    boundaries = tau + TWO_PI * np.arange(1, periods + 1)
    period = 0
    e_acc = 0.0
    while period < periods:
        if len(events) > 2000 * periods:
            raise RuntimeError(f"brute-force integration: more than {2000 * periods} events (chattering) at {point}")
        t_stop = boundaries[period]
        if direction == 0:  # stick: x' = v, v' = −sin τ; leave when |F_req| reaches f_s

            def stick_rhs(t, y):
                return [y[1], -math.sin(t), 0.0]

            def upper(t, y):
                return required(t, y[0], y[1]) - f_s

            def lower(t, y):
                return required(t, y[0], y[1]) + f_s

            upper.terminal = lower.terminal = True
            upper.direction = 1.0
            lower.direction = -1.0
            force0 = required(tau, x, v)
            if force0 >= f_s:
                direction = 1
                continue
            if force0 <= -f_s:
                direction = -1
                continue
            sol = solve_ivp(stick_rhs, (tau, t_stop), [x, v, 0.0], method="DOP853", rtol=rtol, atol=atol,
                            max_step=max_step, events=(upper, lower))
            if sol.status == 1:
                which = 0 if sol.t_events[0].size else 1
                tau = float(sol.t_events[which][0])
                x = float(sol.y_events[which][0][0])
                v = math.cos(tau)
                direction = 1 if which == 0 else -1
                events.append(tau)
                continue
        else:  # slip: x'' = s f_d − 2ζ r x' − r² x until u = 0
            s = float(direction)

            def slip_rhs(t, y, s=s):
                return [y[1], s * f_d - c * y[1] - k * y[0], f_d * s * (math.cos(t) - y[1])]

            def zero(t, y):
                return math.cos(t) - y[1]

            zero.terminal = True
            zero.direction = -s
            if events and events[-1] == tau and len(events) > 1 and events[-2] == tau:
                # Grazing: the slip keeps ending where it starts (event located at its own start). Step over a
                # short interval without event detection, then go on.
                nudge = min(1e-6, t_stop - tau)
                step = solve_ivp(slip_rhs, (tau, tau + nudge), [x, v, 0.0], method="DOP853", rtol=rtol, atol=atol)
                tau, x, v = tau + nudge, float(step.y[0, -1]), float(step.y[1, -1])
                e_acc += float(step.y[2, -1])
            sol = solve_ivp(slip_rhs, (tau, t_stop), [x, v, 0.0], method="DOP853", rtol=rtol, atol=atol,
                            max_step=max_step, events=zero)
            if sol.status == 1 and sol.t_events[0].size:
                tau = float(sol.t_events[0][0])
                x = float(sol.y_events[0][0][0])
                v = math.cos(tau)
                e_acc += float(sol.y_events[0][0][2])
                events.append(tau)
                outcome = arrest_outcome(tau, x)
                if outcome == 0:
                    lockups += 1
                direction = outcome
                continue
            e_acc += float(sol.y[2, -1])
        # reached the period boundary
        tau = t_stop
        x, v = float(sol.y[0, -1]), float(sol.y[1, -1])
        if direction == 0:
            v = math.cos(tau)
        energy[period] = e_acc
        e_acc = 0.0
        period += 1
        states[period] = (x, v)
    return ReferenceResult(energy, states, np.array(events), lockups)


def reference_steady_state(
    point: OperatingPoint,
    *,
    x0: float = 0.0,
    v0: float = 1.0,
    tau0: float = 0.0,
    stuck: bool = True,
    arrest: str = "static",
    chunk: int = 10,
    max_periods: int = 400,
    tol: float = 1e-11,
    rtol: float = 1e-12,
    atol: float = 1e-12,
) -> float:
    """Steady-state e_d per base period by brute-force integration: run chunks of periods until the per-period
    energy of consecutive periods agrees to ``tol`` (absolute), at most ``max_periods`` periods.

    Raises RuntimeError when it has not settled (e.g. a sub-harmonic or slowly converging orbit).
    """
    total = 0
    x, v, s = x0, v0, stuck
    tau = tau0
    last = math.nan
    while total < max_periods:
        result = reference_simulate(point, x0=x, v0=v, tau0=tau, stuck=s, periods=chunk, arrest=arrest,
                                    rtol=rtol, atol=atol)
        total += chunk
        tau += TWO_PI * chunk
        x, v = result.boundary_states[-1]
        s = bool(abs(math.cos(tau) - v) == 0.0)
        e = result.energy_per_period
        if abs(e[-1] - e[-2]) <= tol and abs(e[-1] - last) <= 10 * tol:
            return float(e[-1])
        last = float(e[-1])
    raise RuntimeError(f"brute-force integration did not settle within {max_periods} periods at {point}")
