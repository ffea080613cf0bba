"""Exact event-driven, piecewise-analytic simulator of the friction damper (López, Busturia & Nijmeijer 2004).

Non-dimensional model (errata box of the paper; τ = ω0 t, x = x2 / X0, base displacement sin τ, base velocity
cos τ, v = x' = dx/dτ, relative velocity u = cos τ − v):

- slip:  x'' + 2ζ r x' + r² x = f_d · s,  s = sign(u) the direction of the friction force on the block,
  f_d = γ f_s (Eq. A.1; f_d = f_s = f_r of Eq. 2 when γ = 1);
- stick: x' = cos τ, x'' = −sin τ; the friction force the stick needs is
  F_req(τ, x) = −sin τ + 2ζ r cos τ + r² x, and the stick holds while |F_req| ≤ f_s (Eqs. 1, 2, A.2). When
  |F_req| reaches f_s the block breaks away, slipping in direction sign(F_req).
- at a zero of u reached while slipping (Appendix A): |F_req| ≤ f_d sticks, |F_req| > f_s slides through
  (friction reverses); in between (only when γ < 1) the ``arrest`` rule decides: ``"static"`` sticks (classical
  Coulomb friction with stiction: static friction re-establishes at any instantaneous zero of relative velocity),
  ``"dynamic"`` slides through (only a block that is already at rest has static friction). In the "uncertain" band
  f_s2 < f_s < f_s1 of Appendix A (Eqs. A.5, A.8) the rules give different periodic orbits: "static" the
  stick-slip branch of Fig. 9 (lower curve), "dynamic" the continuous-sliding branch (upper curve).
  A zero of u that is only touched (F_req = s f_d, u returns to the side it came from) does not end the phase.
- energy dissipated per base period, normalized by m ω0² X0² (Eqs. 19, 20): e_d = f_d ∮ |u| dτ.

Between events the equations are linear with constant coefficients and a constant (slip) or sinusoidal (stick)
forcing, so each phase is evaluated in closed form (exponentials and sines, with a power series where r·Δτ is
small so that r → 0, the free mass x'' = ±f_d, needs no division by r). Slip ends at the first zero of u, found by
scanning the analytic solution with a step of 1/24 of the fastest period (base or damped natural), also detecting
dips of |u| between scan points through the sign changes of u' (located with :func:`scipy.optimize.brentq`), then
refined by bracketed Newton iterations (bisection whenever a step leaves the bracket) to a few ulps of τ.
Stick ends where F_req = ±f_s, a sinusoid plus a constant, solved with arcsin and polished by Newton. The energy
of a slip phase is exact: u keeps its sign inside a phase, so ∫|u| dτ = |Δ(sin τ − x)|.

This module is the event location (the end of a slip and of a stick phase) and the propagation loop, one
algorithm tested as one (:func:`propagate`, :func:`one_period_map`); :mod:`.trajectory` wraps it as
:func:`~.trajectory.simulate` → :class:`~.trajectory.Trajectory`. The phase solutions and saltation matrices it uses
are :mod:`..kernel`'s, the periodic orbits :mod:`.periodic_orbits`'.

References
----------
I. López, J. M. Busturia, H. Nijmeijer, "Energy dissipation of a friction damper", J. Sound Vib. 278 (2004)
539–561: Eqs. (1)–(9), (19)–(20), (26)–(31), Appendix A (A.1)–(A.8) and Appendix B (B.1)–(B.14).
"""

from __future__ import annotations

import bisect
import functools
import math
from typing import Literal, NamedTuple

import numpy as np
from scipy.optimize import brentq

from frictiondamper_ros.physics.kernel import (
    Segment,
    SlipConstants,
    required_friction,
    slip_basis_array,
    slip_constants,
    slip_state,
    stick_state,
)
from frictiondamper_ros.physics.parameters import OperatingPoint, require_finite

__all__ = [
    "ARREST_RULES",
    "ZERO_VELOCITY",
    "FrictionConstants",
    "Segment",
    "check_arrest",
    "check_point",
    "friction_constants",
    "one_period_map",
    "propagate",
    "segment_budget",
    "segment_energy",
    "transient_period",
]

ArrestRule = Literal["static", "dynamic"]
#: Valid values of the ``arrest`` parameter (see the module docstring).
ARREST_RULES: tuple[str, ...] = ("static", "dynamic")

TWO_PI = 2.0 * math.pi
#: Scan step of the slip-phase root search as a fraction of the fastest period (base 2π or 2π/ω_d).
_STEPS_PER_PERIOD = 24
#: Relative velocities at or below this magnitude at the start of a slip phase count as zero.
ZERO_VELOCITY = 1e-14
#: Stick/slip phases shorter than this in τ count as zero length (degenerate grazing guard).
_TINY = 1e-13
_BRENT_XTOL = 1e-15


# ----------------------------------------------------------------------------------------------------------------
# Constants of one operating point
# ----------------------------------------------------------------------------------------------------------------


class FrictionConstants(NamedTuple):
    """What the simulator needs of one operating point: the slip constants of (r, ζ) (:mod:`.kernel`) and the
    friction levels f_s and f_d = γ f_s."""

    slip: SlipConstants
    f_s: float
    f_d: float


def friction_constants(point: OperatingPoint) -> FrictionConstants:
    """:class:`FrictionConstants` of ``point``."""
    return FrictionConstants(slip_constants(point.r, point.zeta), point.f_s, point.f_d)


def _scan_step(r: float) -> float:
    return TWO_PI / max(1.0, r) / _STEPS_PER_PERIOD  # the damped natural frequency is below r


def _scan_chunk(step: float) -> int:
    """Scan chunk: half a base period of grid points, at most 32 (at large r most slip phases end within 32 points,
    and the products and lists of a longer chunk would mostly go unused)."""
    return min(math.ceil(math.pi / step) + 1, 32)


@functools.lru_cache(maxsize=4096)
def _scan_grid(r: float, zeta: float, m: int) -> tuple[list[float], np.ndarray]:
    """Chunk m of the slip scan grid, t_j = (m·chunk + j)·step for j = 0..chunk (a list: the scan walks it in
    Python), and the matrix B whose columns are [cos t, sin t, 1, P, g, G1, g'] at those t (so u and u' of any slip
    phase are B @ weights)."""
    step = _scan_step(r)
    chunk = _scan_chunk(step)
    t = (m * chunk + np.arange(chunk + 1)) * step
    p, g, gp, G1 = slip_basis_array(slip_constants(r, zeta), t)
    return t.tolist(), np.column_stack([np.cos(t), np.sin(t), np.ones_like(t), p, g, G1, gp])


def segment_energy(f_d: float, seg: Segment) -> float:
    """f_d ∫|u| dτ over a slip segment: u keeps its sign inside, so it is f_d |Δ(sin τ − x)| (Eq. 19)."""
    if seg.kind != "slip":
        return 0.0
    return f_d * abs((math.sin(seg.tau_end) - seg.x_end) - (math.sin(seg.tau_start) - seg.x_start))


# ----------------------------------------------------------------------------------------------------------------
# Event location
# ----------------------------------------------------------------------------------------------------------------


def _stick_end(
    co: FrictionConstants, tau_s: float, x_s: float, tau_limit: float, skip_current: bool = False
) -> tuple[float, int]:
    """End of a stick phase started at (tau_s, x_s): first τ where F_req crosses ±f_s outward.

    F_req(τ) = (r² − 1) sin τ + 2ζr cos τ + r² (x_s − sin τ_s) = R sin(τ + φ) + C. Returns (τ_b, s) with the
    break-away direction s = ±1, or (tau_limit, 0) when the block stays stuck up to tau_limit. A tangential touch of
    ±f_s is not a break-away (the stick force stays admissible). ``skip_current`` ignores a crossing at tau_s itself
    (used after a degenerate, zero-length break-away: the block stays stuck through a grazing touch).
    """
    f_s = co.f_s
    alpha = co.slip.k - 1.0
    beta = co.slip.c
    C = co.slip.k * (x_s - math.sin(tau_s))
    force0 = alpha * math.sin(tau_s) + beta * math.cos(tau_s) + C
    dforce0 = alpha * math.cos(tau_s) - beta * math.sin(tau_s)
    scale = 1e-14 * (1.0 + abs(C))
    if skip_current:
        pass
    elif force0 > f_s + scale or (force0 >= f_s - scale and dforce0 > 0.0):
        return tau_s, 1
    if force0 < -f_s - scale or (force0 <= -f_s + scale and dforce0 < 0.0):
        return tau_s, -1
    R = co.slip.stick_force_amplitude  # math.hypot(alpha, beta), per (r, ζ)
    if R == 0.0:
        return tau_limit, 0
    theta_s = tau_s + co.slip.stick_force_phase  # φ = atan2(beta, alpha)
    best = math.inf
    best_s = 0
    for s in (1, -1):
        w = (s * f_s - C) / R
        if abs(w) >= 1.0:
            continue
        theta_star = math.asin(w) if s > 0 else math.pi - math.asin(w)
        delta = (theta_star - theta_s) % TWO_PI
        if skip_current and (delta < 1e-9 or delta > TWO_PI - 1e-9):
            delta = TWO_PI if delta < 1e-9 else delta + TWO_PI
        if delta < best:
            best, best_s = delta, s
    if best_s == 0 or tau_s + best >= tau_limit:
        return tau_limit, 0
    tau_b = tau_s + best
    target = best_s * f_s
    for _ in range(2):  # Newton polish on the direct expression of F_req
        F = alpha * math.sin(tau_b) + beta * math.cos(tau_b) + C
        dF = alpha * math.cos(tau_b) - beta * math.sin(tau_b)
        if abs(dF) < 1e-8:
            break
        step = (F - target) / dF
        if abs(step) > 1e-6:
            break
        tau_b -= step
    tau_b = max(tau_b, tau_s)
    if tau_b >= tau_limit:
        return tau_limit, 0
    return tau_b, best_s


def _slip_end(
    co: FrictionConstants,
    tau_s: float,
    x0: float,
    v0: float,
    s: int,
    from_zero: bool,
    tau_limit: float,
    noise: float = 0.0,
) -> float | None:
    """First τ > tau_s (≤ tau_limit) where the relative velocity u = cos τ − v of a slip phase returns to zero: the
    end of the slip, ẋ2 = ẋ0 (Eq. 28; Eqs. 4, A.3 when r = 0), on the slip solution of Eq. (26).

    ``s`` is the slip direction (u has the sign of s inside the phase); ``from_zero`` says the phase starts at
    u = 0 (after a break-away or a reversal), so the start itself is not a root. Returns None when there is no zero
    before ``tau_limit``. ``noise`` > 0 (relative to 1 + |x0| + |v0|) ends the root refinement at that level of u
    (:func:`_bracketed_root`). The scan walks the grid of :func:`_scan_grid` chunk by chunk
    (:func:`_scan_samples`, :func:`_first_zero_in_chunk`).
    """
    t_max = tau_limit - tau_s
    if t_max <= 0.0:
        return None
    force = s * co.f_d
    noise *= 1.0 + abs(x0) + abs(v0)
    sc = co.slip
    k, c = sc.k, sc.c
    cos, sin = math.cos, math.sin

    # s·u and s·u' at t (u' = −sin τ − v', v' from the slip equation): the closures call slip_state directly, as
    # the root refinement evaluates them ~10 times a slip phase.
    def su(t: float) -> float:
        return s * (cos(tau_s + t) - slip_state(sc, t, x0, v0, force)[1])

    def sdu(t: float) -> float:
        x, v = slip_state(sc, t, x0, v0, force)
        return s * (-sin(tau_s + t) - (force - k * x - c * v))

    def su_and_derivative(t: float) -> tuple[float, float]:
        x, v = slip_state(sc, t, x0, v0, force)
        tau = tau_s + t
        return s * (cos(tau) - v), s * (-sin(tau) - (force - k * x - c * v))

    weights = _scan_weights(sc, tau_s, x0, v0, s, force)
    dip = _dip_depth(sc, x0, v0, force)
    m = 0
    while True:
        t, values, slopes, last_chunk = _scan_samples(sc, m, weights, t_max, su_and_derivative)
        t_zero = _first_zero_in_chunk(t, values, slopes, m == 0 and from_zero, su, sdu, su_and_derivative, noise,
                                      dip)
        if t_zero is not None:
            return tau_s + t_zero
        if last_chunk:
            return None
        m += 1


#: Relative margin of :func:`_dip_depth` (its bound is exact arithmetic; this covers the rounding of s·u itself).
_DIP_MARGIN = 1e-9


def _dip_depth(sc: SlipConstants, x0: float, v0: float, force: float) -> float:
    """How far, at most, s·u can dip below the smaller of its values at the two ends of one scan interval (step h)
    of a slip phase from (x0, v0) under ``force``: M h² / 8 with M ≥ max |u''| over the phase (at the minimum
    u' = 0, so u there is within M d² / 2 of each end at distance d, one of which is ≤ h / 2). A dip between two
    scan points whose smaller value exceeds this cannot reach zero, and is not located (:func:`_first_zero_in_chunk`).

    M from the energy E = ½ v² + ½ r² (x − f/r²)² of the slip oscillator (Eq. A.1), which its damping (ζ ≥ 0)
    never increases: |v| ≤ √(2E₀), |v'| ≤ √(2E₀) (r + 2ζr), |v''| = |r² v + 2ζr v'| ≤ √(2E₀) (r² + 2ζr (r + 2ζr)),
    and u'' = −cos τ − v''. Infinite (every dip located) for r = 0, where E is not bounded so."""
    k, c = sc.k, sc.c
    if k == 0.0:
        return math.inf
    amplitude = math.sqrt(v0 * v0 + (k * x0 - force) ** 2 / k)  # √(2E₀)
    root_k = sc.r
    curvature = 1.0 + amplitude * (k + c * (root_k + c))
    step = _scan_step(sc.r)
    return curvature * step * step / 8.0 * (1.0 + _DIP_MARGIN) + _DIP_MARGIN


def _scan_weights(sc: SlipConstants, tau_s: float, x0: float, v0: float, s: int, force: float) -> np.ndarray:
    """The 7 × 2 matrix W with [s·u, s·u'](t) = B(t) @ W for the scan basis B(t) = [cos t, sin t, 1, P, g, G1, g']
    of :func:`_scan_grid`: u = cos(τ_s + t) − v(t) and u' = −sin(τ_s + t) − v'(t), with the slip state v(t) of
    Eq. (26) (v = −r² x0 g + v0 g' + f g, f = s f_d) and v' from the slip equation (Eq. A.1's x'' = f − 2ζr x' − r² x).
    """
    k, c = sc.k, sc.c
    cs, sn = math.cos(tau_s), math.sin(tau_s)
    return np.array(
        [
            s * cs, -s * sn,
            -s * sn, -s * cs,
            0.0, -s * force,
            0.0, s * k * x0,
            s * (k * x0 - force), s * (k * v0 - c * k * x0 + c * force),
            0.0, s * k * force,
            -s * v0, s * c * v0,
        ]
    ).reshape(7, 2)


def _scan_samples(
    sc: SlipConstants, m: int, weights: np.ndarray, t_max: float, su_and_derivative
) -> tuple[list[float], list[float], list[float], bool]:
    """Chunk m of the slip scan: grid times t (cut at t_max, which then ends the list), s·u and s·u' there, and
    whether this is the last chunk (it reaches t_max).

    The scan walks the grid in Python: a chunk has ~20 points, for which numpy's per-call overhead (searchsorted,
    append, flatnonzero, masks: ~10 µs a slip phase) exceeds the work. The (s·u, s·u') columns come out as two flat
    lists (one tolist of the transposed product: fewer Python objects than a list of rows).
    """
    t, B = _scan_grid(sc.r, sc.zeta, m)
    values, slopes = (B @ weights).T.tolist()
    last_chunk = t[-1] >= t_max
    if last_chunk:
        nv = bisect.bisect_left(t, t_max)
        t = [*t[:nv], t_max]  # a new list: the cached grid stays as it is
        end_value, end_slope = su_and_derivative(t_max)
        values = [*values[:nv], end_value]
        slopes = [*slopes[:nv], end_slope]
    return t, values, slopes, last_chunk


def _first_zero_in_chunk(
    t: list[float],
    values: list[float],
    slopes: list[float],
    starts_at_zero: bool,
    su,
    sdu,
    su_and_derivative,
    noise: float,
    dip: float = math.inf,
) -> float | None:
    """First zero of s·u on one chunk of scan samples (:func:`_scan_samples`), or None when s·u stays positive.

    In the order of t: a local minimum of s·u strictly inside an interval (a sign change of s·u', located by
    Brent's method unless both ends exceed ``dip``, the most it can dip below them: :func:`_dip_depth`) that
    reaches zero — a zero the scan points step over — or the first sign change of s·u itself; either is then
    refined by :func:`_bracketed_root`. ``starts_at_zero`` (the first chunk of a slip that starts at u = 0)
    discards the start as a root; a slip that never has s·u > 0 is degenerate (grazing) and ends at once (0).
    """
    if starts_at_zero:
        values[0] = 0.0
    lo_index = 1 if starts_at_zero else 0
    for j in range(1, len(t)):
        u_j = values[j]
        if u_j <= 0.0:
            a_t, fa = t[j - 1], values[j - 1]
            if j == 1 and starts_at_zero:
                a_t = _positive_start(su, sdu, t[j])
                if a_t is None:
                    return 0.0  # degenerate (grazing) slip: no positive relative velocity at all
                fa = su(a_t)
            return _bracketed_root(su_and_derivative, a_t, t[j], fa, u_j, noise)
        i = j - 1
        if i >= lo_index and slopes[i] < 0.0 < slopes[j] and min(values[i], u_j) <= dip:
            t_min = brentq(sdu, t[i], t[j], xtol=_BRENT_XTOL)
            u_min = su(t_min)
            if u_min <= 0.0:
                return _bracketed_root(su_and_derivative, t[i], t_min, values[i], u_min, noise)
    return None


def _bracketed_root(fun, a: float, b: float, fa: float, fb: float, noise: float = 0.0) -> float:
    """Root of a smooth function in [a, b] with fa > 0 ≥ fb: Newton steps (``fun`` returns value and derivative),
    falling back to bisection whenever a step leaves the bracket; converged to a few ulps of t, or, with ``noise``
    > 0, once |f| ≤ noise.

    Near its root f is rounding noise and the last iterations only bisect the noise band (~6 of ~11 evaluations),
    moving t by ~1e-14. Stopping there by default would flip the computed stability of marginal orbits (the
    undamped r = 2 sliding orbit, whose position multiplier is 1 to rounding), so only callers that need event
    times to ~1e-13, not ulps, pass ``noise`` (:func:`transient_period`)."""
    if fb == 0.0:
        return b
    if fa <= 0.0:
        return a
    t = b - fb * (b - a) / (fb - fa)  # regula falsi start
    if not a < t < b:
        t = 0.5 * (a + b)
    t_old = df_old = math.nan
    for _ in range(100):
        f, df = fun(t)
        if f == 0.0 or abs(f) <= noise:
            return t
        if f > 0.0:
            a = t
        else:
            b = t
        step = f / df if df != 0.0 else math.inf
        t_new = t - step
        if not a < t_new < b:
            t_new = 0.5 * (a + b)
        elif noise > 0.0 and abs((df - df_old) * step * step) <= 0.1 * noise * abs(t - t_old):
            # Quadratic regime: |f(t_new)| ≈ |f''| step² / 2 (f'' from the last two derivatives) is below the noise
            # level, where the next evaluation would stop at t_new: skip that evaluation.
            return t_new
        if abs(t_new - t) <= 4e-16 * abs(t) + 1e-300 or b - a <= 4e-16 * abs(b):
            return t_new
        t_old, df_old = t, df
        t = t_new
    return t


def _positive_start(su, sdu, b: float) -> float | None:
    """A point in (0, b) where s·u > 0, for a slip phase starting at u = 0 that returns to zero before b."""
    if sdu(b) < 0.0 and sdu(b * 1e-9) > 0.0:
        t_peak = brentq(sdu, b * 1e-9, b, xtol=_BRENT_XTOL)
        if su(t_peak) > 0.0:
            return t_peak
    t = b
    for _ in range(60):
        t *= 0.5
        if su(t) > 0.0:
            return t
    return None


def _arrest_outcome(co: FrictionConstants, arrest: str, tau: float, x: float) -> int:
    """Outcome at a zero of relative velocity while not stuck: 0 = stick, ±1 = slip in that direction (App. A)."""
    F = required_friction(co.slip, tau, x)
    magnitude = abs(F)
    if magnitude <= co.f_d:
        return 0
    if magnitude > co.f_s:
        return 1 if F > 0 else -1
    if arrest == "static":
        return 0
    return 1 if F > 0 else -1


def propagate(
    co: FrictionConstants,
    arrest: str,
    tau: float,
    x: float,
    v: float,
    stuck: bool,
    tau_end: float,
    max_segments: int,
    noise: float = 0.0,
    max_lockups: int = 0,
) -> list[Segment]:
    """Phases from state (x, v, stuck) at tau up to tau_end (``noise``: see :func:`_slip_end`), or, with
    ``max_lockups`` > 0, up to that many lock-ups (slip → stick), marked by a last stick segment of zero length.

    A stick phase ends in a break-away (:func:`_stick_phase`); a slip phase at the next zero of u
    (:func:`_slip_end`), where the arrest rule (:func:`_arrest_outcome`, App. A) locks the block, reverses the slip
    or lets it go on after a touch of u = 0 (the pieces are merged, :func:`_append_slip`)."""
    segments: list[Segment] = []
    lockups = 0
    v, stuck, direction, from_zero = _initial_motion(co, arrest, tau, x, v, stuck)
    zero_length = 0
    skip = False
    while tau < tau_end:
        if len(segments) >= max_segments:
            raise RuntimeError(
                f"more than {max_segments} stick/slip phases before tau = {tau_end:g} (accumulating events)"
            )
        if stuck:
            tau, x, direction = _stick_phase(co, segments, tau, x, tau_end, skip)
            if direction == 0:
                return segments
            v, stuck, from_zero, skip = math.cos(tau), False, True, False  # break-away
            continue
        tau_e = _slip_end(co, tau, x, v, direction, from_zero, tau_end, noise)
        if tau_e is None:  # the slip outlasts the interval: cut it at tau_end
            x_e, v_e = slip_state(co.slip, tau_end - tau, x, v, direction * co.f_d)
            _append_slip(co, segments, Segment("slip", direction, tau, tau_end, x, v, x_e, v_e))
            return segments
        if from_zero and tau_e - tau < _TINY:
            # Degenerate (grazing) slip that ends as soon as it starts: the block stays stuck through the touch.
            zero_length += 1
            if zero_length > 3:
                raise RuntimeError(f"degenerate grazing contact at tau = {tau:.15g}: zero-length slip phases")
            stuck, skip = True, True
            continue
        zero_length = 0
        tau, x, v = _slip_phase(co, segments, tau, x, v, direction, tau_e)
        outcome = _arrest_outcome(co, arrest, tau, x)
        if outcome != 0:
            # A reversal, or (outcome == direction) a touch of u = 0 without crossing (F_req = s f_d up to
            # rounding): the slip goes on in the same direction and the two pieces are merged into one phase.
            direction, from_zero = outcome, True
            continue
        stuck = True  # lock-up
        lockups += 1
        if lockups == max_lockups:
            segments.append(Segment("stick", 0, tau, tau, x, v, x, v))
            return segments
    return segments


def _initial_motion(
    co: FrictionConstants, arrest: str, tau: float, x: float, v: float, stuck: bool
) -> tuple[float, bool, int, bool]:
    """(v, stuck, direction, from_zero) at the start of :func:`propagate`: a stuck block moves with the base
    (v = cos τ, Eq. 1); a slipping one slips in the direction s = sign(u) of its relative velocity u = cos τ − v,
    and one with u = 0 (to ``ZERO_VELOCITY``) is resolved by the arrest rule (App. A), starting from u = 0."""
    if stuck:
        return math.cos(tau), True, 0, False
    u = math.cos(tau) - v
    if abs(u) <= ZERO_VELOCITY:
        direction = _arrest_outcome(co, arrest, tau, x)
        return math.cos(tau), direction == 0, direction, True
    return v, False, 1 if u > 0 else -1, False


def _stick_phase(
    co: FrictionConstants, segments: list[Segment], tau: float, x: float, tau_end: float, skip_current: bool
) -> tuple[float, float, int]:
    """Stick from (tau, x) to the break-away (|F_req| = f_s, Eqs. 2, A.2; :func:`_stick_end`) or to tau_end; the
    block moves with the base (Eq. 1). Appends the stick segment, merged with a preceding stick that ended at tau
    (a stick that goes on through a grazing touch), and returns (τ_b, x_b, s): the break-away instant, position and
    slip direction, s = 0 when the stick lasts to tau_end."""
    tau_b, s = _stick_end(co, tau, x, tau_end, skip_current)
    x_b, _ = stick_state(tau, x, tau_b)
    if tau_b > tau:
        start_tau, start_x = tau, x
        if segments and segments[-1].kind == "stick" and segments[-1].tau_end == tau:
            merged = segments.pop()  # continuation of a stick through a grazing touch
            start_tau, start_x = merged.tau_start, merged.x_start
        segments.append(Segment("stick", 0, start_tau, tau_b, start_x, math.cos(start_tau), x_b, math.cos(tau_b)))
    return tau_b, x_b, s


def _slip_phase(
    co: FrictionConstants, segments: list[Segment], tau: float, x: float, v: float, s: int, tau_e: float
) -> tuple[float, float, float]:
    """Slip in direction s from (tau, x, v) to its end tau_e at a zero of u (:func:`_slip_end`), under the friction
    force s f_d (Eqs. 26, A.1). Appends the slip segment (:func:`_append_slip`) and returns the end state (τ_e, x_e,
    v_e), with v_e = cos τ_e exactly: the relative velocity is zero at the event."""
    x_e, _ = slip_state(co.slip, tau_e - tau, x, v, s * co.f_d)
    v_e = math.cos(tau_e)
    _append_slip(co, segments, Segment("slip", s, tau, tau_e, x, v, x_e, v_e))
    return tau_e, x_e, v_e


def _append_slip(co: FrictionConstants, segments: list[Segment], seg: Segment) -> None:
    """Append a slip phase, merging it with a preceding slip phase of the same direction (a touch of u = 0)."""
    if segments:
        prev = segments[-1]
        if prev.kind == "slip" and prev.direction == seg.direction and prev.tau_end == seg.tau_start:
            segments.pop()
            x_e, v_e = slip_state(
                co.slip, seg.tau_end - prev.tau_start, prev.x_start, prev.v_start, seg.direction * co.f_d
            )
            if seg.tau_end != seg.tau_start and seg.v_end == math.cos(seg.tau_end):
                v_e = seg.v_end  # keep the exact zero of relative velocity at an event
            seg = Segment("slip", seg.direction, prev.tau_start, seg.tau_end, prev.x_start, prev.v_start, x_e, v_e)
    segments.append(seg)


# ----------------------------------------------------------------------------------------------------------------
# Public API
# ----------------------------------------------------------------------------------------------------------------


def check_point(point: OperatingPoint) -> None:
    if not isinstance(point, OperatingPoint):
        raise ValueError(f"point must be an OperatingPoint, got {type(point).__name__}")


def check_arrest(arrest: str) -> str:
    if arrest not in ARREST_RULES:
        raise ValueError(f"arrest must be one of 'static', 'dynamic', got {arrest!r}")
    return arrest


def segment_budget(periods: float, co: FrictionConstants) -> int:
    per_period = 64 + 16 * math.ceil(co.slip.r)
    return int(per_period * (math.ceil(periods) + 1))


def transient_period(
    point: OperatingPoint, tau: float, x: float, v: float, stuck: bool, arrest: str = "static",
    max_lockups: int = 0,
) -> list[Segment]:
    """One base period of motion from (x, v, stuck) at tau, with slip ends refined to u ~ 1e-15 (1 + |x| + |v|)
    rather than to ulps of τ (event times to ~1e-13: half the root-finding work). For a transient whose events
    seed and check a periodic solution computed otherwise (:mod:`.model`), not for orbits or Floquet analysis.
    ``max_lockups`` > 0 ends it earlier, at that lock-up (:func:`propagate`)."""
    co = friction_constants(point)
    return propagate(co, arrest, tau, x, v, stuck, tau + TWO_PI, segment_budget(1, co), 1e-15, max_lockups)


def one_period_map(
    point: OperatingPoint,
    x: float,
    v: float,
    tau0: float,
    *,
    arrest: ArrestRule = "static",
    periods: int = 1,
) -> tuple[float, float]:
    """State (x, v) after exactly ``periods`` × 2π starting from a slipping state (x, v) at tau0.

    This is the stroboscopic (Poincaré) map whose Jacobian is the monodromy matrix of Eq. (11)–(12).
    A start with zero relative velocity is resolved by the arrest rule (it may stick).
    """
    check_point(point)
    check_arrest(arrest)
    x = require_finite("x", x)
    v = require_finite("v", v)
    tau0 = require_finite("tau0", tau0)
    if not isinstance(periods, int | np.integer) or periods < 1:
        raise ValueError(f"periods must be an integer in [1, inf), got {periods!r}")
    co = friction_constants(point)
    segments = propagate(co, arrest, tau0, x, v, False, tau0 + TWO_PI * periods, segment_budget(periods, co))
    last = segments[-1]
    return last.x_end, last.v_end


