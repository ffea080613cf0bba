"""Periodic steady states of the friction damper: Newton shooting on the exact simulator, with Floquet analysis.

The orbit-period (Poincaré) map is :func:`.events.propagate` over 2π·periods from a section inside a slip phase
(Sec. 2.2); its Jacobian is the monodromy matrix of :mod:`.kernel` (Eqs. 11, 12, 15, B.3), which drives the Newton
iteration and gives the Floquet multipliers. Stuck orbits (|F_req| ≤ f_s throughout, Eq. 2) are recognised
directly.

Coexisting steady states are selected by the initial state of :func:`periodic_orbit`, as the physics does:

- under ``arrest="dynamic"`` the stick-slip and continuous-sliding orbits of Appendix A for f_s1 ≤ f_s < 0.5370/γ
  (r = 0);
- for r > 0 a whole family of stuck orbits exists when f_s ≥ R = sqrt((1 − r²)² + (2ζr)²)
  (:func:`stuck_force_amplitude`; R < 1 near r = 1 with little damping), next to any stick-slip orbit. The default
  start (stuck at x = 0) stays stuck there.
- with γ = 1 and such a family, a slipping start may creep toward its edge, one ever smaller slip per period in the
  same direction (algebraic, not exponential, convergence); the limit, the stuck orbit on the edge (|C| = f_s − R),
  is returned.

References
----------
I. López, J. M. Busturia, H. Nijmeijer, "Energy dissipation of a friction damper", J. Sound Vib. 278 (2004)
539–561: Sec. 2.2, Eqs. (10)–(18), Appendix B.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from frictiondamper_ros.errors import ComputationError
from frictiondamper_ros.physics import kernel
from frictiondamper_ros.physics.kernel import Segment, slip_state, stick_state
from frictiondamper_ros.physics.parameters import OperatingPoint, require_finite
from frictiondamper_ros.physics.simulation.events import (
    TWO_PI,
    ZERO_VELOCITY,
    ArrestRule,
    FrictionConstants,
    check_arrest,
    check_point,
    friction_constants,
    propagate,
    segment_budget,
    segment_energy,
)
from frictiondamper_ros.physics.simulation.trajectory import Trajectory

__all__ = [
    "MAX_ORBIT_STATE",
    "PeriodicOrbit",
    "PeriodicOrbitNotFoundError",
    "periodic_orbit",
    "stuck_force_amplitude",
]

#: Below this frequency ratio the Newton shooting treats the position as a nearly neutral coordinate.
_SOFT_SPRING = 0.1

#: Largest |x| or |x'| (in units of the base amplitude X0 and velocity ω0 X0) of an accepted periodic orbit. An
#: undamped damper driven at a resonance (ζ = 0, an odd harmonic of the friction square wave at r) has no bounded
#: steady state; Newton then lands on states of order 1e12 whose residual is small only relative to their size.
MAX_ORBIT_STATE = 1e6


class PeriodicOrbitNotFoundError(ComputationError, RuntimeError):
    """No periodic steady state (of up to the allowed number of base periods) was found: the motion may be
    quasi-periodic or chaotic, or the transient too slow. Not an input error."""


@dataclass(frozen=True, eq=False)
class PeriodicOrbit:
    """A periodic steady state of the damper, refined by Newton shooting, with its Floquet analysis.

    Attributes
    ----------
    point : OperatingPoint
    arrest : str
    segments : tuple of Segment
        The phases of one orbit period, from ``tau_section`` to ``tau_section + 2π·periods``. The section lies inside
        a slip phase (Sec. 2.2: the monodromy matrix is taken from a sliding instant), so the first and last
        segments are the two parts of that slip phase. For a stuck orbit: one stick segment over 2π.
    periods : int
        Orbit period in base periods (1 for the period-2π orbits of the paper; > 1 for sub-harmonic motion).
    e_d : float
        Energy dissipated per base period normalized by m ω0² X0² (average over the orbit), Eqs. (19), (20).
    lockups_per_period : int
        Number of stick phases entered from slip in one orbit period (= per 2π when ``periods`` == 1); 0 for the
        stuck and sliding regimes.
    regime : {"stuck", "stick-slip", "sliding"}
    monodromy : numpy.ndarray
        2×2 monodromy matrix Φ_T at the section (Eqs. 11, 12, 15) from the phase transition matrices and the
        saltation matrices (Eq. B.3).
    floquet_multipliers : numpy.ndarray
        Its eigenvalues (complex), largest modulus first.
    stable : bool
        True when all |multipliers| < 1, except for a neutral mode: for r = 0 (free mass, Eqs. 14, 17) the
        position is a rigid-body coordinate with multiplier exactly 1, and a stuck orbit can sit at any admissible
        position (multiplier 1). In those cases the largest multiplier may be ≤ 1 + 1e-9 and the others must be < 1.
    neutral_mode : bool
        Whether such a neutral (multiplier 1) position mode exists: r = 0, a stuck orbit, or a spring so soft
        (r ≲ 1e-4) that its multiplier 1 − O(r²) is within 1e-9 of 1 (then the position is only weakly determined
        and ``x_section`` is one of a near-continuum of states; e_d and v are not affected).
    tau_section, x_section, v_section : float
        Section instant and the periodic state there.
    residual : float
        max-norm of P(z) − z at the returned state (P the orbit-period map).
    """

    point: OperatingPoint
    arrest: str
    segments: tuple[Segment, ...]
    periods: int
    e_d: float
    lockups_per_period: int
    regime: Literal["stuck", "stick-slip", "sliding"]
    monodromy: np.ndarray
    floquet_multipliers: np.ndarray
    stable: bool
    neutral_mode: bool
    tau_section: float
    x_section: float
    v_section: float
    residual: float

    def trajectory(self) -> Trajectory:
        """The orbit as a :class:`Trajectory` over one orbit period."""
        return Trajectory(
            self.point, self.arrest, self.segments, self.tau_section, self.tau_section + TWO_PI * self.periods
        )

    def switching_instants(self) -> np.ndarray:
        """Event instants within the orbit period (ends of all segments but the last)."""
        return np.array([s.tau_end for s in self.segments[:-1]])


def _classify(segments: list[Segment] | tuple[Segment, ...]) -> tuple[str, int]:
    kinds = [s.kind for s in segments]
    if "slip" not in kinds:
        return "stuck", 0
    lockups = sum(1 for s in segments if s.kind == "stick")
    return ("sliding" if lockups == 0 else "stick-slip"), lockups


def _stuck_orbit(co: FrictionConstants, point: OperatingPoint, arrest: str, tau: float, x: float) -> PeriodicOrbit:
    tau_end = tau + TWO_PI
    seg = Segment("stick", 0, tau, tau_end, x, math.cos(tau), *stick_state(tau, x, tau_end))
    # A perturbed velocity re-sticks at once (saltation S1 of Eq. 13); the position is neutral.
    monodromy = np.array([[1.0, 0.0], [0.0, 0.0]])
    multipliers = np.array([1.0 + 0j, 0.0 + 0j])
    return PeriodicOrbit(
        point, arrest, (seg,), 1, 0.0, 0, "stuck", monodromy, multipliers, True, True, tau, x, math.cos(tau), 0.0
    )


def _orbit_energy(f_d: float, segments: list[Segment]) -> float:
    return sum(segment_energy(f_d, s) for s in segments)


def _monodromy_array(co: FrictionConstants, segments: list[Segment]) -> np.ndarray:
    """Monodromy matrix (Eqs. 11, 12, 15) of ``segments`` as a 2×2 array, for the Newton solve."""
    return np.array(kernel.monodromy(co.slip, co.f_d, segments)).reshape(2, 2)


def _newton(
    co: FrictionConstants,
    point: OperatingPoint,
    arrest: str,
    tau_s: float,
    x: float,
    v: float,
    periods: int,
    tol: float,
    max_iter: int = 12,
) -> tuple[float, float, list[Segment], np.ndarray, float] | None:
    """Newton shooting on the orbit-period map at the section tau_s; returns (x, v, segments, M, residual)."""
    tau_end = tau_s + TWO_PI * periods
    max_segments = segment_budget(periods, co)
    rigid = co.slip.r == 0.0
    # A soft spring (small r) makes x nearly neutral (multiplier 1 − O(r²)): the x-row of M − I is tiny, so a full
    # Newton step from a state whose velocity is not yet periodic throws x far away. Converge v at fixed x first,
    # then take full steps with x changes capped at 1 + |x|.
    soft = co.slip.r < _SOFT_SPRING
    best = None
    for _ in range(max_iter):
        segments = propagate(co, arrest, tau_s, x, v, False, tau_end, max_segments)
        last = segments[-1]
        rx, rv = last.x_end - x, last.v_end - v
        residual = max(abs(rx), abs(rv))
        if best is not None and residual > 1e3 * best + 1.0:
            return None  # diverging
        best = residual if best is None else min(best, residual)
        M = _monodromy_array(co, segments)
        if residual <= tol * max(1.0, abs(x), abs(v)):
            return x, v, segments, M, residual
        if not np.all(np.isfinite(M)):
            return None
        if rigid or (soft and abs(rv) > 1e-9 * max(1.0, abs(v))):
            # r = 0: x is a rigid-body coordinate (multiplier 1); solve the velocity equation only.
            denominator = M[1, 1] - 1.0
            if denominator == 0.0:
                return None
            dv = -rv / denominator
            dx = 0.0
        else:
            J = M - np.eye(2)
            try:
                dx, dv = np.linalg.solve(J, [-rx, -rv])
            except np.linalg.LinAlgError:
                (dx, dv), *_ = np.linalg.lstsq(J, np.array([-rx, -rv]), rcond=None)
            if soft:
                cap = 1.0 + abs(x)
                dx = max(-cap, min(cap, float(dx)))
        if not (math.isfinite(dx) and math.isfinite(dv)):
            return None
        x += float(dx)
        v += float(dv)
    return None


def _section(segments: list[Segment]) -> tuple[float, float, float] | None:
    """Midpoint of the longest slip phase among ``segments`` (the Poincaré section) and the state there."""
    slips = [s for s in segments if s.kind == "slip"]
    if not slips:
        return None
    seg = max(slips, key=lambda s: s.duration)
    return seg.tau_start + 0.5 * seg.duration, seg.x_start, seg.v_start


def _state_in(co: FrictionConstants, seg: Segment, tau: float) -> tuple[float, float]:
    if seg.kind == "stick":
        return stick_state(seg.tau_start, seg.x_start, tau)
    return slip_state(co.slip, tau - seg.tau_start, seg.x_start, seg.v_start, seg.direction * co.f_d)


def _build_orbit(
    co: FrictionConstants,
    point: OperatingPoint,
    arrest: str,
    tau_s: float,
    result: tuple[float, float, list[Segment], np.ndarray, float],
    periods: int,
) -> PeriodicOrbit:
    x, v, segments, M, residual = result
    regime, lockups = _classify(segments)
    multipliers = np.array(kernel.multipliers(tuple(M.ravel().tolist())))
    # r = 0: exact rigid-body mode. A very soft spring (r < 0.1 and |λ| within 1e-9 of 1, i.e. r ≲ 1e-4) leaves a
    # mode that is neutral to working precision and is treated the same way.
    neutral = co.slip.r == 0.0 or (co.slip.r < _SOFT_SPRING and abs(abs(multipliers[0]) - 1.0) <= 1e-9)
    return PeriodicOrbit(
        point=point,
        arrest=arrest,
        segments=tuple(segments),
        periods=periods,
        e_d=_orbit_energy(co.f_d, segments) / periods,
        lockups_per_period=lockups,
        regime=regime,  # type: ignore[arg-type]
        monodromy=M,
        floquet_multipliers=multipliers,
        stable=kernel.is_stable(multipliers, neutral),
        neutral_mode=neutral,
        tau_section=tau_s,
        x_section=x,
        v_section=v,
        residual=residual,
    )


def periodic_orbit(
    point: OperatingPoint,
    *,
    arrest: ArrestRule = "static",
    x0: float | None = None,
    v0: float | None = None,
    stuck: bool | None = None,
    tau0: float = 0.0,
    tol: float = 1e-12,
    max_period: int = 8,
    max_transient_periods: int = 600,
    follow_transient: bool = False,
) -> PeriodicOrbit:
    """Periodic steady state reached from an initial state, refined by Newton shooting, with Floquet analysis.

    A transient simulation from the initial state runs until the stroboscopic states repeat (to detect the orbit
    period, up to ``max_period`` base periods), then Newton iterations on the orbit-period map at a section inside a
    slip phase, with the 2×2 Jacobian from the monodromy matrix (saltation matrices, Appendix B), converge the state
    to ``tol``. A warm start (``x0`` and ``v0`` given, slipping, ``stuck`` not true) first tries Newton directly at
    the section ``tau0`` with period 1 — pass the ``tau_section``, ``x_section``, ``v_section`` of a nearby orbit.
    Only stable orbits are returned.

    Where steady states coexist the initial state selects one, as the physics does (module docstring).

    Parameters
    ----------
    point : OperatingPoint
    arrest : {"static", "dynamic"}
        Arrest rule (module docstring). In the uncertain band of Appendix A the two rules give different orbits;
        under "dynamic" two orbits can coexist and the initial state selects one.
    x0, v0, stuck, tau0 : optional
        Initial state; by default the block starts stuck to the base at x0 = 0, tau0 = 0.
    tol : float
        Convergence tolerance on the periodic state (max-norm, relative to max(1, |state|)).
    max_period : int
        Largest orbit period (in base periods) searched for.
    max_transient_periods : int
        Longest transient simulated before giving up.
    follow_transient : bool
        Skip the warm-start Newton short-cut: return the orbit the motion from the initial state settles to (where
        several orbits coexist, Newton from a guess may converge to another one than the transient reaches).

    Returns
    -------
    PeriodicOrbit

    Raises
    ------
    ValueError
        Bad arguments.
    PeriodicOrbitNotFoundError
        No stable periodic orbit of period ≤ max_period was found within the transient budget: the motion is
        quasi-periodic, chaotic, or neutral (e.g. undamped r = 2, 4 where the free oscillation period divides 2π).
    """
    check_point(point)
    check_arrest(arrest)
    tau0, tol = _checked_shooting_arguments(tau0, tol, max_period, max_transient_periods, stuck)
    co = friction_constants(point)
    warm = x0 is not None and v0 is not None and not stuck and not follow_transient
    x = 0.0 if x0 is None else require_finite("x0", x0)
    if stuck is None:
        stuck = v0 is None
    v = math.cos(tau0) if (v0 is None or stuck) else require_finite("v0", v0)

    if warm and abs(math.cos(tau0) - v) > ZERO_VELOCITY:
        result = _newton(co, point, arrest, tau0, x, v, 1, tol, max_iter=8)
        if result is not None:
            orbit = _accept(co, point, arrest, tau0, result, 1)
            if orbit is not None:
                return orbit
    orbit = _orbit_after_transient(co, point, arrest, (tau0, x, v, bool(stuck)), tol, max_period,
                                   max_transient_periods)
    if orbit is None:
        raise PeriodicOrbitNotFoundError(
            f"no stable periodic orbit of period <= {max_period} base periods found after {max_transient_periods} "
            f"periods at {point} (arrest={arrest!r}): the steady state may be quasi-periodic or chaotic"
        )
    return orbit


def _checked_shooting_arguments(tau0, tol, max_period, max_transient_periods, stuck) -> tuple[float, float]:
    """(τ0, tol) of :func:`periodic_orbit` checked, with its other numeric arguments; ValueError on bad ones."""
    tau0 = require_finite("tau0", tau0)
    tol = require_finite("tol", tol)
    if not 0.0 < tol < 1e-3:
        raise ValueError(f"tol must be in (0, 0.001), got {tol!r}")
    if not isinstance(max_period, int | np.integer) or max_period < 1:
        raise ValueError(f"max_period must be an integer in [1, inf), got {max_period!r}")
    if not isinstance(max_transient_periods, int | np.integer) or max_transient_periods < 1:
        raise ValueError(f"max_transient_periods must be an integer in [1, inf), got {max_transient_periods!r}")
    if stuck is not None and not isinstance(stuck, bool | np.bool_):
        raise ValueError(f"stuck must be a bool or None, got {stuck!r}")
    return tau0, tol


def _orbit_after_transient(
    co: FrictionConstants,
    point: OperatingPoint,
    arrest: str,
    start: tuple[float, float, float, bool],
    tol: float,
    max_period: int,
    max_transient_periods: int,
) -> PeriodicOrbit | None:
    """The transient from ``start`` (τ, x, v, stuck), one base period at a time, until it sticks for good, creeps to
    the edge of the stuck family, or its stroboscopic states repeat with some period p (then Newton shooting on the
    last p periods, :func:`_shoot`); None when none of that happens within ``max_transient_periods``."""
    tau, x, v, stuck = start
    history: list[tuple[float, float]] = [(x, v)]
    period_segments: list[list[Segment]] = []
    threshold = 0.05
    max_segments = segment_budget(1, co)
    creep_excess = math.inf
    for k in range(1, max_transient_periods + 1):
        segments = propagate(co, arrest, tau, x, v, stuck, tau + TWO_PI, max_segments)
        period_segments.append(segments)
        last = segments[-1]
        tau, x, v = last.tau_end, last.x_end, last.v_end
        stuck = last.kind == "stick"
        history.append((x, v))
        if len(segments) == 1 and segments[0].kind == "stick":
            return _stuck_orbit(co, point, arrest, segments[0].tau_start, segments[0].x_start)
        creep = _creep_direction(co, segments)
        if creep and stuck:
            excess = _stuck_excess(co, tau, x)
            if excess < 0.05 * co.f_s and excess < creep_excess:
                if creep_excess < math.inf:
                    return _edge_stuck_orbit(co, point, arrest, tau, creep)
                creep_excess = excess
                continue
        creep_excess = math.inf
        p = _repeat_period(history, min(max_period, k - 1), threshold)
        if p is not None:
            orbit = _shoot(co, point, arrest, period_segments[-p:], p, tol)
            if orbit is not None:
                return orbit
            threshold *= 0.1
    return None


def _repeat_period(history: list[tuple[float, float]], max_period: int, threshold: float) -> int | None:
    """The smallest p ≤ ``max_period`` with the last stroboscopic state within ``threshold`` (max-norm, relative to
    1 + |x| + |v|) of the one p periods earlier, else None."""
    x, v = history[-1]
    scale = 1.0 + abs(x) + abs(v)
    for p in range(1, max_period + 1):
        xp, vp = history[-1 - p]
        if max(abs(x - xp), abs(v - vp)) < threshold * scale:
            return p
    return None


def stuck_force_amplitude(point: OperatingPoint) -> float:
    """Amplitude R = sqrt((1 − r²)² + (2ζr)²) of the friction force a stuck block needs (errata box, Eq. 2).

    On a stuck orbit F_req(τ) = R sin(τ + φ) + C with a constant spring offset C = r² (x − sin τ), so stuck orbits
    exist iff R ≤ f_s, for every offset |C| ≤ f_s − R (a continuum when r > 0). For r = 0, R = 1: stuck iff f_s ≥ 1.
    Near r = 1 with little damping R is small, so stuck orbits coexist with the stick-slip motion of the paper for
    f_s ≥ R and the initial state selects one of them.
    """
    check_point(point)
    return kernel.slip_constants(point.r, point.zeta).stick_force_amplitude


def _stuck_excess(co: FrictionConstants, tau: float, x: float) -> float:
    """max_τ |F_req| − f_s on the stuck orbit through (tau, x): R + |C| − f_s (≤ 0: the stick holds forever)."""
    return co.slip.stick_force_amplitude + abs(co.slip.k * (x - math.sin(tau))) - co.f_s


def _creep_direction(co: FrictionConstants, segments: list[Segment] | tuple[Segment, ...]) -> int:
    """±1 when a stretch with lock-ups has all its slips in one direction (γ = 1 creep toward the edge of the stuck
    family: each slip moves the spring offset C the same way, so it never repeats), else 0."""
    if co.f_d != co.f_s or co.slip.r == 0.0:
        return 0
    directions = {s.direction for s in segments if s.kind == "slip"}
    if len(directions) != 1 or not any(s.kind == "stick" for s in segments):
        return 0
    return directions.pop()


def _edge_stuck_orbit(
    co: FrictionConstants, point: OperatingPoint, arrest: str, tau: float, direction: int
) -> PeriodicOrbit:
    """Limit of a γ = 1 creep: the stuck orbit on the edge of the stuck family, C = s (f_s − R), where F_req touches
    s f_s once per period. The slips shrink to zero (algebraically, not exponentially) and so does e_d."""
    R = co.slip.stick_force_amplitude
    offset = direction * (co.f_s - R) / co.slip.k
    return _stuck_orbit(co, point, arrest, tau, math.sin(tau) + offset)


def _shoot(
    co: FrictionConstants,
    point: OperatingPoint,
    arrest: str,
    last_periods: list[list[Segment]],
    p: int,
    tol: float,
) -> PeriodicOrbit | None:
    flat = [s for segs in last_periods for s in segs]
    section = _section(flat)
    if section is None:
        return None
    tau_s = section[0]
    seg = next(s for s in flat if s.kind == "slip" and s.tau_start <= tau_s <= s.tau_end)
    x, v = _state_in(co, seg, tau_s)
    result = _newton(co, point, arrest, tau_s, x, v, p, tol)
    if result is None:
        return None
    # Reduce to the minimal period.
    for q in range(1, p):
        if p % q == 0:
            segments = propagate(co, arrest, tau_s, result[0], result[1], False, tau_s + TWO_PI * q, 10**6)
            last = segments[-1]
            if max(abs(last.x_end - result[0]), abs(last.v_end - result[1])) <= 1e3 * tol * (1.0 + abs(result[0])):
                refined = _newton(co, point, arrest, tau_s, result[0], result[1], q, tol)
                if refined is not None:
                    result, p = refined, q
                    break
    return _accept(co, point, arrest, tau_s, result, p)


def _accept(
    co: FrictionConstants,
    point: OperatingPoint,
    arrest: str,
    tau_s: float,
    result: tuple[float, float, list[Segment], np.ndarray, float],
    p: int,
) -> PeriodicOrbit | None:
    """The orbit of a converged Newton result if it is a genuine stable orbit (a creep limit becomes stuck).

    The section must lie inside a slip phase (Sec. 2.2): a state with zero relative velocity may have stuck at
    once, and the map is not differentiable there."""
    segments = result[2]
    if segments[0].kind != "slip" or segments[-1].kind != "slip":
        return None
    if max(abs(result[0]), abs(result[1])) > MAX_ORBIT_STATE:
        return None  # Newton "converged" far out on an undamped resonance: no bounded orbit there
    creep = _creep_direction(co, result[2])
    if creep and _stuck_force_below(co):
        return _edge_stuck_orbit(co, point, arrest, tau_s, creep)
    orbit = _build_orbit(co, point, arrest, tau_s, result, p)
    return orbit if orbit.stable else None


def _stuck_force_below(co: FrictionConstants) -> bool:
    return co.slip.stick_force_amplitude < co.f_s
