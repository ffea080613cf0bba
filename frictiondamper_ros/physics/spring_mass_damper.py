"""Spring-mass-damper on a moving base: the closed forms of Sec. 4 and Appendix B of López et al. (2004).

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

Why one module of ~700 lines: it is one concept, the closed forms of one section of the paper (continuous sliding,
stick-slip, their thresholds and energies, with the validation of each), which share the half-cycle constants and
cite each other; the shared propagator lives in :mod:`.kernel`.

References
----------
I. López, J. M. Busturia, H. Nijmeijer, "Energy dissipation of a friction damper", J. Sound Vib. 278 (2004) 539–561.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from frictiondamper_ros.errors import ComputationError
from frictiondamper_ros.physics import kernel, moving_base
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
    a = zeta * r
    omega_d = r * math.sqrt(1.0 - zeta * zeta)
    c1 = math.cos(tau1)
    if omega_d <= 0.0:  # r = 0: x' = cos τ1 − f_d t
        t = _CHECK_FRACTIONS * span
        if np.any(np.cos(tau1 + t) - c1 + f_d * t >= 0.0):
            raise ClosedFormError("relative velocity changes sign inside the slip phase")
        return
    coef = (-r * r * x1 - a * c1 - f_d) / omega_d
    waves = np.exp(np.multiply.outer(np.array([complex(0.0, span), complex(-a * span, omega_d * span)]),
                                     _CHECK_FRACTIONS))
    relative = np.array([complex(c1, math.sin(tau1)), complex(-c1, coef)]).dot(waves).real
    if (relative >= 0.0).any():
        raise ClosedFormError("relative velocity changes sign inside the slip phase")


def sliding_solution(f_d: float, r: float, zeta: float = 0.0) -> SlidingSolution:
    """Continuous sliding with friction f_d: τ1 from Eq. (32), e_d from Eq. (34).

    Parameters
    ----------
    f_d : float
        Normalized friction force while slipping (f_r for γ = 1, γ f_s otherwise); > 0.
    r, zeta : float
        Frequency ratio ωn/ω0 ≥ 0 and damping ratio in [0, 1).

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
        the last is checked at 63 points for r > 0 and is what limits the solution for r ≥ 1).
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
    if r > 0.0:
        _check_half_cycle(f_d, r, zeta, tau1, x1, math.pi)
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


# --------------------------------------------------------------------------------------------------------------------
# Stick-slip: boundary conditions (27)-(30) solved by Newton's method on the closed-form slip solution (26).


@dataclass(frozen=True)
class StickSlipSolution:
    """The symmetric stick-slip periodic solution with two lock-ups per cycle, Eqs. (26)–(30).

    Attributes
    ----------
    f_s, gamma : float
        Static friction and γ; the block breaks away at F_req = −f_s and slips under −f_d = −γ f_s.
    tau1, tau2 : float
        Breakaway and arrest instants ω0 t1 < ω0 t2 ≤ ω0 t1 + π of the first half cycle.
    x1, x2 : float
        Block displacement at τ1 and τ2.
    e_d : float
        Normalized energy per cycle, e_d = 2 f_d [x2 − x1 − (sin τ2 − sin τ1)] (Eq. 33).
    arrest_force : float
        |F_req(τ2)|, the friction the stick needs at the arrest: ≤ f_d means the block re-sticks under either arrest
        law (f_s ≥ f_s1); between f_d and f_s only static friction holds it (the lower branch of Fig. 9).
    """

    f_s: float
    gamma: float
    tau1: float
    tau2: float
    x1: float
    x2: float
    e_d: float
    arrest_force: float


def _slip_end(f_d: float, r: float, zeta: float, tau1: float, x1: float, t: float) -> tuple[float, float, float]:
    """Displacement change Δx, velocity and acceleration at τ1 + t of the slip under −f_d started stuck at τ1."""
    g0, g1, h = propagator(r, zeta, t)
    a = zeta * r
    v1 = math.cos(tau1)
    dx = -r * r * h * x1 + g1 * v1 - f_d * h
    y = -r * r * g1 * x1 + (g0 - 2.0 * a * g1) * v1 - f_d * g1
    acc = -f_d - 2.0 * a * y - r * r * (x1 + dx)
    return dx, y, acc


def _stick_slip_residual(
    unknowns: tuple[float, float, float], f_s: float, f_d: float, r: float, zeta: float
) -> tuple[tuple[float, float, float], list[list[float]]]:
    """Residuals of (30), (28), (29) and their analytic Jacobian in the unknowns (τ1, τ2, x1)."""
    tau1, tau2, x1 = unknowns
    k = r * r  # products regrouped only where the floats stay the same: −r·r = −(r·r), 2(ζr) = (2ζ)r exactly
    c = 2.0 * zeta * r
    t = tau2 - tau1
    tt = t * t
    g0, g1, h = propagator(r, zeta, t)
    s1, c1, s2, c2 = math.sin(tau1), math.cos(tau1), math.sin(tau2), math.cos(tau2)
    dx = -k * h * x1 + g1 * c1 - f_d * h
    x2 = x1 + dx
    gv = g0 - c * g1
    y2 = -k * g1 * x1 + gv * c1 - f_d * g1
    acc2 = -f_d - c * y2 - k * x2
    e1 = s1 - c * c1 - k * x1 - f_s  # (30): breakaway, F_req(τ1) = −f_s
    # (28): zero relative velocity at τ2, divided by t² to remove the trivial root t = 0 (a double root when γ = 1)
    w = y2 - c2
    e2 = w / tt
    w_ttt = 2.0 * w / (tt * t)
    d_dt = (acc2 + s2) / tt - w_ttt
    e3 = x2 + x1 - s1 - s2  # (29): symmetry of the relative displacement
    jac = [
        [c1 + c * s1, 0.0, -k],
        [(-acc2 - gv * s1) / tt + w_ttt, d_dt, -k * g1 / tt],
        [-y2 - g1 * s1 - c1, w, g0 + 1.0],
    ]
    return (e1, e2, e3), jac


def _solve3(m: list[list[float]], rhs: tuple[float, float, float]) -> tuple[float, float, float]:
    """Cramer's rule for a 3 × 3 system (faster than numpy for one small solve)."""
    (a, b, c), (d, e, f), (g, h, i) = m
    r0, r1, r2 = rhs
    ei_fh, fg_di, dh_eg = e * i - f * h, f * g - d * i, d * h - e * g
    det = a * ei_fh + b * fg_di + c * dh_eg
    if det == 0.0 or not math.isfinite(det):
        raise ClosedFormError("singular Jacobian in the stick-slip Newton solve")
    # Columns replaced by the right-hand side, expanded along that column.
    x0 = r0 * ei_fh + b * (f * r2 - r1 * i) + c * (r1 * h - e * r2)
    x1 = a * (r1 * i - f * r2) + r0 * fg_di + c * (d * r2 - r1 * g)
    x2 = a * (e * r2 - r1 * h) + b * (r1 * g - d * r2) + r0 * dh_eg
    return x0 / det, x1 / det, x2 / det


def _moving_base_seed(f_s: float, gamma: float) -> tuple[float, float, float]:
    """(τ1, τ2, x1) of the r = 0 solution, x1 taken from the symmetry condition (29) (neutral at r = 0)."""
    f_d = gamma * f_s
    tau1 = math.asin(min(f_s, 1.0 - 1e-12))
    tau2 = moving_base.arrest_instant(min(f_s, 1.0 - 1e-12), gamma)
    t = tau2 - tau1
    dx = math.cos(tau1) * t - 0.5 * f_d * t * t
    return tau1, tau2, 0.5 * (math.sin(tau1) + math.sin(tau2) - dx)


def _blended_seed(f_s: float, gamma: float, r: float, zeta: float) -> tuple[float, float, float]:
    """(τ1, τ2, x1) interpolated between the two ends of the stick-slip range.

    At f_s2 the stick phase vanishes (τ2 = τ1 + π, the sliding solution); at full stick the slip vanishes at the
    minimum of F_req along x = sin τ. The slip length is interpolated as π √(1 − u) (exact to a few per cent at
    r = 0) and τ1 is taken from the breakaway condition (30) for the interpolated x1.
    """
    f_lo = sliding_threshold(gamma, r, zeta)
    f_hi = full_stick_threshold(r, zeta)
    b, q = _half_cycle_constants(r, zeta)
    u = min(max((f_s - f_lo) / (f_hi - f_lo), 0.0), 1.0)
    f_d_lo = gamma * f_lo
    tau_lo = math.acos(min(f_d_lo / b, 1.0))
    tau_hi = -0.5 * math.pi - math.atan2(2.0 * zeta * r, r * r - 1.0)
    tau_hi += 2.0 * math.pi * round((tau_lo - tau_hi) / (2.0 * math.pi))
    x1 = (1.0 - u) * q * f_d_lo + u * math.sin(tau_hi)
    span = math.pi * math.sqrt(1.0 - u)
    return _polish_seed(_breakaway_for(f_s, r, zeta, x1, tau_lo), span, x1, f_s, gamma * f_s, r, zeta)


def _breakaway_for(f_s: float, r: float, zeta: float, x1: float, near: float) -> float:
    """τ1 solving the breakaway condition (30), sin τ1 − 2ζr cos τ1 = f_s + r² x1, nearest ``near``.

    Of the two roots per period the one where F_req falls through −f_s along the stick,
    dF_req/dτ = (r² − 1) cos τ − 2ζr sin τ < 0, is preferred.
    """
    psi = math.atan(2.0 * zeta * r)
    base = math.asin(min(max((f_s + r * r * x1) / math.sqrt(1.0 + (2.0 * zeta * r) ** 2), -1.0), 1.0))
    best = None
    for root in (psi + base, psi + math.pi - base):
        root += 2.0 * math.pi * round((near - root) / (2.0 * math.pi))
        falling = (r * r - 1.0) * math.cos(root) - 2.0 * zeta * r * math.sin(root) < 0.0
        key = (not falling, abs(root - near))
        if best is None or key < best[0]:
            best = (key, root)
    return best[1]


def _polish_seed(
    tau1: float, span: float, x1: float, f_s: float, f_d: float, r: float, zeta: float, sweeps: int = 2
) -> tuple[float, float, float]:
    """A few block Gauss-Seidel sweeps: x1 from the (linear) symmetry condition (29), τ1 from (30), slip length
    from one Newton step on (28). Brings a rough seed into Newton's basin of attraction."""
    for _ in range(sweeps):
        g0, g1, h = propagator(r, zeta, span)
        if abs(g0 + 1.0) > 1e-3:
            x1 = (math.sin(tau1) + math.sin(tau1 + span) + f_d * h - g1 * math.cos(tau1)) / (g0 + 1.0)
        tau1 = _breakaway_for(f_s, r, zeta, x1, tau1)
        _, y, acc = _slip_end(f_d, r, zeta, tau1, x1, span)
        w = (y - math.cos(tau1 + span)) / span**2  # (28) without its trivial root, as in the Newton residual
        slope = (acc + math.sin(tau1 + span)) / span**2 - 2.0 * w / span
        if slope != 0.0:
            span = min(max(span - w / slope, 0.5 * span), math.pi)
    return tau1, tau1 + span, x1


def _continuation(
    f_s: float, gamma: float, r: float, zeta: float, steps: int = 24, check_steps: bool = True
) -> tuple[tuple[float, float, float], float, float]:
    """Newton continuation in f_s from just above f_s2 (where the solution is the sliding one) up to f_s.

    Every step's root is validated unless ``check_steps`` is False (then only the last one is)."""
    f_lo = _static_sliding_limit(gamma, r, zeta)
    b, q = _half_cycle_constants(r, zeta)
    if not 0.0 < f_lo < f_s:
        raise ClosedFormError("no continuation start: f_s is not above the static limit of continuous sliding")
    f_d_lo = gamma * f_lo
    tau_lo = math.acos(min(f_d_lo / b, 1.0))
    u: tuple[float, float, float] = (tau_lo, tau_lo + math.pi, q * f_d_lo)
    x2 = arrest = math.nan
    for k in range(1, steps + 1):
        f_k = f_lo + (f_s - f_lo) * (k / steps) ** 2  # finer steps near f_s2, where τ2 − τ1 moves fastest
        u = _newton(u, f_k, gamma * f_k, r, zeta)
        if check_steps or k == steps:
            x2, arrest = _check_stick_slip(u, f_k, gamma * f_k, r, zeta)
    return u, x2, arrest


def _newton(
    seed: tuple[float, float, float], f_s: float, f_d: float, r: float, zeta: float, max_iter: int = 40
) -> tuple[float, float, float]:
    """Damped Newton iteration on (27)–(30); raises ClosedFormError when it does not converge."""
    u = seed
    res, jac = _stick_slip_residual(u, f_s, f_d, r, zeta)
    norm = max(abs(res[0]), abs(res[1]), abs(res[2]))
    for _ in range(max_iter):
        if norm < 1e-13:
            return u
        step = _solve3(jac, res)
        lam = 1.0
        while True:
            trial = (u[0] - lam * step[0], u[1] - lam * step[1], u[2] - lam * step[2])
            if trial[1] > trial[0]:
                res_t, jac_t = _stick_slip_residual(trial, f_s, f_d, r, zeta)
                norm_t = max(abs(res_t[0]), abs(res_t[1]), abs(res_t[2]))
                if norm_t < norm or norm_t < 1e-13:
                    break
            lam *= 0.5
            if lam < 1e-6:
                raise ClosedFormError("stick-slip Newton solve stalled")
        u, res, jac, norm = trial, res_t, jac_t, norm_t
    if norm < 1e-12:
        return u
    raise ClosedFormError(f"stick-slip Newton solve did not converge (residual {norm:.1e})")


def _check_stick_slip(
    u: tuple[float, float, float], f_s: float, f_d: float, r: float, zeta: float
) -> tuple[float, float]:
    """Validity of a Newton root: slip without an earlier zero of the relative velocity, stick held on [τ2, τ1 + π].

    Returns (x2, |F_req(τ2)|); raises ClosedFormError if the root is not the physical stick-slip solution.
    """
    tau1, tau2, x1 = u
    span = tau2 - tau1
    tol = 1e-9
    if not (0.0 < span <= math.pi + tol):
        raise ClosedFormError("stick-slip root has a slip phase outside (0, π]")
    # Relative velocity cos τ − x' must stay negative inside the slip (block faster than the base).
    _check_half_cycle(f_d, r, zeta, tau1, x1, span)
    dx, _, _ = _slip_end(f_d, r, zeta, tau1, x1, span)
    x2 = x1 + dx
    # Stick on [τ2, τ1 + π]: F_req(τ) = (r² − 1) sin τ + 2ζr cos τ + r² (x2 − sin τ2) must keep |F_req| ≤ f_s.
    offset = r * r * (x2 - math.sin(tau2))
    p, qc = r * r - 1.0, 2.0 * zeta * r

    def f_req(tau: float) -> float:
        return p * math.sin(tau) + qc * math.cos(tau) + offset

    arrest = abs(f_req(tau2))
    worst = max(arrest, abs(f_req(tau1 + math.pi)))
    phase = math.atan2(p, qc)  # f_req = R cos(τ − phase) + offset: extremes at τ = phase + kπ
    for k in range(-2, 5):
        tau = phase + k * math.pi
        if tau2 < tau < tau1 + math.pi:
            worst = max(worst, abs(f_req(tau)))
    if worst > f_s * (1.0 + 1e-9) + 1e-12:
        raise ClosedFormError("the stick phase would break before the next half cycle")
    return x2, arrest


def stick_slip_solution(
    f_s: float,
    gamma: float,
    r: float,
    zeta: float = 0.0,
    *,
    seed: tuple[float, float, float] | None = None,
) -> StickSlipSolution:
    """Stick-slip periodic solution: Eqs. (27)–(30) with the slip solution (26), solved by Newton's method.

    Seeded with ``seed``, a blend of the two ends of the stick-slip range, or the r = 0 solution (Eqs. 2, 4); when
    those fail, by continuation in f_s from f_s2, where the solution is the sliding one. At r = 0 the closed form
    of :mod:`.moving_base` is used directly.

    Parameters
    ----------
    f_s : float
        Normalized static friction force, f_s2(γ, r, ζ) ≤ f_s < √((1 − r²)² + (2ζr)²) (full stick, > 1 for a
        damped damper near r = 1; ValueError outside (0, full stick)).
    gamma : float
        μd / μs in (0, 1]; the block slips under f_d = γ f_s.
    r, zeta : float
        Frequency ratio ≥ 0 and damping ratio in [0, 1). For r ≥ 1 (beyond the paper: more lock-ups per cycle
        are possible and the motion reached from rest need not be this symmetric orbit) Newton's method starts
        from ``seed`` (e.g. a simulator orbit's or a neighbouring solution's), else by continuation from the
        static limit of continuous sliding (the formula of :func:`sliding_threshold`); the result is the
        symmetric two-lock-up orbit it converges to, validated as for r < 1 but not checked for stability.
    seed : tuple, optional
        Starting (τ1, τ2, x1), e.g. a neighbouring solution's.

    Returns
    -------
    StickSlipSolution

    Raises
    ------
    ClosedFormError
        If no valid stick-slip solution with two lock-ups per cycle is found.
    """
    if not (type(f_s) is float and type(gamma) is float and type(r) is float and type(zeta) is float
            and 0.0 < gamma <= 1.0 and 0.0 <= r < math.inf and 0.0 <= zeta < 1.0
            and 0.0 < f_s < math.hypot(1.0 - r * r, 2.0 * zeta * r)):  # the checks below, inline for valid floats
        gamma, r, zeta = _check_gamma(gamma), _check_ratio(r), _check_zeta(zeta)
        # Up to full stick, which exceeds 1 for a damped damper near r = 1 (√((1 − r²)² + (2ζr)²)).
        f_s = require_in_range("friction", f_s, 0.0, full_stick_threshold(r, zeta), low_inclusive=False,
                               high_inclusive=False)
    f_d = gamma * f_s
    if r == 0.0:
        tau1 = math.asin(f_s)
        tau2 = moving_base.arrest_instant(f_s, gamma)
        if tau2 > tau1 + math.pi * (1.0 + 1e-12):
            raise ClosedFormError("no stick phase: the block slides continuously below f_s2")
        e_d = moving_base.energy_from_instants(f_d, tau1, tau2)
        t = tau2 - tau1
        dx = math.cos(tau1) * t - 0.5 * f_d * t * t
        x1 = 0.5 * (math.sin(tau1) + math.sin(tau2) - dx)
        return StickSlipSolution(f_s, gamma, tau1, tau2, x1, x1 + dx, e_d, abs(math.sin(tau2)))
    u = None
    errors: list[str] = []
    starts = [lambda: seed] if seed is not None else []
    if r < PAPER_MAX_RATIO:
        starts += [lambda: _blended_seed(f_s, gamma, r, zeta), lambda: _moving_base_seed(f_s, gamma)]
    for start in starts:  # seeds built lazily: the first usually converges
        try:
            u = _newton(start(), f_s, f_d, r, zeta)
            x2, arrest = _check_stick_slip(u, f_s, f_d, r, zeta)
            break
        except ClosedFormError as exc:
            errors.append(str(exc))
            u = None
    if u is None:  # continuation in f_s from the onset of continuous sliding, where the solution is known
        try:
            u, x2, arrest = (_continuation(f_s, gamma, r, zeta) if r < PAPER_MAX_RATIO
                             else _continuation(f_s, gamma, r, zeta, steps=8, check_steps=False))
        except ClosedFormError as exc:
            raise ClosedFormError(f"stick-slip solution not found: {'; '.join([*errors, str(exc)])}") from None
    tau1, tau2, x1 = u
    e_d = 2.0 * f_d * (x2 - x1 - (math.sin(tau2) - math.sin(tau1)))
    return StickSlipSolution(f_s, gamma, tau1, tau2, x1, x2, e_d, arrest)


def stick_slip_threshold(gamma: float, r: float, zeta: float = 0.0) -> float | None:
    """Lower end f_s1 of unambiguous stick-slip, Eq. (A.5) generalized to r > 0 (r < 1), by root finding.

    f_s1 is where the stick-slip solution re-sticks exactly at the dynamic friction, |F_req(τ2)| = γ f_s (A.4).
    Above it (up to full stick) the block re-sticks under either arrest law. The root of
    |F_req(τ2)| − γ f_s is bracketed between f_s2 (where |F_req(τ2)| = f_s2 > γ f_s2) and full stick, and found by
    Brent's method on warm-started stick-slip solutions. Returns f_s2 (= Eq. 38) for γ = 1 and None when no
    stick-slip region exists (γ below γ_min ≈ 0.44 at r = 0, Eq. A.6).
    """
    gamma, r, zeta = _check_gamma(gamma), _check_paper_ratio(r), _check_zeta(zeta)
    if gamma == 1.0:
        return friction_threshold(r, zeta)
    if r == 0.0:
        return moving_base.stick_slip_threshold(gamma)
    f_lo = sliding_threshold(gamma, r, zeta)
    f_hi = full_stick_threshold(r, zeta)  # > 1 for a damped damper near r = 1
    if f_lo >= f_hi:
        return None
    seed: list[tuple[float, float, float] | None] = [None]

    def excess(f_s: float) -> float:
        sol = stick_slip_solution(f_s, gamma, r, zeta, seed=seed[0])
        seed[0] = (sol.tau1, sol.tau2, sol.x1)
        return sol.arrest_force - gamma * f_s

    top = f_hi
    for shrink in (1e-9, 1e-6, 1e-4, 1e-2):
        top = f_hi - shrink * (f_hi - f_lo)
        try:
            upper = excess(top)
            break
        except ClosedFormError:
            continue
    else:
        raise ClosedFormError("stick-slip solution not found near full stick")
    if upper >= 0.0:
        return None
    bottom = f_lo + 1e-6 * (f_hi - f_lo)
    if excess(bottom) <= 0.0:
        raise ClosedFormError("f_s1 bracket: the arrest force is below f_d already at f_s2")
    return brentq(excess, bottom, top, xtol=1e-14, rtol=8.9e-16)


# --------------------------------------------------------------------------------------------------------------------
# Sensitivities of e_d to f_s and r (first-order uncertainty propagation), at fixed γ and ζ.

#: Relative step in r of the central differences of the smooth closed forms (B, q of Eq. B.12 and the stick-slip
#: residuals at a fixed root): truncation ~(1e-5)² and roundoff ~1e-16 / 1e-5, both ~1e-10 relative.
_RATIO_STEP = 1e-5


def half_cycle_constants_slope(r: float, zeta: float) -> tuple[float, float, float, float]:
    """(B, q, dB/dr, dq/dr) of Eq. (B.12) by a central difference in r (step 1e-5 r; zero slopes at r = 0)."""
    b, q = _half_cycle_constants(r, zeta)
    if r == 0.0:
        return b, q, 0.0, 0.0
    step = _RATIO_STEP * r
    b_hi, q_hi = _half_cycle_constants(r + step, zeta)
    b_lo, q_lo = _half_cycle_constants(r - step, zeta)
    return b, q, (b_hi - b_lo) / (2.0 * step), (q_hi - q_lo) / (2.0 * step)


def sliding_energy_gradient(f_d: float, gamma: float, r: float, zeta: float) -> tuple[float, float]:
    """(∂e_d/∂f_s, ∂e_d/∂r) of continuous sliding, Eq. (34) e_d = 4 f_d (sin τ1 − q f_d), cos τ1 = f_d / B (32).

    Analytic in f_d = γ f_s; through B(r), q(r) (central differences) in r. The caller has checked that the sliding
    solution exists at (f_d, r, ζ) (:func:`sliding_solution`).
    """
    b, q, db, dq = half_cycle_constants_slope(r, zeta)
    sin1 = math.sqrt(1.0 - (f_d / b) ** 2)
    de_dfd = 4.0 * (sin1 - 2.0 * q * f_d) - 4.0 * f_d * f_d / (b * b * sin1)
    de_db = 4.0 * f_d**3 / (b**3 * sin1)
    return gamma * de_dfd, de_db * db - 4.0 * f_d * f_d * dq


def stick_slip_energy_gradient(
    f_s: float, gamma: float, r: float, zeta: float, tau1: float, tau2: float, x1: float
) -> tuple[float, float]:
    """(∂e_d/∂f_s, ∂e_d/∂r) of the stick-slip solution (τ1, τ2, x1) of Eqs. (27)–(30), (33).

    Implicit function theorem on the residuals R(u; f_s, r) = 0 of :func:`_stick_slip_residual`, u = (τ1, τ2, x1),
    with e_d = 2 f_d (R3 + 2 sin τ1 − 2 x1) (Eq. 33 with x2 eliminated through the symmetry residual R3 of Eq. 29):
    de_d/dp = ∂e_d/∂p − λ · ∂R/∂p with Jᵀ λ = ∂e_d/∂u. J (analytic) and ∂R/∂f_s are exact; ∂R/∂r is a central
    difference of R at the fixed root (relative step 1e-5, ~1e-10 relative error). The caller passes a validated
    root (:func:`stick_slip_solution`).
    """
    f_d = gamma * f_s
    u = (tau1, tau2, x1)
    _, jac = _stick_slip_residual(u, f_s, f_d, r, zeta)
    t = tau2 - tau1
    _, g1, h = propagator(r, zeta, t)
    de_du = (2.0 * f_d * (jac[2][0] + 2.0 * math.cos(tau1)), 2.0 * f_d * jac[2][1], 2.0 * f_d * (jac[2][2] - 2.0))
    transposed = [[jac[0][0], jac[1][0], jac[2][0]], [jac[0][1], jac[1][1], jac[2][1]],
                  [jac[0][2], jac[1][2], jac[2][2]]]
    lam = _solve3(transposed, de_du)
    # f_s: e1 = ... − f_s; f_d enters y2 as −f_d g1 (e2 = (y2 − cos τ2)/t²) and x2 as −f_d h (e3).
    dr_dfs = (-1.0, -gamma * g1 / (t * t), -gamma * h)
    de_dfs = 2.0 * gamma * (2.0 * math.sin(tau1) - 2.0 * x1) - 2.0 * f_d * gamma * h
    grad_fs = de_dfs - (lam[0] * dr_dfs[0] + lam[1] * dr_dfs[1] + lam[2] * dr_dfs[2])
    if r == 0.0:
        return grad_fs, 0.0
    step = _RATIO_STEP * r
    hi, _ = _stick_slip_residual(u, f_s, f_d, r + step, zeta)
    lo, _ = _stick_slip_residual(u, f_s, f_d, r - step, zeta)
    dr_dr = [(a - b) / (2.0 * step) for a, b in zip(hi, lo, strict=True)]
    grad_r = 2.0 * f_d * dr_dr[2] - (lam[0] * dr_dr[0] + lam[1] * dr_dr[1] + lam[2] * dr_dr[2])
    return grad_fs, grad_r
