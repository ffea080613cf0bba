"""Periodic orbits reached from rest for r ≥ 1 without Newton shooting: the symmetric two-lock-up stick-slip orbit
(boundary conditions 27–30 of the paper) after a short transient, and symmetric orbits with any number of lock-ups
per half period as fixed points of the half-period lock-up map (r ≳ 4).

Each is accepted only on the hand-over test of :func:`~frictiondamper_ros.physics.simulation.periodic_orbit` made
against the orbit itself (the transient's state within ``FROM_REST_CLOSENESS`` of the orbit's), so the result is the
orbit that shooting from rest converges to (checked against it in test_physics_model.py), in a fraction of the time.

References
----------
I. López, J. M. Busturia, H. Nijmeijer, "Energy dissipation of a friction damper", J. Sound Vib. 278 (2004) 539–561:
Eqs. (5), (13), (26)–(30), Appendix B.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

from frictiondamper_ros.physics import closed_forms as smd
from frictiondamper_ros.physics import kernel
from frictiondamper_ros.physics.kernel import Segment
from frictiondamper_ros.physics.parameters import OperatingPoint
from frictiondamper_ros.physics.simulation.events import (
    FrictionConstants,
    friction_constants,
    propagate,
    segment_budget,
    segment_energy,
    transient_period,
)
from frictiondamper_ros.physics.steady_state.evaluation import (
    ARREST_MARGIN,
    Evaluation,
    stick_slip_evaluation,
    with_dynamic_branch,
)
from frictiondamper_ros.physics.steady_state.regimes import RegimeThresholds

__all__ = [
    "FROM_REST_CLOSENESS",
    "LockupOrbit",
    "first_period_reaches",
    "lockup_orbit",
    "lockup_orbit_after",
    "symmetric_orbit_from_rest",
    "whole_slip_seeds",
]

TWO_PI = 2.0 * math.pi

#: Base periods of the transient from rest simulated, at most, before the symmetric orbit is solved for (r ≥ 1).
_FROM_REST_PERIODS = 4
#: Base periods of the transient without two lock-ups after which the symmetric orbit is given up (the caller
#: shoots, which is exact, so an early give-up costs time but never changes a result): beyond r ≈ 4 orbits with
#: four lock-ups per period coexist, and their transients do not turn into two-lock-up ones.
_FROM_REST_MISSES = 2
#: The transient's stroboscopic state must lie this close (max-norm, relative to 1 + |x| + |v|) to the symmetric
#: orbit's: the trigger of :func:`~frictiondamper_ros.physics.simulation.periodic_orbit`, which starts Newton
#: shooting once two consecutive stroboscopic states agree this well.
FROM_REST_CLOSENESS = 0.05


def _orbit_state(point: OperatingPoint, sol: smd.StickSlipSolution, tau: float) -> tuple[float, float, int]:
    """(x, v, s) of the symmetric stick-slip orbit at τ (s the slip direction, 0 while stuck), by the half-wave
    symmetry x(τ + π) = −x(τ) (Eq. 5) from the slip (26) on [τ1, τ2] and the stick x = x2 + sin τ − sin τ2."""
    phase = (tau - sol.tau1) % TWO_PI
    sign = 1.0
    if phase >= math.pi:
        phase -= math.pi
        sign = -1.0
    if phase <= sol.tau2 - sol.tau1:
        sc = kernel.slip_constants(point.r, point.zeta)
        x, v = kernel.slip_state(sc, phase, sol.x1, math.cos(sol.tau1), -point.f_d)
        return sign * x, sign * v, -int(sign)
    at = sol.tau1 + phase
    return sign * (sol.x2 + math.sin(at) - math.sin(sol.tau2)), sign * math.cos(at), 0


def symmetric_orbit_from_rest(point: OperatingPoint, th: RegimeThresholds, static_only: bool = False,
                               lockup_orbits: bool = False,
                               known: tuple[float, float, float] | None = None) -> Evaluation | LockupOrbit | None:
    """r ≥ 1 stick-slip without Newton shooting: a few base periods of the exact transient from rest, then the
    symmetric two-lock-up orbit (boundary conditions 27–30, Newton seeded with the transient's last slip phase).

    Accepted only when that orbit is valid (:func:`~frictiondamper_ros.physics.closed_forms.stick_slip_solution`) and
    stable, and the transient has reached it: its stroboscopic state within ``FROM_REST_CLOSENESS`` of the orbit's, in
    the same phase (stuck, or slipping the same way), with two lock-ups in its last period (the first period is
    simulated only up to its second lock-up, compared with the orbit's lock-up: the state at the same event, within the
    same closeness in x, v and τ, which skips the rest of the period). That is the test on which
    :func:`~frictiondamper_ros.physics.simulation.periodic_orbit` hands a transient over to Newton shooting, made
    against the orbit itself; the result is the orbit that shooting from rest converges to (checked against it in the
    tests), computed in a fraction of the time. For γ < 1 the result holds under either arrest law when no arrest of the
    transient or of the orbit fell in the band f_d < |F_req| ≤ f_s where the laws differ (the dynamic-arrest motion from
    rest is then the same); otherwise the dynamic-arrest branch is shot from rest (not with ``static_only``: then the
    static-arrest result alone). With ``lockup_orbits`` (static arrest only), a period of the transient without two
    lock-ups hands its longest complete stick phase to :func:`lockup_orbit` (any number of lock-ups per half period),
    accepted under the same closeness test; the result is then a :class:`LockupOrbit`. None when any condition fails
    (the caller shoots).

    ``known`` (τ1, τ2, x1): a symmetric orbit at this point already solved for (e.g. by continuation), the Newton
    seed in place of the transient's own (whose solve from the first, partial period often falls back to a
    continuation of a millisecond): Newton starts on the solution and the same closeness test decides. When the
    transient reaches no orbit that way, the search is repeated as without ``known``; so the result differs from
    that search only where the transient passed close to two symmetric orbits, the known one later. Without
    ``known``, an orbit solved for from an earlier period's seed that the transient reaches in a later period is
    accepted there without a solve from the later period's seed (the same closeness test; on the cold grid of
    ``benchmarks/bench_model.py --worst`` 13 of 1500 windows' energies moved by at most 1.1e-14 relative, 1.1e-13 on a
    second grid of 3000 points: two Newton roots of the same orbit).
    """
    if known is not None:
        orbit = _symmetric_orbit_from_rest(point, th, static_only, lockup_orbits, known)
        if orbit is not None:
            return orbit
    return _symmetric_orbit_from_rest(point, th, static_only, lockup_orbits, None)


def _symmetric_orbit_from_rest(point: OperatingPoint, th: RegimeThresholds, static_only: bool, lockup_orbits: bool,
                               known: tuple[float, float, float] | None) -> Evaluation | LockupOrbit | None:
    """:func:`symmetric_orbit_from_rest` with the Newton seed ``known`` or, if None, the transient's."""
    sc = kernel.slip_constants(point.r, point.zeta)
    limit = point.f_d * (1.0 + ARREST_MARGIN)
    ambiguous = False
    tau, x, v, stuck = 0.0, 0.0, 1.0, True
    misses = 0
    solutions: dict[tuple[float, float, float], smd.StickSlipSolution | None] = {}  # Newton's result per seed
    for period in range(_FROM_REST_PERIODS):
        # The first period only up to its second lock-up (not for lock-up orbits, whose transients need longer).
        segments = transient_period(point, tau, x, v, stuck, max_lockups=0 if lockup_orbits or period else 2)
        forces = _lockup_forces(sc, segments)
        ambiguous = ambiguous or any(abs(force) > limit for force in forces)
        seeds = list(whole_slip_seeds(segments))
        two_lockups = len(forces) == 2 and bool(seeds)
        if lockup_orbits and not two_lockups:
            orbit = lockup_orbit_after(point, segments)
            if orbit is not None:
                return orbit
        last = segments[-1]
        tau, x, v, stuck = last.tau_end, last.x_end, last.v_end, last.kind == "stick"
        if not two_lockups:
            misses += 1
            if misses == _FROM_REST_MISSES:  # another kind of orbit (more lock-ups): leave it to shooting now
                return None
            continue
        seed = seeds[-1] if known is None else known
        if seed not in solutions:  # ``known`` is solved for once, not again in every period the transient runs
            # An orbit solved for from an earlier period's seed that the transient has reached now is accepted without
            # a solve from this period's seed (the same orbit: Newton's root from the other seed, e_d within ~1e-13).
            earlier = next((sol for sol in solutions.values() if sol is not None and _orbit_reached(point, last, sol)),
                           None)
            if earlier is not None:
                return _accepted_evaluation(point, th, earlier, ambiguous, static_only)
            solutions[seed] = _symmetric_solution(point, seed)
        sol = solutions[seed]
        if sol is not None and _orbit_reached(point, last, sol):
            return _accepted_evaluation(point, th, sol, ambiguous, static_only)
    return None


def whole_slip_seeds(segments: Sequence[Segment]) -> Iterator[tuple[float, float, float]]:
    """(τ1, τ2, x1) of each whole slip phase (stuck before and after) among ``segments``, in order, as the slip with
    friction −f_d of a symmetric orbit (one with +f_d by its mirror image, Eq. 5): seeds for the Newton solve of
    :func:`~frictiondamper_ros.physics.closed_forms.stick_slip_solution`."""
    for before, seg, after in zip(segments, segments[1:], segments[2:], strict=False):
        if before.kind == "stick" and seg.kind == "slip" and after.kind == "stick":
            if seg.direction == -1:
                yield seg.tau_start, seg.tau_end, seg.x_start
            else:
                yield seg.tau_start - math.pi, seg.tau_end - math.pi, -seg.x_start


def _lockup_forces(sc: kernel.SlipConstants, segments: Sequence[Segment]) -> list[float]:
    """F_req (Eq. 2) at each lock-up (slip followed by stick) among ``segments``."""
    return [kernel.required_friction(sc, before.tau_end, before.x_end)
            for before, after in itertools.pairwise(segments) if before.kind == "slip" and after.kind == "stick"]


def _symmetric_solution(point: OperatingPoint, seed: tuple[float, float, float]) -> smd.StickSlipSolution | None:
    """The symmetric stick-slip solution at ``point`` by Newton's method from ``seed``, None where there is none."""
    try:
        return smd.stick_slip_solution(point.f_s, point.gamma, point.r, point.zeta, seed=seed)
    except smd.ClosedFormError:
        return None


def _orbit_reached(point: OperatingPoint, last: Segment, sol: smd.StickSlipSolution) -> bool:
    """Whether the transient, ending with ``last``, has reached the symmetric stick-slip orbit ``sol``: the state at
    the end within ``FROM_REST_CLOSENESS`` of the orbit's (at the orbit's lock-up when the period ended at one, else
    at the same τ in the same phase)."""
    tau, x, v = last.tau_end, last.x_end, last.v_end
    if last.duration == 0.0:  # ended at a lock-up: compare with the orbit's lock-up (τ2, x2) or its mirror
        sign = 1.0 if abs((tau - sol.tau2 + math.pi) % TWO_PI - math.pi) <= 0.5 * math.pi else -1.0
        tau_o = sol.tau2 + (0.0 if sign > 0.0 else math.pi)
        shift = (tau - tau_o + math.pi) % TWO_PI - math.pi
        x_o, v_o = sign * sol.x2, math.cos(tau - shift)
        if abs(shift) > FROM_REST_CLOSENESS:
            return False
    else:
        x_o, v_o, s_o = _orbit_state(point, sol, tau)
        if (0 if last.kind == "stick" else last.direction) != s_o:
            return False
    return not max(abs(x - x_o), abs(v - v_o)) > FROM_REST_CLOSENESS * (1.0 + abs(x) + abs(v))


def _accepted_evaluation(point: OperatingPoint, th: RegimeThresholds, sol: smd.StickSlipSolution, ambiguous: bool,
                         static_only: bool) -> Evaluation | None:
    """The evaluation of the reached orbit ``sol`` if stable, under either arrest law when no arrest (``ambiguous``
    for the transient's) fell where the laws differ, else with the dynamic-arrest branch (unless ``static_only``)."""
    unambiguous = point.gamma == 1.0 or (not ambiguous and sol.arrest_force <= point.f_d * (1.0 + ARREST_MARGIN))
    result = stick_slip_evaluation(point, sol, th, "either" if unambiguous else "static")
    if not result.stable:
        return None
    return result if unambiguous or static_only else with_dynamic_branch(point, th, result)


#: Newton iterations on the half-period lock-up map, at most (from the first transient period: about four).
_LOCKUP_ITERATIONS = 10
#: Largest λ of an accepted lock-up orbit (closer to 1 the transient may not settle on it: shooting decides).
_LOCKUP_MAX_MULTIPLIER = 0.99


@dataclass(frozen=True)
class LockupOrbit:
    """A symmetric stick-slip orbit (x(τ + π) = −x(τ), Eq. 5) with ``lockups`` lock-ups per half period, as a fixed
    point of the half-period lock-up map (:func:`lockup_orbit`).

    ``tau`` is an instant of one of its stick phases and ``c`` that stick's constant C = r² (x − sin τ) (while stuck
    x' = cos τ, so x − sin τ is constant: the state is one number); ``hold`` is less than the time from the lock-up
    ending the half period to the next break-away. ``multiplier`` is the nonzero Floquet multiplier λ = M'(C)²
    (the other is 0: a lock-up loses the velocity perturbation, Eq. 13)."""

    tau: float
    c: float
    hold: float
    lockups: int
    e_d: float
    multiplier: float

    regime = "stick-slip"

    def stick_constant_near(self, tau: float, hold: float) -> float | None:
        """The stick constant of this orbit's stick phase at τ within ``hold`` of ``self.tau`` (mod 2π): C there, −C
        at its mirror image half a period later (Eq. 5); None when τ is near neither."""
        shift = (tau - self.tau) % TWO_PI
        if min(shift, TWO_PI - shift) < hold:
            return self.c
        if abs(shift - math.pi) < hold:
            return -self.c
        return None


def _lockup_map(co: FrictionConstants, point: OperatingPoint, tau: float, c: float,
                hold: float) -> tuple[float, float, int, float] | None:
    """Half-period lock-up map M: stuck at ``tau`` with stick constant ``c``, the exact motion (static arrest) up to
    τ + π + ``hold``. Returns (M(c), M'(c), lock-ups on the way, half-period energy), M(c) the stick constant of the
    stick phase entered by the last lock-up, or None unless the motion starts stuck and ends in a stick entered
    within ``hold`` of τ + π (the mirror image of the starting stick).

    M'(c) is the (x, x) entry of the monodromy product over these segments (transition and saltation matrices,
    Appendix B): a stuck start has no velocity perturbation, and at the fixed end time δC' = r² δx."""
    x = c / co.slip.k + math.sin(tau)
    segments = propagate(co, "static", tau, x, math.cos(tau), True, tau + math.pi + hold, segment_budget(1, co),
                          1e-15)
    first, last = segments[0], segments[-1]
    if first.kind != "stick" or first.tau_start != tau or last.kind != "stick" or len(segments) < 3:
        return None
    if abs(last.tau_start - (tau + math.pi)) >= hold:
        return None
    lockups = sum(1 for s in segments[1:] if s.kind == "stick")
    energy = sum(segment_energy(co.f_d, s) for s in segments)
    derivative = kernel.monodromy(co.slip, co.f_d, segments)[0]
    return co.slip.k * (last.x_start - math.sin(last.tau_start)), derivative, lockups, energy


def lockup_orbit(point: OperatingPoint, tau: float, c: float, hold: float, lockups: int | None = None,
                  within: float = math.inf) -> LockupOrbit | None:
    """The symmetric stick-slip orbit whose half-period lock-up map M has the fixed point M(C) = −C near ``c``
    (stuck at ``tau``), by Newton's method on C + M(C) with M' from the monodromy product (:func:`_lockup_map`).

    Any number of lock-ups per half period (``lockups`` if given, else whatever the first map evaluation finds):
    the four-lock-up orbits of r ≳ 4 are found in three half periods instead of Newton shooting on the full 2-D
    map. The fixed point is the orbit of a stick phase with that C: the block breaks away at the same instant
    whenever it locked up, so starting stuck at ``tau`` (inside the stick) gives the same motion. Converged when the
    residual is at the rounding level of the events (1e-13 of 1 + |x| in x = C/r² + sin τ), inside shooting's
    1e-12. The Floquet multipliers are λ = M'(C)² (the full-period map is M applied twice with the sign flip of
    Eq. 5) and 0. None when the map changes its lock-up count, Newton does not converge, or the orbit is not
    clearly stable (λ > ``_LOCKUP_MAX_MULTIPLIER``), or when the first Newton step exceeds ``within`` (the
    caller needs a fixed point within that distance of ``c``)."""
    co = friction_constants(point)
    if co.slip.k == 0.0 or not hold > 0.0:
        return None
    for _ in range(_LOCKUP_ITERATIONS):
        step = _lockup_map(co, point, tau, c, hold)
        if step is None or (lockups is not None and step[2] != lockups):
            return None
        m, slope, lockups, energy = step
        residual = c + m
        if abs(residual) <= 1e-13 * co.slip.k * (1.0 + abs(c / co.slip.k + math.sin(tau))):
            multiplier = slope * slope
            if not multiplier <= _LOCKUP_MAX_MULTIPLIER:
                return None
            return LockupOrbit(tau, c, hold, lockups, 2.0 * energy, multiplier)
        if not math.isfinite(residual) or slope == -1.0:
            return None
        step_c = residual / (1.0 + slope)
        if abs(step_c) > within:
            return None
        within = math.inf
        c -= step_c
    return None


def _longest_stick_after_lockup(segments: Sequence[Segment]) -> Segment | None:
    """The longest whole stick phase entered by a lock-up among ``segments`` (the last one may be cut): the widest
    margin ``hold``, and the same stick of the orbit at nearby f_s, whose constants the optimum search extrapolates."""
    seed = None
    for before, after in itertools.pairwise(segments[:-1]):
        if before.kind == "slip" and after.kind == "stick" and (seed is None or after.duration > seed.duration):
            seed = after
    return seed


def _stick_constant(point: OperatingPoint, stick: Segment) -> tuple[float, float]:
    """(C, closeness) of a stick phase: C = r² (x − sin τ) and the hand-over distance ``FROM_REST_CLOSENESS`` in x
    (relative to 1 + |x| + |v|) scaled to C."""
    k = point.r * point.r
    c = k * (stick.x_start - math.sin(stick.tau_start))
    return c, FROM_REST_CLOSENESS * k * (1.0 + abs(stick.x_start) + abs(stick.v_start))


def lockup_orbit_after(point: OperatingPoint, segments: Sequence[Segment]) -> LockupOrbit | None:
    """The symmetric lock-up orbit (:func:`lockup_orbit`) seeded at the longest complete stick phase of one period
    of a transient from rest, accepted when the transient's stick constant there lies within
    ``FROM_REST_CLOSENESS`` (in x, relative to 1 + |x| + |v|) of the orbit's: the hand-over test of
    :func:`~frictiondamper_ros.physics.simulation.periodic_orbit`, made against the orbit itself, so that the orbit is
    the one shooting from rest converges to (checked against it in the tests). None otherwise."""
    seed = _longest_stick_after_lockup(segments)
    if seed is None:
        return None
    c, closeness = _stick_constant(point, seed)
    orbit = lockup_orbit(point, seed.tau_start, c, 0.5 * seed.duration, within=closeness)
    if orbit is None or abs(orbit.c - c) > closeness:
        return None
    return orbit


def first_period_reaches(point: OperatingPoint, orbit: LockupOrbit) -> bool:
    """Whether the from-rest solve (:func:`symmetric_orbit_from_rest` with ``lockup_orbits``) would return ``orbit``
    from the first period of the transient from rest, without its Newton solve: that period has other than two
    lock-ups (so it is handed to :func:`lockup_orbit_after`), and its longest complete stick phase is the same stick
    of ``orbit`` (or its mirror image) with its constant within the hand-over closeness of the orbit's (the Newton
    solve from there would start within that distance of this fixed point). False says nothing (the caller solves
    from rest)."""
    segments = transient_period(point, 0.0, 0.0, 1.0, True)
    lockups = sum(1 for a, b in itertools.pairwise(segments) if a.kind == "slip" and b.kind == "stick")
    seed = _longest_stick_after_lockup(segments)
    if lockups == 2 or seed is None:
        return False
    c_orbit = orbit.stick_constant_near(seed.tau_start, orbit.hold)
    if c_orbit is None:
        return False
    c, closeness = _stick_constant(point, seed)
    return abs(c_orbit - c) <= closeness
