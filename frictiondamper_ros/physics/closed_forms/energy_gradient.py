"""Sensitivities of the spring-mass-damper's e_d to f_s and r, at fixed γ and ζ (first-order uncertainty propagation).

Continuous sliding (:mod:`.sliding`, Eq. 34) analytically in f_s and through B(r), q(r) of Eq. (B.12) by central
differences in r; stick-slip (:mod:`.stick_slip`, Eqs. 27–30, 33) by the implicit function theorem on its residuals.
"""

from __future__ import annotations

import math

from frictiondamper_ros.physics.closed_forms.sliding import _half_cycle_constants, propagator
from frictiondamper_ros.physics.closed_forms.stick_slip import _solve3, _stick_slip_residual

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
    f_s: float, gamma: float, r: float, zeta: float, tau1: float, tau2: float, x1: float, *, ratio: bool = True
) -> tuple[float, float]:
    """(∂e_d/∂f_s, ∂e_d/∂r) of the stick-slip solution (τ1, τ2, x1) of Eqs. (27)–(30), (33).

    Implicit function theorem on the residuals R(u; f_s, r) = 0 of :func:`_stick_slip_residual`, u = (τ1, τ2, x1),
    with e_d = 2 f_d (R3 + 2 sin τ1 − 2 x1) (Eq. 33 with x2 eliminated through the symmetry residual R3 of Eq. 29):
    de_d/dp = ∂e_d/∂p − λ · ∂R/∂p with Jᵀ λ = ∂e_d/∂u. J (analytic) and ∂R/∂f_s are exact; ∂R/∂r is a central
    difference of R at the fixed root (relative step 1e-5, ~1e-10 relative error). The caller passes a validated
    root (:func:`stick_slip_solution`). ``ratio=False`` returns NaN for ∂e_d/∂r without computing it, for callers
    that need ∂e_d/∂f_s alone (the r ≥ 1 optimum's root of it): the two residuals at r ± step need the slip
    constants of two new ratios, built afresh (~0.1 ms) the first time at each r.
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
    if not ratio:
        return grad_fs, math.nan
    step = _RATIO_STEP * r
    hi, _ = _stick_slip_residual(u, f_s, f_d, r + step, zeta)
    lo, _ = _stick_slip_residual(u, f_s, f_d, r - step, zeta)
    dr_dr = [(a - b) / (2.0 * step) for a, b in zip(hi, lo, strict=True)]
    grad_r = 2.0 * f_d * dr_dr[2] - (lam[0] * dr_dr[0] + lam[1] * dr_dr[1] + lam[2] * dr_dr[2])
    return grad_fs, grad_r
