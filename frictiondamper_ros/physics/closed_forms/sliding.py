"""Spring-mass-damper on a moving base, continuous sliding: closed forms of Sec. 4 and App. B of López et al. (2004).

Non-dimensional form (errata box of the paper): τ = ω0 t, x = x2 / X0, base x0 = sin τ, r = ωn / ω0, ζ the damping
ratio. While slipping x'' + 2ζ r x' + r² x = f_d · sign(cos τ − x'); while sticking x' = cos τ, which holds as long as
the friction the stick needs, F_req = −sin τ + 2ζ r cos τ + r² x, satisfies |F_req| ≤ f_s. Symbols:

- ``f_s``, ``f_d = γ f_s``  normalized static and dynamic friction forces, Eq. (A.1) (f_r of Eq. (2) when γ = 1).
- ``B(r, ζ)``, ``C(r, ζ)``  Eqs. (B.12), (B.13): f_r = B cos τ1 in continuous sliding (32), threshold B/√(1 + C²) (38).
- ``e_d``  energy per cycle normalized by m ω0² X0², e_d = f_d ∮ |cos τ − x'| dτ, Eqs. (33), (34).
- ``tau1``, ``tau2``  start and end of the slip phase of the half cycle in which the block moves faster than the base
  (friction −f_d); the other half cycle is the mirror image: τ3 = τ1 + π, τ4 = τ2 + π, x(τ + π) = −x(τ).

The slip solution (26) is written with the propagator functions g0 = Φ11, g1 = Φ12 of e^{At} (A of (B.1) with the
errata's −ωn²) and h = ∫ g1 = (1 − g0)/r², evaluated so that every expression stays exact as r → 0, where it
reduces continuously to the mass on a moving base (:mod:`.moving_base`).

This module holds the half-cycle constants, the regime thresholds and continuous sliding (Eqs. 31–38);
:mod:`.stick_slip` the stick-slip solution (Eqs. 26–30, A.5) and :mod:`.energy_gradient` the sensitivities of e_d,
both built on the constants and checks here. The shared propagator lives in :mod:`..kernel`.

References
----------
I. López, J. M. Busturia, H. Nijmeijer, "Energy dissipation of a friction damper", J. Sound Vib. 278 (2004) 539–561.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from frictiondamper_ros.errors import ComputationError
from frictiondamper_ros.physics import kernel
from frictiondamper_ros.physics.closed_forms import moving_base
from frictiondamper_ros.physics.parameters import require_in_range

#: The paper's range ωn/ω0 < 1, where its thresholds (38), (A.8) and the undamped forms (36), (37) hold. The
#: periodic-solution functions (sliding, stick-slip) accept any r ≥ 0 and check the solution they return.
PAPER_MAX_RATIO = 1.0


_CHECK_FRACTIONS = np.arange(1, 64) / 64.0


class ClosedFormError(ComputationError, ArithmeticError):
    """The closed-form solution does not exist or failed its validity checks at this operating point."""


def _check_ratio(r: float) -> float:
    return require_in_range("ratio", r, 0.0, math.inf)


def _check_paper_ratio(r: float) -> float:
    return require_in_range("ratio", r, 0.0, PAPER_MAX_RATIO, high_inclusive=False)


def _check_zeta(zeta: float) -> float:
    return require_in_range("damping_ratio", zeta, 0.0, 1.0, high_inclusive=False)


def _check_gamma(gamma: float) -> float:
    return require_in_range("gamma", gamma, 0.0, 1.0, low_inclusive=False)


def propagator(r: float, zeta: float, t: float) -> tuple[float, float, float]:
    """Slip-phase propagator functions (g0, g1, h) at elapsed time t, Eq. (26): P, g and G1 of
    :func:`.kernel.slip_basis` (g0 = Φ11, g1 = Φ12 of e^{At}, h = ∫₀ᵗ g1 = (1 − g0)/r²).

    The slip solution under a constant force F from (x1, v1) is x = g0 x1 + g1 v1 + F h,
    x' = −r² g1 x1 + (g0 − 2ζr g1) v1 + F g1.
    """
    p, g, _, G1 = kernel.slip_basis(kernel.slip_constants(r, zeta), t)
    return p, g, G1


@functools.lru_cache(maxsize=1024)
def _half_cycle_constants(r: float, zeta: float) -> tuple[float, float]:
    """B of Eq. (B.12) and q = x1 / f_r of the continuous-sliding solution (so that C = B(1 + r² q) + 2ζr).

    Cached per (r, ζ): one evaluation of a damper calls it several times (thresholds, solution, optimum).

    Derived from the half-cycle symmetry x(τ1 + π) = −x1, x'(τ1 + π) = −cos τ1 of the slip solution (26); equals the
    printed (B.12) for r < 1. Raises ClosedFormError where the symmetric solution is degenerate (ωd = 1, 2, …).
    """
    g0, g1, h = propagator(r, zeta, math.pi)
    a = zeta * r
    numerator = (g0 + 1.0) * (g0 - 2.0 * a * g1 + 1.0) + r * r * g1 * g1
    if g1 == 0.0 or numerator == 0.0 or g0 == -1.0:
        raise ClosedFormError("no symmetric continuous-sliding solution at this frequency ratio (ωd/ω0 integer)")
    b = numerator / (2.0 * g1)
    q = (h - g1 / b) / (g0 + 1.0)
    return b, q


def B(r: float, zeta: float = 0.0) -> float:
    """B(r, ζ) of Eq. (B.12): f_r = B cos ω0 t1 in continuous sliding, Eq. (32); B(0, ζ) = 2/π (Eq. 9)."""
    return _half_cycle_constants(_check_ratio(r), _check_zeta(zeta))[0]


def C(r: float, zeta: float = 0.0) -> float:
    """C(r, ζ) of Eq. (B.13), entering the threshold (38): f_r,th = B / √(1 + C²); C(0, ζ) = 2/π."""
    r, zeta = _check_ratio(r), _check_zeta(zeta)
    b, q = _half_cycle_constants(r, zeta)
    return b * (1.0 + r * r * q) + 2.0 * zeta * r


def full_stick_threshold(r: float, zeta: float = 0.0) -> float:
    """Friction at and above which a block at rest on the base never slips: √((1 − r²)² + (2ζr)²).

    The amplitude of F_req along the stuck motion x = sin τ; equals 1 for r = 0 (Eq. 2). Valid for every r ≥ 0.
    """
    if not (type(r) is float and type(zeta) is float and 0.0 <= r < math.inf and 0.0 <= zeta < 1.0):
        r = require_in_range("ratio", r, 0.0, math.inf)  # (the checks above inline, the hot path of the optimum)
        zeta = _check_zeta(zeta)
    return math.hypot(1.0 - r * r, 2.0 * zeta * r)


def friction_threshold(r: float, zeta: float = 0.0) -> float:
    """Onset of continuous sliding for γ = 1, Eq. (38): f_r,th = B / √(1 + C²); Eq. (8) ≈ 0.5370 at r = 0.

    Paper's range r < 1 only (ValueError otherwise).
    """
    return sliding_threshold(1.0, r, zeta)


def sliding_threshold(gamma: float, r: float, zeta: float = 0.0) -> float:
    """Upper end f_s2 of continuous sliding under static arrest, Eq. (A.8) generalized to r > 0 (r < 1).

    The sliding solution with f_d = γ f_s passes its friction reversal (τ1, x1 = q f_d) only while the friction the
    stick would need there exceeds f_s: sin τ1 − 2ζr cos τ1 − r² x1 > f_s with cos τ1 = f_d / B. Solving for the
    equality gives f_s2 = 1 / √(γ²/B² + (1 + γκ)²), κ = C/B − 1 = r² q + 2ζr/B. For γ = 1 this is Eq. (38), for
    r = 0 Eq. (A.8).
    """
    gamma, r, zeta = _check_gamma(gamma), _check_paper_ratio(r), _check_zeta(zeta)
    return _static_sliding_limit(gamma, r, zeta)


def _static_sliding_limit(gamma: float, r: float, zeta: float) -> float:
    """The formula of :func:`sliding_threshold` for any r ≥ 0 (for r ≥ 1 the sliding solution may end earlier,
    where its relative velocity touches zero inside the half cycle)."""
    b, q = _half_cycle_constants(r, zeta)
    kappa = r * r * q + 2.0 * zeta * r / b
    return 1.0 / math.sqrt((gamma / b) ** 2 + (1.0 + gamma * kappa) ** 2)


@dataclass(frozen=True)
class SlidingSolution:
    """The continuous-sliding periodic solution, Eqs. (31), (32), (34).

    Attributes
    ----------
    f_d : float
        Normalized (dynamic) friction force during the slip.
    tau1 : float
        Friction reversal ω0 t1 (relative velocity cos τ − x' turns negative), cos τ1 = f_d / B; in (0, π/2) for
        r < 1. τ2 = τ1 + π, Eq. (31).
    x1 : float
        Block displacement x2(t1) / X0 at the reversal; x(τ1 + π) = −x1.
    e_d : float
        Normalized energy per cycle, Eq. (34): e_d = 4 f_d (sin τ1 − x1).
    arrest_force : float
        |F_req| at the reversal: the friction a stick would need there (> f_d, or the solution would not exist).
        Under static arrest sliding passes the reversal only while this exceeds f_s (f_s < f_s2).
    """

    f_d: float
    tau1: float
    x1: float
    e_d: float
    arrest_force: float


def _check_half_cycle(f_d: float, r: float, zeta: float, tau1: float, x1: float, span: float) -> None:
    """Raise ClosedFormError unless cos τ − x' < 0 at 63 interior points of the slip (τ1, τ1 + span).

    With E = e^{(−ζr + iωd) t} (so g1 = Im E / ωd, g0 − 2ζr g1 = Re E − ζr Im E / ωd, Eq. 26) the relative
    velocity is Re(e^{iτ1} e^{it} − (cos τ1 − i c) E), c = (−r² x1 − ζr cos τ1 − f_d) / ωd: one complex exponential
    of the 2 × 63 exponents and one product, instead of a dozen real array operations.
    """
    omega_d = r * math.sqrt(1.0 - zeta * zeta)
    if omega_d <= 0.0:  # r = 0: x' = cos τ1 − f_d t
        c1 = math.cos(tau1)
        t = _CHECK_FRACTIONS * span
        if np.any(np.cos(tau1 + t) - c1 + f_d * t >= 0.0):
            raise ClosedFormError("relative velocity changes sign inside the slip phase")
        return
    w1, w2, z1, z2 = _half_cycle_terms(f_d, r, zeta, tau1, x1, span)
    waves = np.exp(np.multiply.outer(np.array([z1, z2]), _CHECK_FRACTIONS))
    relative = np.array([w1, w2]).dot(waves).real
    if (relative >= 0.0).any():
        raise ClosedFormError("relative velocity changes sign inside the slip phase")


def _half_cycle_terms(f_d: float, r: float, zeta: float, tau1: float, x1: float,
                      span: float) -> tuple[complex, complex, complex, complex]:
    """(w1, w2, z1, z2) with the relative velocity cos τ − x' = Re(w1 e^{z1 s} + w2 e^{z2 s}) at τ = τ1 + s · span
    of the slip of :func:`_check_half_cycle` (r > 0): w1 = e^{iτ1}, w2 = −cos τ1 + i c, z1 = i span,
    z2 = (−ζr + iω_d) span."""
    a = zeta * r
    omega_d = r * math.sqrt(1.0 - zeta * zeta)
    c1 = math.cos(tau1)
    coef = (-r * r * x1 - a * c1 - f_d) / omega_d
    return complex(c1, math.sin(tau1)), complex(-c1, coef), complex(0.0, span), complex(-a * span, omega_d * span)


def _half_cycles_hold(terms: list[tuple[complex, complex, complex, complex]]) -> bool:
    """Whether the relative velocity stays negative at the 63 check points of every slip of ``terms``
    (:func:`_half_cycle_terms`, r > 0): the test of :func:`_check_half_cycle` for many slips with one complex
    exponential (~1 µs a slip instead of ~11). The exponentials are the same; each value is the same two products
    summed, not a BLAS dot, so it may differ in its last bit, and the verdict is the same unless a value lies
    within rounding (~1e-16) of zero."""
    stacked = np.array(terms)
    waves = np.exp(stacked[:, 2:, None] * _CHECK_FRACTIONS)
    return bool(((stacked[:, :2, None] * waves).sum(axis=1).real < 0.0).all())


@functools.lru_cache(maxsize=1024)
def _sliding_half_cycle_slope(r: float, zeta: float) -> float:
    """max_k P(t_k) / sin t_k over the 63 points t_k = πk/64 of :func:`_check_half_cycle`, for continuous sliding
    (r > 0): with cos τ1 = f_d / B and x1 = q f_d (Eqs. 31, 32) the relative velocity there is
    f_d P(t) − sin τ1 sin t, P(t) = (cos t − Re E) / B + K Im E, K = (r² q + ζr / B + 1) / ωd and E = e^{(−ζr + iωd) t}
    (the expansion of :func:`_check_half_cycle`), so it is negative at every point iff f_d · this < sin τ1: one
    comparison per solution instead of 63 complex exponentials (cached per (r, ζ); the r ≥ 1 optimum tries sliding
    first at every f_s it evaluates)."""
    b, q = _half_cycle_constants(r, zeta)
    a = zeta * r
    omega_d = r * math.sqrt(1.0 - zeta * zeta)
    t = _CHECK_FRACTIONS * math.pi
    decay = np.exp(-a * t)
    k = (r * r * q + a / b + 1.0) / omega_d
    slope = ((np.cos(t) - decay * np.cos(omega_d * t)) / b + k * decay * np.sin(omega_d * t)) / np.sin(t)
    return float(slope.max())


def sliding_solution(f_d: float, r: float, zeta: float = 0.0, *,
                     static_friction: float | None = None) -> SlidingSolution:
    """Continuous sliding with friction f_d: τ1 from Eq. (32), e_d from Eq. (34).

    Parameters
    ----------
    f_d : float
        Normalized friction force while slipping (f_r for γ = 1, γ f_s otherwise); > 0.
    r, zeta : float
        Frequency ratio ωn/ω0 ≥ 0 and damping ratio in [0, 1).
    static_friction : float, optional
        f_s: only the solution that passes its reversals under static arrest (``arrest_force`` > f_s), the steady
        state from rest where it exists; tested before the 63-point check of the half cycle, which then runs only
        where it decides (the r ≥ 1 optimum tries sliding first at every f_s it evaluates).

    Returns
    -------
    SlidingSolution
        Under Coulomb friction (γ = 1) a steady state for f_d < f_r,th of Eq. (38); with γ < 1 under static
        arrest only while ``arrest_force`` > f_s.

    Raises
    ------
    ClosedFormError
        If no symmetric sliding solution with one friction reversal per half cycle exists (|f_d| ≥ |B|, the
        reversal would stick even with dynamic friction, or the relative velocity vanishes inside the half cycle;
        the last is checked at 63 points for r > 0 and is what limits the solution for r ≥ 1), or, with
        ``static_friction``, when the reversal would stick under it.
    """
    if not (type(f_d) is float and type(r) is float and type(zeta) is float and 0.0 < f_d < math.inf
            and 0.0 <= r < math.inf and 0.0 <= zeta < 1.0):  # the checks below, inline for plain valid floats
        r, zeta = _check_ratio(r), _check_zeta(zeta)
        f_d = require_in_range("friction", f_d, 0.0, math.inf, low_inclusive=False)
    b, q = _half_cycle_constants(r, zeta)
    cos1 = f_d / b
    if abs(cos1) >= 1.0:
        raise ClosedFormError("no continuous sliding: f_d ≥ |B(r, ζ)| (Eq. 32)")
    tau1 = math.acos(cos1)
    sin1 = math.sqrt(1.0 - cos1 * cos1)
    x1 = q * f_d
    arrest = sin1 - 2.0 * zeta * r * cos1 - r * r * x1
    if arrest <= f_d:
        raise ClosedFormError("no continuous sliding: the friction reversal would stick (beyond Eq. 38)")
    if static_friction is not None and arrest <= static_friction:
        raise ClosedFormError("no continuous sliding from rest: the reversal sticks under static friction")
    if r > 0.0 and f_d * _sliding_half_cycle_slope(r, zeta) >= sin1:  # _check_half_cycle over the half cycle
        raise ClosedFormError("relative velocity changes sign inside the slip phase")
    return SlidingSolution(f_d=f_d, tau1=tau1, x1=x1, e_d=4.0 * f_d * (sin1 - x1), arrest_force=arrest)


def sliding_energy_from_angle(tau1: float, r: float, zeta: float = 0.0) -> float:
    """e_d of continuous sliding as a function of the reversal angle τ1, Eq. (34) (Eq. 21 at r = 0).

    e_d = 2B sin 2τ1 − 4B² q cos² τ1, equivalent to the printed form of (34).
    """
    b, q = _half_cycle_constants(_check_ratio(r), _check_zeta(zeta))
    return 2.0 * b * math.sin(2.0 * tau1) - 4.0 * b * b * q * math.cos(tau1) ** 2


def optimum_angle(r: float, zeta: float = 0.0) -> float:
    """Reversal angle ω0 t1 maximizing Eq. (34), Eq. (35), taken with atan2 (errata) on the branch with f_r > 0.

    2θ = atan2(2B, −2B² q) in (0, 2π): the root of tan 2θ in (0, π/2) for B > 0 (every r < 1), θ = π/4 at ζ = 0.
    """
    b, q = _half_cycle_constants(_check_ratio(r), _check_zeta(zeta))
    return 0.5 * (math.atan2(2.0 * b, -2.0 * b * b * q) % (2.0 * math.pi))


@dataclass(frozen=True)
class SlidingOptimum:
    """Maximum of the continuous-sliding dissipation, Eqs. (34), (35).

    Attributes
    ----------
    f_d : float
        Friction maximizing e_d in continuous sliding, f = B cos θ (Eq. 23 at r = 0, Eq. 36 at ζ = 0).
    e_d : float
        The maximum, 2|B|√(1 + B²q²) − 2B²q (Eq. 24 at r = 0, Eq. 37 at ζ = 0).
    tau1 : float
        The optimum reversal angle θ of Eq. (35).
    in_sliding : bool
        Whether the sliding solution at ``f_d`` exists (γ = 1): below the threshold of Eq. (38) for r < 1 (Fig. 7).
        When False the optimum is not a steady state and must be sought in stick-slip.
    """

    f_d: float
    e_d: float
    tau1: float
    in_sliding: bool


def sliding_optimum(r: float, zeta: float = 0.0) -> SlidingOptimum:
    """Closed-form optimum of continuous sliding, Eqs. (35) into (32) and (34)."""
    r, zeta = _check_ratio(r), _check_zeta(zeta)
    b, q = _half_cycle_constants(r, zeta)
    theta = 0.5 * (math.atan2(2.0 * b, -2.0 * b * b * q) % (2.0 * math.pi))
    bq = b * q
    e_max = 2.0 * abs(b) * math.hypot(1.0, bq) - 2.0 * b * bq
    f_opt = b * math.cos(theta)
    try:
        in_sliding = f_opt > 0.0 and sliding_solution(f_opt, r, zeta) is not None
    except ClosedFormError:
        in_sliding = False
    return SlidingOptimum(f_d=f_opt, e_d=e_max, tau1=theta, in_sliding=in_sliding)


def undamped_optimum_friction(r: float) -> float:
    """Eq. (36): optimum friction for ζ → 0, r (1 + cos rπ) / (√2 sin rπ); √2/π at r = 0."""
    r = _check_paper_ratio(r)
    if r == 0.0:
        return moving_base.OPTIMUM_FRICTION
    return r * (1.0 + math.cos(r * math.pi)) / (math.sqrt(2.0) * math.sin(r * math.pi))


def undamped_max_energy(r: float) -> float:
    """Eq. (37): maximum e_d for ζ → 0, 2r (1 + cos rπ) / sin rπ; 4/π at r = 0."""
    r = _check_paper_ratio(r)
    if r == 0.0:
        return moving_base.MAX_ENERGY
    return 2.0 * r * (1.0 + math.cos(r * math.pi)) / math.sin(r * math.pi)
