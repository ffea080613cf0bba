"""Least-squares refinement: the real-tone fit a·cos(ωm) + b·sin(ωm) + d, by Newton's method on the frequency.

The model is the maximum-likelihood estimator in white Gaussian noise. With the time index centred
(m = n − (N − 1)/2) the cosine and sine columns are orthogonal, so the linear parameters are eliminated in closed
form (variable projection) and the fit maximises the concentrated objective

    J(ω) = C(ω)²/P(ω) + S(ω)²/Q(ω)

with C, S the correlations of the mean-removed window with cos(ωm), sin(ωm) (from ``moments``) and P, Q their
exact mean-removed energies, P = N/2 + D(2ω)/2 − D(ω)²/N and Q = N/2 − D(2ω)/2, from the Dirichlet kernel
D(θ) = Σ cos(θm) = sin(Nθ/2)/sin(θ/2). Because the model is the real tone itself (its negative-frequency image
included exactly), there is no image bias at any SNR, unlike complex-exponential interpolators.

Other tones held fixed are subtracted from C, S and their derivatives in closed form (their correlations with
the columns are again Dirichlet kernels, D(ω ∓ w)); ``sweep`` refits each tone with the others held (block
coordinate descent) and ``joint_amplitudes`` solves all the linear coefficients together.

References
----------
G. H. Golub and V. Pereyra, "The differentiation of pseudo-inverses and nonlinear least squares problems whose
variables separate", SIAM J. Numer. Anal. 10 (1973) 413–432. S. M. Kay, Fundamentals of Statistical Signal
Processing, Vol. I: Estimation Theory, Prentice Hall 1993, §7.10 (the ML frequency estimator of a real sinusoid).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from frictiondamper_ros.signals.tone.moments import REACH, MomentBasis, MomentBuffers, Moments

#: Most Newton steps per fit.
NEWTON_STEPS = 8
#: Newton's stopping step [bins]; a step below ten times this is followed by one chord step, then done.
NEWTON_TOLERANCE = 1e-3
#: Most block-coordinate sweeps.
SWEEPS = 4


@dataclass(slots=True)
class ToneFit:
    """A tone being fitted (mutable working state, not a result).

    Attributes
    ----------
    omega : float
        Frequency [rad/sample]; ``seed`` is where the fit started and ``lo`` … ``hi`` its bounds.
    a, b : float
        Coefficients of cos(ωm) and sin(ωm) [measured quantity]; 0 before the first fit.
    moments : Moments
        The window's moments near ``omega``.
    wandered : bool
        True when the fit ended more than 1.5 bins from its seed (a blend of two modes, not one tone).
    energy : float
        Fitted energy a·C + b·S [measured quantity² · samples].
    parent : ToneFit or None
        For a harmonic, the mode it belongs to.
    """

    omega: float
    a: float
    b: float
    moments: Moments
    seed: float
    lo: float
    hi: float
    wandered: bool = False
    energy: float = 0.0
    parent: ToneFit | None = None

    @classmethod
    def at_seed(cls, basis: MomentBasis, buffers: MomentBuffers, seed: float, lo: float, hi: float,
                parent: ToneFit | None = None) -> ToneFit:
        """An unfitted tone at ``seed`` [rad/sample], with the window's moments there."""
        return cls(seed, 0.0, 0.0, Moments(basis, buffers, seed), seed, lo, hi, False, 0.0, parent)


class NewtonConstants(NamedTuple):
    """Per-length constants of the Newton search (ω in rad/sample)."""

    n: int
    half_n: float  #: N/2
    two_over_n: float  #: 2/N
    curvature: float  #: 1 − N², in D''
    tolerance: float  #: ``NEWTON_TOLERANCE`` bins
    limit: float  #: largest step, ¼ bin
    bin_step: float  #: one bin, 2π/N

    @classmethod
    def for_length(cls, n: int) -> NewtonConstants:
        """The constants for windows of ``n`` samples."""
        bin_step = 2.0 * math.pi / n
        return cls(n, 0.5 * n, 2.0 / n, 1.0 - n * n, NEWTON_TOLERANCE * bin_step, 0.25 * bin_step, bin_step)


class _HeldTone(NamedTuple):
    """A tone held fixed: coefficients, mean over the window, and sines and cosines of its w/2 and Nw/2."""

    a: float
    b: float
    mean: float
    sin_half: float
    cos_half: float
    sin_half_n: float
    cos_half_n: float


def _dirichlet_from_half_angles(sh: float, ch: float, sn: float, cn: float, n: int,
                                curvature: float) -> tuple[float, float, float]:
    """D(θ), D'(θ), D''(θ) from sin θ/2, cos θ/2, sin Nθ/2, cos Nθ/2 (θ not a multiple of 2π)."""
    v = n * cn * sh - sn * ch
    return sn / sh, v / (2.0 * sh * sh), sn * curvature / (4.0 * sh) - v * ch / (2.0 * sh * sh * sh)


def dirichlet(theta: float, n: int) -> tuple[float, float, float]:
    """The Dirichlet kernel over N centred indices and its first two derivatives.

    Parameters
    ----------
    theta : float
        Angle θ [rad/sample], not a multiple of 2π.
    n : int
        Window length N [samples].

    Returns
    -------
    tuple of float
        D(θ) = Σ_m cos(θm) = sin(Nθ/2)/sin(θ/2), D'(θ) [per rad] and D''(θ) [per rad²].
    """
    half, half_n = 0.5 * theta, 0.5 * n * theta
    return _dirichlet_from_half_angles(math.sin(half), math.cos(half), math.sin(half_n), math.cos(half_n), n,
                                       1.0 - n * n)


def _held_tones(others: Sequence[ToneFit], k: NewtonConstants) -> list[_HeldTone]:
    """The fitted ones among ``others`` (a tone not yet fitted has nothing to subtract)."""
    held = []
    for o in others:
        if o.a == 0.0 and o.b == 0.0:
            continue
        shw, snw = math.sin(0.5 * o.omega), math.sin(k.half_n * o.omega)
        held.append(_HeldTone(o.a, o.b, o.a * (snw / shw) / k.n, shw, math.cos(0.5 * o.omega), snw,
                              math.cos(k.half_n * o.omega)))
    return held


def _without_held_tones(correlations: tuple[float, ...], half: tuple[float, float, float, float],
                        d_omega: tuple[float, float, float], held: list[_HeldTone],
                        k: NewtonConstants) -> tuple[float, float, float, float, float, float]:
    """(C, C', C'', S, S', S'') of the window minus the held tones, from the window's own
    (C, S, S', −C', −C'', −S'') at ω, the half-angle sines and cosines of ω and D(ω) with derivatives."""
    c0, s0, c1, s1, c2, s2 = correlations
    sh0, ch0, sn0, cn0 = half
    dw, dw1, dw2 = d_omega
    n, curvature = k.n, k.curvature
    for a, b, mu, shw, chw, snw, cnw in held:
        # D(ω ∓ w) with derivatives, the half-angle sines and cosines by angle addition.
        dm, dm1, dm2 = _dirichlet_from_half_angles(sh0 * chw - ch0 * shw, ch0 * chw + sh0 * shw,
                                                   sn0 * cnw - cn0 * snw, cn0 * cnw + sn0 * snw, n, curvature)
        dp, dp1, dp2 = _dirichlet_from_half_angles(sh0 * chw + ch0 * shw, ch0 * chw - sh0 * shw,
                                                   sn0 * cnw + cn0 * snw, cn0 * cnw - sn0 * snw, n, curvature)
        c0 -= 0.5 * a * (dm + dp) - mu * dw
        c1 -= 0.5 * b * (dm1 - dp1)
        c2 -= -0.5 * a * (dm2 + dp2) + mu * dw2
        s0 -= 0.5 * b * (dm - dp)
        s1 -= -0.5 * a * (dp1 + dm1) + mu * dw1
        s2 -= 0.5 * b * (dp2 - dm2)
    return c0, -s1, -c2, s0, c1, -s2


def _fit_terms(moments: Moments, omega: float, held: list[_HeldTone],
               k: NewtonConstants) -> tuple[float, float, float, float, float, float, float, float, float, float,
                                            float, float]:
    """(C, C', C'', S, S', S'', P, P', P'', Q, Q', Q'') at ``omega``: the correlations of the window, minus the held
    tones, with cos(ωm) and sin(ωm), the mean-removed energies of those columns [samples], and their derivatives."""
    n, half_n = k.n, k.half_n
    half = sh0, ch0, sn0, cn0 = math.sin(0.5 * omega), math.cos(0.5 * omega), math.sin(half_n * omega), math.cos(
        half_n * omega)
    d_omega = dw, dw1, dw2 = _dirichlet_from_half_angles(sh0, ch0, sn0, cn0, n, k.curvature)
    d2w, d2w1, d2w2 = _dirichlet_from_half_angles(2.0 * sh0 * ch0, ch0 * ch0 - sh0 * sh0, 2.0 * sn0 * cn0,
                                                  cn0 * cn0 - sn0 * sn0, n, k.curvature)  # D(2ω)
    if held:
        c, cd, cdd, s, sd, sdd = _without_held_tones(moments.correlation_derivatives(omega), half, d_omega, held, k)
    else:  # (C, S, S', −C', −C'', −S'') as they come
        c, s, sd, cd, cdd, sdd = moments.correlation_derivatives(omega)
        cd, cdd, sdd = -cd, -cdd, -sdd
    two_over_n = k.two_over_n
    return (c, cd, cdd, s, sd, sdd, half_n + 0.5 * d2w - dw * dw / n, d2w1 - two_over_n * dw * dw1,
            2.0 * d2w2 - two_over_n * (dw1 * dw1 + dw * dw2), half_n - 0.5 * d2w, -d2w1, -2.0 * d2w2)


def refine_frequency(basis: MomentBasis, buffers: MomentBuffers, fit: ToneFit, others: Sequence[ToneFit],
                     k: NewtonConstants) -> None:
    """Maximise J(ω) = C²/P + S²/Q of ``fit`` with ``others`` held fixed, by Newton's method from ``fit.omega``.

    It stops once a step is below ``NEWTON_TOLERANCE`` bin (the quadratic convergence leaves ~10⁻⁶ bin) and carries
    C, S to the last step by their Taylor series. After a step below ten times that (most single-tone windows below
    ~30 dB SNR), one chord step ends it (J' anew over the J'' of that step, C and S carried to first order): it
    leaves ~κ²·step³ with κ = J'''/2J'' below 1 per bin, ~10⁻⁶ bin again. Steps are at most ¼ bin (0.1 bin uphill
    where J'' ≥ 0) and stay within ``fit.lo … fit.hi``.

    Sets ``fit.omega`` [rad/sample], ``a``, ``b``, ``energy``, ``wandered`` (and ``moments`` when re-expanded).
    """
    held = _held_tones(others, k) if others else []
    omega, moments, lo, hi, limit = fit.omega, fit.moments, fit.lo, fit.hi, k.limit
    chord_curvature = 0.0  # the J'' of a small last step, for the chord step (0: none yet)
    for _ in range(NEWTON_STEPS):
        c, cd, cdd, s, sd, sdd, p, pd, pdd, q, qd, qdd = _fit_terms(moments, omega, held, k)
        cp, sq = c / p, s / q
        j1 = cp * (2.0 * cd - cp * pd) + sq * (2.0 * sd - sq * qd)  # J'
        if chord_curvature:
            step = -j1 / chord_curvature
            cdd = sdd = 0.0
        else:
            j2 = ((2.0 * (cd * cd + c * cdd) - cp * (4.0 * cd * pd + c * pdd) + 2.0 * cp * cp * pd * pd) / p
                  + (2.0 * (sd * sd + s * sdd) - sq * (4.0 * sd * qd + s * qdd) + 2.0 * sq * sq * qd * qd) / q)
            step = -j1 / j2 if j2 < 0.0 else math.copysign(0.4 * limit, j1)
        if step > limit:  # at most ¼ bin (comparisons: min/max cost a call each)
            step = limit
        elif step < -limit:
            step = -limit
        inside = lo <= omega + step <= hi
        if chord_curvature or not inside or abs(step) < k.tolerance:
            if not inside:
                step = min(max(omega + step, lo), hi) - omega
            c += step * (cd + 0.5 * step * cdd)
            s += step * (sd + 0.5 * step * sdd)
            p += step * pd
            q += step * qd
            omega += step
            break
        if j2 < 0.0 and not others and abs(step) < 10.0 * k.tolerance:
            chord_curvature = j2
        omega += step
        if abs(omega - moments.omega) * k.half_n > REACH:
            moments = fit.moments = Moments(basis, buffers, omega)
    fit.omega = omega
    fit.wandered = abs(omega - fit.seed) > 6.0 * limit  # 1.5 bins
    fit.a = c / p
    fit.b = s / q
    fit.energy = fit.a * c + fit.b * s


def sweep(basis: MomentBasis, buffers: MomentBuffers, fits: list[ToneFit], k: NewtonConstants,
          sweeps: int = SWEEPS) -> None:
    """Block coordinate descent: refit each tone with the others held until the frequencies settle (10⁻⁴ bin)."""
    for _ in range(sweeps):
        change = 0.0
        for i, fit in enumerate(fits):
            before = fit.omega
            refine_frequency(basis, buffers, fit, fits[:i] + fits[i + 1 :], k)
            change = max(change, abs(fit.omega - before))
        if change < 1e-4 * k.bin_step:
            break


def solve_small(matrix: list[list[float]], rhs: list[float]) -> list[float]:
    """x with matrix·x = rhs for a few unknowns, by Gaussian elimination with partial pivoting in Python floats.

    ``numpy.linalg.solve`` costs ~10 µs a call at these sizes. Modifies its arguments; raises
    ``numpy.linalg.LinAlgError`` for a singular matrix.
    """
    k = len(rhs)
    if k == 2:  # Cramer's rule
        (a, b), (c, d) = matrix
        determinant = a * d - b * c
        if determinant == 0.0:
            raise np.linalg.LinAlgError("Singular matrix")
        return [(rhs[0] * d - b * rhs[1]) / determinant, (a * rhs[1] - c * rhs[0]) / determinant]
    for col in range(k):
        pivot = max(range(col, k), key=lambda row: abs(matrix[row][col]))
        if matrix[pivot][col] == 0.0:
            raise np.linalg.LinAlgError("Singular matrix")
        if pivot != col:
            matrix[col], matrix[pivot] = matrix[pivot], matrix[col]
            rhs[col], rhs[pivot] = rhs[pivot], rhs[col]
        head, value = matrix[col], rhs[col]
        for row in range(col + 1, k):
            factor = matrix[row][col] / head[col]
            if factor:
                line = matrix[row]
                for c in range(col, k):
                    line[c] -= factor * head[c]
                rhs[row] -= factor * value
    x = [0.0] * k
    for row in range(k - 1, -1, -1):
        line = matrix[row]
        x[row] = (rhs[row] - sum(line[c] * x[c] for c in range(row + 1, k))) / line[row]
    return x


def joint_amplitudes(fits: list[ToneFit], n: int) -> None:
    """Solve the linear coefficients of all tones jointly at their frequencies (sets ``a``, ``b``, ``energy``).

    The Gram matrices of the mean-removed cosine and sine columns are ½[D(ω_i − ω_j) ± D(ω_i + ω_j)] (minus the
    means' product for the cosines); a single tone's Newton result is already the least-squares solution.
    """
    k = len(fits)
    if k == 1:
        return
    gram_c = [[0.0] * k for _ in range(k)]
    gram_s = [[0.0] * k for _ in range(k)]
    yc = [0.0] * k
    ys = [0.0] * k
    half_n = 0.5 * n
    means = [math.sin(half_n * fit.omega) / math.sin(0.5 * fit.omega) for fit in fits]  # D(ω_i) = N × mean/a
    for i, fi in enumerate(fits):
        yc[i], ys[i] = fi.moments.correlations(fi.omega)
        for j in range(i, k):
            fj = fits[j]
            theta = fi.omega - fj.omega
            dm = math.sin(half_n * theta) / math.sin(0.5 * theta) if i != j else float(n)
            theta = fi.omega + fj.omega
            dp = math.sin(half_n * theta) / math.sin(0.5 * theta)
            gram_c[i][j] = gram_c[j][i] = 0.5 * (dm + dp) - means[i] * means[j] / n
            gram_s[i][j] = gram_s[j][i] = 0.5 * (dm - dp)
    a = solve_small(gram_c, yc.copy())
    b = solve_small(gram_s, ys.copy())
    for i, fit in enumerate(fits):
        fit.a, fit.b = a[i], b[i]
        fit.energy = fit.a * yc[i] + fit.b * ys[i]
