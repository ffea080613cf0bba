"""Brute-force reference integrator of the friction damper — for cross-checking and benchmarking ONLY.

This module deliberately knows nothing of the closed-form phase solutions used by
:mod:`frictiondamper_ros.physics.simulation.events`: it integrates the equations of motion numerically with a generic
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
from typing import NamedTuple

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


class _Equations(NamedTuple):
    """Coefficients of the equations of motion (module docstring): k = r², c = 2ζr, and f_s, f_d = γ f_s (Eq. A.1)."""

    k: float
    c: float
    f_s: float
    f_d: float


class _Tolerances(NamedTuple):
    """solve_ivp settings of every phase: rtol, atol and the step cap (:func:`_max_step`)."""

    rtol: float
    atol: float
    max_step: float


class _PhaseEnd(NamedTuple):
    """Where one integrated phase stopped: at a switching event (``event``) or at the period boundary, the state
    (tau, x, v), the motion that follows (``direction``: 0 stick, ±1 slip) and the energy f_d ∫|u| dτ of the phase."""

    tau: float
    x: float
    v: float
    direction: int
    energy: float
    event: bool


def _required_friction(eq: _Equations, t: float, x: float, v: float) -> float:
    """F_req = −sin τ + 2ζr v + r² x: the friction force that keeps the block stuck (errata; Eqs. 1, 2)."""
    return -math.sin(t) + eq.c * v + eq.k * x


def _arrest_outcome(eq: _Equations, arrest: str, t: float, x: float) -> int:
    """At a zero of relative velocity (v = cos τ): 0 = stick, ±1 = slip in that direction (Appendix A; the same
    rule as the simulator's)."""
    F = _required_friction(eq, t, x, math.cos(t))
    if abs(F) <= eq.f_d:
        return 0
    if abs(F) > eq.f_s or arrest == "dynamic":
        return 1 if F > 0 else -1
    return 0


def _stick_rhs(t: float, y) -> list[float]:
    """Stick: x' = v, v' = −sin τ (the block moves with the base, Eq. 1); no energy is dissipated."""
    return [y[1], -math.sin(t), 0.0]


def _breakaway_events(eq: _Equations):
    """Terminal solve_ivp events of a stick: F_req − f_s rising through zero (break-away forward) and F_req + f_s
    falling through zero (backward), Eqs. 2, A.2. Closures over ``eq``, not solve_ivp's ``args``, which would wrap
    every call in one more Python function."""
    f_s = eq.f_s

    def forward(t, y):
        return _required_friction(eq, t, y[0], y[1]) - f_s

    def backward(t, y):
        return _required_friction(eq, t, y[0], y[1]) + f_s

    forward.terminal = backward.terminal = True
    forward.direction = 1.0
    backward.direction = -1.0
    return forward, backward


def _slip_system(eq: _Equations, s: float):
    """solve_ivp right-hand side of a slip in direction s, x'' = s f_d − 2ζr x' − r² x (errata; Eq. A.1) with the
    dissipated power f_d s u = f_d |u| as third component (Eq. 19), and its terminal event: u = cos τ − v crossing
    zero from the side of s, the end of the slip (Eq. 28; Eqs. 4, A.3 when r = 0). Closures, as in
    :func:`_breakaway_events`."""
    f_d, c, k = eq.f_d, eq.c, eq.k

    def rhs(t, y):
        return [y[1], s * f_d - c * y[1] - k * y[0], f_d * s * (math.cos(t) - y[1])]

    def end(t, y):
        return math.cos(t) - y[1]

    end.terminal = True
    end.direction = -s
    return rhs, end


def _max_step(r: float) -> float:
    """Step cap of every phase: solve_ivp only looks for events at its step ends, so a brief excursion of an event
    function between two steps would be missed; 1/64 of the fastest period (base 2π or natural 2π/r)."""
    return TWO_PI / max(1.0, r) / 64.0


def _initial_motion(eq: _Equations, arrest: str, tau: float, x: float, v: float, stuck: bool) -> tuple[float, int]:
    """(v, direction) at the start: a stuck block moves with the base (v = cos τ, direction 0, Eq. 1); a slipping one
    slips in the direction sign(u) of u = cos τ − v, and one with u = 0 is resolved by the arrest rule."""
    if stuck:
        return math.cos(tau), 0
    u = math.cos(tau) - v
    return v, _arrest_outcome(eq, arrest, tau, x) if u == 0.0 else (1 if u > 0 else -1)


def _initial_breakaway(eq: _Equations, tau: float, x: float, v: float) -> int:
    """±1 when a stick cannot hold at its start, |F_req| ≥ f_s (it breaks away at once, Eqs. 2, A.2), else 0."""
    force0 = _required_friction(eq, tau, x, v)
    if force0 >= eq.f_s:
        return 1
    if force0 <= -eq.f_s:
        return -1
    return 0


def _stick_phase(eq: _Equations, tol: _Tolerances, tau: float, x: float, v: float, t_stop: float) -> _PhaseEnd:
    """Integrate a stick from (tau, x, v) to the break-away (|F_req| reaches f_s, Eqs. 2, A.2) or to t_stop."""
    sol = solve_ivp(_stick_rhs, (tau, t_stop), [x, v, 0.0], method="DOP853", rtol=tol.rtol, atol=tol.atol,
                    max_step=tol.max_step, events=_breakaway_events(eq))
    if sol.status == 1:
        which = 0 if sol.t_events[0].size else 1
        tau_b = float(sol.t_events[which][0])
        return _PhaseEnd(tau_b, float(sol.y_events[which][0][0]), math.cos(tau_b), 1 if which == 0 else -1, 0.0, True)
    return _PhaseEnd(t_stop, float(sol.y[0, -1]), math.cos(t_stop), 0, 0.0, False)


def _slip_phase(
    eq: _Equations, tol: _Tolerances, arrest: str, s: int, tau: float, x: float, v: float, t_stop: float
) -> _PhaseEnd:
    """Integrate a slip in direction s from (tau, x, v) to the next zero of u (Eq. 28), where the arrest rule
    (Appendix A) decides what follows, or to t_stop."""
    rhs, end = _slip_system(eq, float(s))
    sol = solve_ivp(rhs, (tau, t_stop), [x, v, 0.0], method="DOP853", rtol=tol.rtol, atol=tol.atol,
                    max_step=tol.max_step, events=end)
    if sol.status == 1 and sol.t_events[0].size:
        tau_e = float(sol.t_events[0][0])
        x_e, energy = float(sol.y_events[0][0][0]), float(sol.y_events[0][0][2])
        return _PhaseEnd(tau_e, x_e, math.cos(tau_e), _arrest_outcome(eq, arrest, tau_e, x_e), energy, True)
    return _PhaseEnd(t_stop, float(sol.y[0, -1]), float(sol.y[1, -1]), s, float(sol.y[2, -1]), False)


def _grazing(events: list[float], tau: float) -> bool:
    """The slip keeps ending where it starts: the last two events were located at tau, its own start."""
    return len(events) > 1 and events[-1] == tau and events[-2] == tau


def _step_over_grazing(
    eq: _Equations, tol: _Tolerances, s: int, tau: float, x: float, v: float, t_stop: float
) -> tuple[float, float, float, float]:
    """Slip over a short interval (1e-6, or up to t_stop) without event detection, past a grazing start; returns
    the state (tau, x, v) there and the energy dissipated on the way."""
    nudge = min(1e-6, t_stop - tau)
    rhs, _ = _slip_system(eq, float(s))
    step = solve_ivp(rhs, (tau, tau + nudge), [x, v, 0.0], method="DOP853", rtol=tol.rtol, atol=tol.atol)
    return tau + nudge, float(step.y[0, -1]), float(step.y[1, -1]), float(step.y[2, -1])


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

    Same initial-state conventions as :func:`frictiondamper_ros.physics.simulation.simulate_motion`. Phase by
    phase: a stick (:func:`_stick_phase`) until it breaks away, a slip (:func:`_slip_phase`) until u = 0, where the
    arrest rule locks, reverses or continues it; a phase that reaches the end of the base period closes that period's
    energy.
    """
    if arrest not in ("static", "dynamic"):
        raise ValueError(f"arrest must be one of 'static', 'dynamic', got {arrest!r}")
    if not isinstance(periods, int | np.integer) or periods < 1:
        raise ValueError(f"periods must be an integer in [1, inf), got {periods!r}")
    x = require_finite("x0", x0)
    v = require_finite("v0", v0)
    tau = require_finite("tau0", tau0)
    eq = _Equations(point.r**2, 2.0 * point.zeta * point.r, point.f_s, point.f_d)
    tol = _Tolerances(rtol, atol, _max_step(point.r))
    v, direction = _initial_motion(eq, arrest, tau, x, v, stuck)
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
        if direction == 0:
            direction = _initial_breakaway(eq, tau, x, v)
            if direction != 0:
                continue
            end = _stick_phase(eq, tol, tau, x, v, t_stop)
        else:
            if _grazing(events, tau):
                tau, x, v, e_nudge = _step_over_grazing(eq, tol, direction, tau, x, v, t_stop)
                e_acc += e_nudge
            end = _slip_phase(eq, tol, arrest, direction, tau, x, v, t_stop)
            if end.event and end.direction == 0:
                lockups += 1
        tau, x, v, direction = end.tau, end.x, end.v, end.direction
        e_acc += end.energy
        if end.event:
            events.append(tau)
            continue
        energy[period] = e_acc  # reached the period boundary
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
