"""Mass on a moving base (r = 0): the closed forms of Secs. 2–3 and Appendix A of López et al. (2004).

Non-dimensional time τ = ω0 t, base displacement x0 = sin τ. Symbols:

- ``f_s``  normalized static friction force μs N / (m ω0² X0), Eq. (A.1); f_r of Eq. (2) when γ = 1.
- ``gamma`` γ = μd / μs, Eq. (A.1); the block slips under the dynamic friction f_d = γ f_s.
- ``e_d``  energy dissipated per cycle normalized by m ω0² X0², Eq. (20).
- ``tau1``, ``tau2``  ω0 t1 (end of stick, start of slip) and ω0 t2 (end of slip) in the half cycle of negative base
  acceleration; the other half cycle follows by τ3 = τ1 + π, τ4 = τ2 + π, Eq. (5).

All functions take plain floats and raise ValueError (one line naming the parameter and its range) on bad input.

References
----------
I. López, J. M. Busturia, H. Nijmeijer, "Energy dissipation of a friction damper", J. Sound Vib. 278 (2004) 539–561.
"""

from __future__ import annotations

import math

from scipy.optimize import brentq

from frictiondamper_ros.physics.parameters import require_in_range

#: Eq. (8): onset of continuous sliding for γ = 1, 1 / sqrt(1 + π²/4) ≈ 0.5370.
FRICTION_THRESHOLD = 1.0 / math.sqrt(1.0 + math.pi**2 / 4.0)
#: Eq. (23): normalized friction of maximum dissipation, √2 / π ≈ 0.4502.
OPTIMUM_FRICTION = math.sqrt(2.0) / math.pi
#: Eq. (24): maximum normalized dissipation per cycle, 4 / π ≈ 1.2732.
MAX_ENERGY = 4.0 / math.pi
#: Eq. (A.10): below this γ the sliding optimum (23) lies above f_s2 and is ambiguous.
GAMMA_MIN_SLIDING_OPTIMUM = 2.0 / math.pi

_XTOL = 1e-15  # absolute tolerance on τ for the bracketed roots: e_d is then exact to ~1e-14


def _check_friction(f_s: float, name: str = "friction") -> float:
    return require_in_range(name, f_s, 0.0, 1.0, low_inclusive=False, high_inclusive=False)


def _check_gamma(gamma: float) -> float:
    return require_in_range("gamma", gamma, 0.0, 1.0, low_inclusive=False)


def breakaway_instant(f_s: float) -> float:
    """End of the stick phase, τ1 = arcsin f_s, Eqs. (2) and (A.2).

    Parameters
    ----------
    f_s : float
        Normalized static friction force, in (0, 1).

    Returns
    -------
    float
        τ1 = ω0 t1 in (0, π/2).
    """
    return math.asin(_check_friction(f_s))


def arrest_instant(f_s: float, gamma: float = 1.0) -> float:
    """End of the slip phase τ2: the first root after τ1 of γ f_s (τ2 − τ1) = cos τ1 − cos τ2, Eqs. (4) and (A.3).

    The relative velocity g(τ) = cos τ1 − γ f_s (τ − τ1) − cos τ is positive just after τ1 and decreases
    monotonically on [π − arcsin f_d, 2π + arcsin f_d], where it changes sign, so the root is bracketed there.

    Parameters
    ----------
    f_s : float
        Normalized static friction force, in (0, 1).
    gamma : float
        μd / μs, in (0, 1].

    Returns
    -------
    float
        τ2 = ω0 t2; the block re-sticks there when |sin τ2| ≤ f_s (static arrest), i.e. in stick-slip, τ2 ≤ τ1 + π.
    """
    f_s = _check_friction(f_s)
    f_d = f_s * _check_gamma(gamma)
    tau1 = math.asin(f_s)
    cos1 = math.cos(tau1)

    def relative_velocity(tau: float) -> float:
        return cos1 - f_d * (tau - tau1) - math.cos(tau)

    low = math.pi - math.asin(f_d)
    return brentq(relative_velocity, low, 2.0 * math.pi + math.asin(f_d), xtol=_XTOL, rtol=8.9e-16)


def energy_from_instants(f_d: float, tau1: float, tau2: float) -> float:
    """Normalized energy per cycle from the slip interval, Eq. (20) (with f_r → f_d for Appendix A).

    e_d = 2 f_d (τ2 − τ1) [(sin τ1 − sin τ2)/(τ2 − τ1) + cos τ1 − f_d (τ2 − τ1)/2].
    """
    span = tau2 - tau1
    return 2.0 * f_d * (math.sin(tau1) - math.sin(tau2) + span * math.cos(tau1) - 0.5 * f_d * span * span)


def stick_slip_energy(f_s: float, gamma: float = 1.0) -> float:
    """e_d of the stick-slip solution, Eqs. (2), (4), (20) (Appendix A: (A.2), (A.3) with f_d = γ f_s).

    Valid (the solution exists under static arrest) for f_s ≥ f_s2, Eq. (A.8) (= Eq. (8) when γ = 1).
    """
    tau2 = arrest_instant(f_s, gamma)
    return energy_from_instants(gamma * f_s, math.asin(f_s), tau2)


def sliding_crossing_instant(f_d: float) -> float:
    """Instant of the friction reversal in continuous sliding, ω0 t1 = arccos(π f_d / 2), Eq. (9).

    Parameters
    ----------
    f_d : float
        Normalized (dynamic) friction force, in (0, 2/π].
    """
    f_d = require_in_range("friction", f_d, 0.0, 2.0 / math.pi, low_inclusive=False)
    return math.acos(0.5 * math.pi * f_d)


def sliding_energy(f_d: float) -> float:
    """e_d in continuous sliding, e_d = 4 f_d sqrt(1 − π² f_d² / 4), Eq. (22) (Appendix A: f_d = γ f_s)."""
    f_d = require_in_range("friction", f_d, 0.0, 2.0 / math.pi, low_inclusive=False)
    return 4.0 * f_d * math.sqrt(max(0.0, 1.0 - 0.25 * math.pi**2 * f_d * f_d))


def sliding_energy_from_angle(tau1: float) -> float:
    """e_d in continuous sliding as a function of the reversal instant, e_d = (4/π) sin 2τ1, Eq. (21)."""
    return MAX_ENERGY * math.sin(2.0 * tau1)


def sliding_threshold(gamma: float = 1.0) -> float:
    """Upper end f_s2 of continuous sliding under static arrest, Eq. (A.8); Eq. (8) when γ = 1.

    f_s2 = 1 / sqrt(1 + π² γ² / 4).
    """
    gamma = _check_gamma(gamma)
    return 1.0 / math.sqrt(1.0 + 0.25 * (math.pi * gamma) ** 2)


def energy_at_sliding_threshold(gamma: float = 1.0) -> float:
    """e_d at f_s = f_s2, Eq. (A.9): 4γ / (1 + π² γ² / 4); both branches of Appendix A agree there."""
    gamma = _check_gamma(gamma)
    return 4.0 * gamma / (1.0 + 0.25 * (math.pi * gamma) ** 2)


def _fs1_residual(f_s: float, gamma: float) -> float:
    """Eq. (A.5) as a residual: γ f (π + asin(γ f) − asin f) − sqrt(1 − f²) − sqrt(1 − γ² f²)."""
    f_d = gamma * f_s
    return (
        f_d * (math.pi + math.asin(f_d) - math.asin(f_s))
        - math.sqrt(max(0.0, 1.0 - f_s * f_s))
        - math.sqrt(1.0 - f_d * f_d)
    )


def stick_slip_threshold(gamma: float = 1.0) -> float | None:
    """Lower end f_s1 of unambiguous stick-slip, Eq. (A.5); None when no stick-slip region exists (γ ≤ γ_min).

    Above f_s1 the stick-slip solution re-sticks with |sin τ2| ≤ f_d, so it exists under either arrest law. For
    γ = 1 it equals Eq. (8).
    """
    gamma = _check_gamma(gamma)
    if gamma == 1.0:
        return FRICTION_THRESHOLD
    if _fs1_residual(1.0, gamma) <= 0.0:  # (A.6): at f_s = 1 the residual changes sign at γ = γ_min
        return None
    # The residual is negative at f → 0 (−2) and positive at f = 1 here: one bracketed root.
    return brentq(_fs1_residual, 1e-12, 1.0, args=(gamma,), xtol=1e-15, rtol=8.9e-16)


def gamma_min_stick_slip() -> float:
    """γ_min of Eq. (A.6): (π/2 + θ) tan θ = 1, γ = sin θ (≈ 0.4421); below it no stick-slip region exists."""
    theta = brentq(lambda t: (0.5 * math.pi + t) * math.tan(t) - 1.0, 1e-9, 0.5 * math.pi - 1e-9, xtol=1e-15)
    return math.sin(theta)


def alpha_sliding(f_d: float) -> float:
    """Diagonal term α of the saltation matrix (16) in continuous sliding on a moving base, from (B.11) with r = 0.

    α = 1 − 2 / (1 + sin τp / f_d) with τp from Eq. (9); the Floquet multipliers are 1 and α², Eq. (17).
    """
    sin_p = math.sin(sliding_crossing_instant(f_d))
    return 1.0 - 2.0 / (1.0 + sin_p / f_d)


def energy(f_s: float, gamma: float = 1.0) -> float:
    """e_d of the steady state reached from rest under static arrest, r = 0.

    Continuous sliding (Eq. 22 with f_d = γ f_s) for f_s < f_s2, stick-slip (Eq. 20) for f_s2 ≤ f_s < 1, and 0
    (stuck) for f_s ≥ 1.
    """
    f_s = require_in_range("friction", f_s, 0.0, math.inf, low_inclusive=False)
    gamma = _check_gamma(gamma)
    if f_s >= 1.0:
        return 0.0
    if f_s < sliding_threshold(gamma):
        return sliding_energy(gamma * f_s)
    return stick_slip_energy(f_s, gamma)
