"""Spring-mass-damper on a moving base, stick-slip: Eqs. (26)–(30) of López et al. (2004), solved by Newton.

The boundary conditions (27)–(30) of the symmetric orbit with two lock-ups per cycle are solved by Newton's method on
the closed-form slip solution (26), seeded from the two ends of the stick-slip range or the r = 0 solution of
:mod:`.moving_base`, with continuation in f_s from the onset of continuous sliding (:mod:`.sliding`) as fallback;
:func:`stick_slip_threshold` is f_s1 of Eq. (A.5) generalized to r > 0. Symbols as in :mod:`.sliding`.

References
----------
I. López, J. M. Busturia, H. Nijmeijer, "Energy dissipation of a friction damper", J. Sound Vib. 278 (2004) 539–561.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from scipy.optimize import brentq

from frictiondamper_ros.physics.closed_forms import moving_base
from frictiondamper_ros.physics.closed_forms.sliding import (  # package-private helpers shared by the closed forms
    PAPER_MAX_RATIO,
    ClosedFormError,
    _check_gamma,
    _check_half_cycle,
    _check_paper_ratio,
    _check_ratio,
    _check_zeta,
    _half_cycle_constants,
    _half_cycle_terms,
    _half_cycles_hold,
    _static_sliding_limit,
    friction_threshold,
    full_stick_threshold,
    propagator,
    sliding_threshold,
)
from frictiondamper_ros.physics.parameters import require_in_range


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
    u: tuple[float, float, float], f_s: float, f_d: float, r: float, zeta: float, *, half_cycle: bool = True
) -> tuple[float, float]:
    """Validity of a Newton root: slip without an earlier zero of the relative velocity, stick held on [τ2, τ1 + π].

    Returns (x2, |F_req(τ2)|); raises ClosedFormError if the root is not the physical stick-slip solution.
    ``half_cycle=False`` leaves the slip's 63-point test to the caller (:func:`_half_cycles_hold` for many roots).
    """
    tau1, tau2, x1 = u
    span = tau2 - tau1
    tol = 1e-9
    if not (0.0 < span <= math.pi + tol):
        raise ClosedFormError("stick-slip root has a slip phase outside (0, π]")
    # Relative velocity cos τ − x' must stay negative inside the slip (block faster than the base).
    if half_cycle:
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
    return StickSlipSolution(f_s, gamma, tau1, tau2, x1, x2, _energy_per_cycle(f_d, tau1, tau2, x1, x2), arrest)


def _energy_per_cycle(f_d: float, tau1: float, tau2: float, x1: float, x2: float) -> float:
    """Normalized energy per cycle of a symmetric stick-slip orbit, e_d = 2 f_d [x2 − x1 − (sin τ2 − sin τ1)]
    (Eq. 33)."""
    return 2.0 * f_d * (x2 - x1 - (math.sin(tau2) - math.sin(tau1)))


def continued_stick_slip_energies(
    frictions: list[float], gamma: float, r: float, zeta: float, seed: tuple[float, float, float], below: float
) -> list[float] | None:
    """e_d of the stick-slip solutions along ``frictions`` (0 < r < 1), each Newton solve seeded with the previous
    root (the first with ``seed``), up to the first e_d that is not ``below`` (included): what
    :func:`stick_slip_solution` gives from those seeds, with the 63-point test of every slip in one batch
    (:func:`_half_cycles_hold`, the same verdicts but within rounding of zero) instead of one per root, and
    without its per-call validation (~31 µs a point instead of ~46). None where any solve or test fails: there
    :func:`stick_slip_solution` tries its other seeds, so the caller solves point by point instead."""
    if not 0.0 < r < PAPER_MAX_RATIO:
        return None
    energies, terms = [], []
    u = seed
    for f_s in frictions:
        f_d = gamma * f_s
        try:
            u = _newton(u, f_s, f_d, r, zeta)
            x2, _ = _check_stick_slip(u, f_s, f_d, r, zeta, half_cycle=False)
        except ClosedFormError:
            return None
        tau1, tau2, x1 = u
        terms.append(_half_cycle_terms(f_d, r, zeta, tau1, x1, tau2 - tau1))
        energies.append(_energy_per_cycle(f_d, tau1, tau2, x1, x2))
        if not energies[-1] < below:
            break
    return energies if _half_cycles_hold(terms) else None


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
