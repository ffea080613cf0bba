"""The one kernel of the friction-damper physics: phase solutions, saltation, monodromy and multipliers.

Every other physics module (closed forms, exact simulator, periodic orbits, Floquet analysis, model) takes these
formulas from here, so an erratum of the paper is fixed in one function.

Non-dimensional model (errata box of the paper; τ = ω0 t, x = x2 / X0, base displacement sin τ, v = dx/dτ,
relative velocity u = cos τ − v, friction direction s = sign u, f_d = γ f_s):

- slip:  x'' + 2ζ r x' + r² x = s f_d (Eq. A.1; Eq. 1 of the errata with γ = 1);
- stick: x' = cos τ, x'' = −sin τ, held by the friction force F_req = −sin τ + 2ζr cos τ + r² x (Eq. 2).

Matrices are plain row-major 4-tuples (m00, m01, m10, m11): for 2×2 products plain floats are ~10× faster than
numpy. :mod:`.floquet` wraps them as arrays.

References
----------
I. López, J. M. Busturia, H. Nijmeijer, "Energy dissipation of a friction damper", J. Sound Vib. 278 (2004)
539–561: Eqs. (1)–(2), (10)–(17), (26), Appendix A (A.1) and Appendix B (B.1)–(B.11).
"""

from __future__ import annotations

import cmath
import functools
import itertools
import math
from collections.abc import Sequence
from typing import Literal, NamedTuple

import numpy as np

__all__ = [
    "IDENTITY",
    "Matrix2",
    "Segment",
    "SlipConstants",
    "breakaway_saltation",
    "event_saltation",
    "is_stable",
    "lockup_saltation",
    "matmul",
    "monodromy",
    "multipliers",
    "required_friction",
    "reversal_saltation",
    "saltation",
    "sliding_orbit_monodromy",
    "slip_basis",
    "slip_basis_array",
    "slip_constants",
    "slip_field",
    "slip_state",
    "slip_transition",
    "stick_field",
    "stick_slip_orbit_monodromy",
    "stick_state",
    "stick_transition",
    "transition",
]

Matrix2 = tuple[float, float, float, float]
IDENTITY: Matrix2 = (1.0, 0.0, 0.0, 1.0)

#: Below this value of r·t the slip basis is evaluated from its Taylor series: the closed form of G1 = (1 − P)/r²
#: cancels there (at r·t = 0.1 it loses ~2 digits), and r → 0 (the free mass x'' = ±f_d) needs no division by r.
SERIES_LIMIT = 0.1
#: Terms of that series: the next term is below (r·t)^17 / 17! < 1e-31 relative at the limit.
_SERIES_TERMS = 16
#: 0!, 1!, …, (_SERIES_TERMS + 1)!: the denominators of the series (exact floats).
_FACTORIALS = tuple(float(math.factorial(i)) for i in range(_SERIES_TERMS + 2))


# ------------------------------------------------------------------------------------------------------------------
# Phase solutions


class SlipConstants(NamedTuple):
    """Constants of the slip equation (Eq. A.1) for a frequency ratio r and damping ratio ζ (Eq. 1 of the errata).

    ``k`` = r², ``c`` = 2ζr, ``a`` = ζr, ``omega_d`` = r√(1 − ζ²) (damped natural frequency / ω0),
    ``rho`` = ζ / √(1 − ζ²); ``g_series``, ``gp_series``, ``G1_series``: Taylor polynomials (highest power first)
    of the basis functions g, g' and G1 of :func:`slip_basis`; ``stick_force_amplitude`` R and
    ``stick_force_phase`` φ of F_req in stick, (r² − 1) sin τ + 2ζr cos τ = R sin(τ + φ) (Eq. 2).
    """

    r: float
    zeta: float
    k: float
    c: float
    a: float
    omega_d: float
    rho: float
    g_series: tuple[float, ...]
    gp_series: tuple[float, ...]
    G1_series: tuple[float, ...]
    stick_force_amplitude: float
    stick_force_phase: float


@functools.lru_cache(maxsize=512)
def slip_constants(r: float, zeta: float) -> SlipConstants:
    """:class:`SlipConstants` of (r, ζ), 0 ≤ ζ < 1 (cached: a damper evaluation asks for them many times)."""
    k, c = r * r, 2.0 * zeta * r
    # Taylor coefficients of the impulse response g (g'' + c g' + k g = 0, g(0) = 0, g'(0) = 1), d_n = g^(n)(0).
    d = [0.0, 1.0]
    for _ in range(_SERIES_TERMS + 1):
        d.append(-c * d[-1] - k * d[-2])
    fact = _FACTORIALS
    g_series = _without_leading_zeros([d[i] / fact[i] for i in range(_SERIES_TERMS, -1, -1)])
    gp_series = _without_leading_zeros([d[i + 1] / fact[i] for i in range(_SERIES_TERMS, -1, -1)])
    # ∫₀ᵗ g, with its t⁰ term
    G1_series = _without_leading_zeros([*(d[i - 1] / fact[i] for i in range(_SERIES_TERMS + 1, 0, -1)), 0.0])
    root = math.sqrt(1.0 - zeta * zeta)
    return SlipConstants(
        r, zeta, k, c, zeta * r, r * root, zeta / root, g_series, gp_series, G1_series,
        math.hypot(k - 1.0, c), math.atan2(c, k - 1.0),
    )


def _without_leading_zeros(poly: list[float]) -> tuple[float, ...]:
    """``poly`` (highest power first) without its exactly-zero highest terms: the same Horner value, fewer steps
    (at r = 0 every term above t² vanishes, so g = t, g' = 1, G1 = t²/2 take one to three steps instead of 17)."""
    for first, coefficient in enumerate(poly):
        if coefficient != 0.0:
            return tuple(poly[first:])
    return tuple(poly[-1:])


def _series(poly: Sequence[float], t):
    """Horner evaluation of ``poly`` (highest power first) at t (a float or an array)."""
    acc = 0.0
    for coefficient in poly:
        acc = acc * t + coefficient
    return acc


def _basis_from_series(sc: SlipConstants, t):
    g = _series(sc.g_series, t)
    gp = _series(sc.gp_series, t)
    return gp + sc.c * g, g, gp, _series(sc.G1_series, t)


def oscillator_basis(a: float, omega_d: float, rho: float, k: float, t, exp=math.exp, sin=math.sin, cos=math.cos):
    """Closed form of the basis (P, g, g', G1) of x'' + 2a x' + k x = F at t (a float or, with numpy's functions, an
    array): the one home of the damped-oscillator propagator, for the paper's slip phase (:func:`slip_basis`,
    a = ζr, k = r²) and for the coupled model's phases (dimensional, with a < 0 for a self-excited wheel).

    ``omega_d`` = √(k − a²) > 0 (an oscillating phase), ``rho`` = a / ω_d. g = e^{−at} sin(ω_d t) / ω_d,
    g' = e^{−at} (cos ω_d t − ρ sin ω_d t), P = g' + 2a g and G1 = (1 − P)/k, which cancels for ω_d t ≪ 1.
    """
    e = exp(-a * t)
    sn = e * sin(omega_d * t)
    cs = e * cos(omega_d * t)
    p = cs + rho * sn
    return p, sn / omega_d, cs - rho * sn, (1.0 - p) / k


def slip_basis(sc: SlipConstants, t: float) -> tuple[float, float, float, float]:
    """Slip-phase basis (P, g, g', G1) at elapsed time t ≥ 0: the propagator of Eq. (26) and Eq. (B.2).

    g is the impulse response (g'' + 2ζr g' + r² g = 0, g(0) = 0, g'(0) = 1), P = g' + 2ζr g, G1 = ∫₀ᵗ g = (1 − P)/r²:
    the transition matrix of slip is Φ(t) = e^{At} = [[P, g], [−r² g, g']] with A = [[0, 1], [−r², −2ζr]]
    (Eq. B.1 as corrected in the errata), and the response to a constant force F is F (G1, g)
    (:func:`slip_state`). Taylor series below r·t = :data:`SERIES_LIMIT`.
    """
    if sc.r * t < SERIES_LIMIT:
        return _basis_from_series(sc, t)
    return oscillator_basis(sc.a, sc.omega_d, sc.rho, sc.k, t)


#: Up to this many series points of :func:`slip_basis_array` are evaluated one by one: the series' ~50 Horner steps
#: cost ~1 µs each as numpy calls, whatever the array's size (the simulator's first scan chunk has one such point,
#: t = 0, for r ≥ 1), against ~2 µs per point as floats. The same IEEE products and sums either way: the same bits.
#: Those few are overwritten in the closed form's arrays, computed at every point (finite there: r > 0, ω_d > 0),
#: instead of masking both: ~10 µs instead of ~27 for a scan chunk of 17 points, each closed-form value the same.
_SCALAR_SERIES_POINTS = 8


def slip_basis_array(sc: SlipConstants, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`slip_basis` (Eqs. 26, B.2) on an array of elapsed times, with the same series cut-off."""
    t = np.asarray(t, dtype=float)
    small = sc.r * t < SERIES_LIMIT
    count = int(np.count_nonzero(small))
    if count == t.size:
        return tuple(np.broadcast_to(b, t.shape).copy() for b in _basis_from_series(sc, t))
    if count == 0:
        return oscillator_basis(sc.a, sc.omega_d, sc.rho, sc.k, t, np.exp, np.sin, np.cos)
    if count <= _SCALAR_SERIES_POINTS:
        basis = oscillator_basis(sc.a, sc.omega_d, sc.rho, sc.k, t, np.exp, np.sin, np.cos)
        for index in zip(*np.nonzero(small), strict=True):
            for array, value in zip(basis, _basis_from_series(sc, float(t[index])), strict=True):
                array[index] = value
        return basis
    out = np.empty((4, *t.shape))
    out[:, ~small] = oscillator_basis(sc.a, sc.omega_d, sc.rho, sc.k, t[~small], np.exp, np.sin, np.cos)
    out[:, small] = _basis_from_series(sc, t[small])
    return out[0], out[1], out[2], out[3]


def slip_state(sc: SlipConstants, t: float, x0: float, v0: float, force: float) -> tuple[float, float]:
    """State (x, v) after slipping for t from (x0, v0) under the constant force ``force`` = s f_d (Eq. 26)."""
    p, g, gp, G1 = slip_basis(sc, t)
    return x0 * p + v0 * g + force * G1, -sc.k * x0 * g + v0 * gp + force * g


def stick_state(tau_start: float, x_start: float, tau, sin=math.sin, cos=math.cos):
    """State (x, v) at τ of a stick phase that began at (τ_start, x_start): the block moves with the base, v = cos τ
    (Eq. 5 in non-dimensional form). Pass ``sin=np.sin, cos=np.cos`` for arrays of τ."""
    return x_start + sin(tau) - sin(tau_start), cos(tau)


def required_friction(sc: SlipConstants, tau: float, x: float) -> float:
    """F_req = −sin τ + 2ζr cos τ + r² x: the friction force that keeps the block stuck at (τ, x) (errata, Eq. 2)."""
    return -math.sin(tau) + sc.c * math.cos(tau) + sc.k * x


def slip_field(sc: SlipConstants, force: float, x: float, v: float) -> tuple[float, float]:
    """Vector field (x', v') of slip under the friction force ``force`` = s f_d (Eq. A.1; Eq. B.5's f₋)."""
    return v, force - sc.k * x - sc.c * v


def stick_field(tau: float, v: float) -> tuple[float, float]:
    """Vector field (x', v') of stick, (v, −sin τ) (Eq. B.5's f₊)."""
    return v, -math.sin(tau)


# ------------------------------------------------------------------------------------------------------------------
# Saltation matrices


def saltation(
    f_minus: tuple[float, float], f_plus: tuple[float, float], n: tuple[float, float], h_t: float
) -> Matrix2:
    """Saltation matrix of Eq. (B.3): S = I + (f₊ − f₋) nᵀ / (nᵀ f₋ + ∂h/∂τ).

    f₋, f₊: vector fields before and after the event; n = ∇_z h and h_t = ∂h/∂τ of the switching boundary
    h(τ, z) = 0. Raises ValueError when the orbit grazes the boundary (zero denominator).
    """
    denominator = n[0] * f_minus[0] + n[1] * f_minus[1] + h_t
    if denominator == 0.0:
        raise ValueError("saltation matrix undefined: the orbit grazes the switching boundary (n·f + dh/dt = 0)")
    d0 = (f_plus[0] - f_minus[0]) / denominator
    d1 = (f_plus[1] - f_minus[1]) / denominator
    return 1.0 + d0 * n[0], d0 * n[1], d1 * n[0], 1.0 + d1 * n[1]


def lockup_saltation(sc: SlipConstants, f_d: float, direction: int, tau: float, x: float, v: float) -> Matrix2:
    """Saltation of a slip (direction s) → stick transition at (τ, x, v), Eqs. (B.4), (B.5): h = v − cos τ.

    Evaluates to S₁ = [[1, 0], [0, 0]] of Eq. (13): the velocity perturbation is lost at the lock-up.
    """
    return saltation(slip_field(sc, direction * f_d, x, v), stick_field(tau, v), (0.0, 1.0), math.sin(tau))


def breakaway_saltation(sc: SlipConstants, f_d: float, direction: int, tau: float, x: float, v: float) -> Matrix2:
    """Saltation of a stick → slip (direction s) break-away at (τ, x, v): h = F_req − s f_s, n = (r², 2ζr),
    ∂h/∂τ = −cos τ (Eq. B.3 on the stick limit of Eq. 2). The identity S₂ of Eq. (13) for γ = 1, not for γ < 1."""
    return saltation(stick_field(tau, v), slip_field(sc, direction * f_d, x, v), (sc.k, sc.c), -math.cos(tau))


def reversal_saltation(sc: SlipConstants, f_d: float, direction: int, tau: float, x: float, v: float) -> Matrix2:
    """Saltation of a friction reversal s → −s in slip at (τ, x, v), Eqs. (B.10), (B.11): S = diag(1, α) (Eq. 16)."""
    return saltation(
        slip_field(sc, direction * f_d, x, v), slip_field(sc, -direction * f_d, x, v), (0.0, 1.0), math.sin(tau)
    )


# ------------------------------------------------------------------------------------------------------------------
# Phases, monodromy, multipliers


class Segment(NamedTuple):
    """One phase of motion between two events (non-dimensional time τ = ω0 t).

    Attributes
    ----------
    kind : {"stick", "slip"}
        Phase kind.
    direction : int
        Sign s of the friction force on the block during slip (+1 when the base moves faster than the block,
        u = cos τ − x' > 0); 0 for stick.
    tau_start, tau_end : float
        Phase limits in τ.
    x_start, v_start : float
        State (x = x2 / X0, v = dx/dτ) at ``tau_start``.
    x_end, v_end : float
        State at ``tau_end``.
    """

    kind: Literal["stick", "slip"]
    direction: int
    tau_start: float
    tau_end: float
    x_start: float
    v_start: float
    x_end: float
    v_end: float

    @property
    def duration(self) -> float:
        """Phase length Δτ = tau_end − tau_start."""
        return self.tau_end - self.tau_start


def slip_transition(sc: SlipConstants, dt: float) -> Matrix2:
    """Transition matrix e^{AΔτ} of a slip phase of length Δτ (Eqs. B.1 as corrected, B.2, B.7)."""
    p, g, gp, _ = slip_basis(sc, dt)
    return p, g, -sc.k * g, gp


def stick_transition(dt: float) -> Matrix2:
    """Transition matrix [[1, Δτ], [0, 1]] of a stick phase of length Δτ (Eq. B.6)."""
    return 1.0, dt, 0.0, 1.0


def transition(sc: SlipConstants, segment: Segment) -> Matrix2:
    """Transition matrix of one phase: :func:`slip_transition` or :func:`stick_transition`."""
    dt = segment.tau_end - segment.tau_start
    if segment.kind == "stick":
        return stick_transition(dt)
    return slip_transition(sc, dt)


def event_saltation(sc: SlipConstants, f_d: float, before: Segment, after: Segment) -> Matrix2:
    """Saltation matrix (Eq. B.3) of the event joining two consecutive segments, its kind read from them."""
    tau, x, v = before.tau_end, before.x_end, before.v_end
    if before.kind == after.kind and before.direction == after.direction:
        return IDENTITY  # no event: one phase cut in two (e.g. at a period boundary)
    if before.kind == "slip" and after.kind == "stick":
        return lockup_saltation(sc, f_d, before.direction, tau, x, v)
    if before.kind == "stick" and after.kind == "slip":
        if after.direction not in (1, -1):
            raise ValueError(f"direction must be +1 or -1 after a break-away, got {after.direction!r}")
        return breakaway_saltation(sc, f_d, after.direction, tau, x, v)
    if before.kind == "slip" and after.kind == "slip" and before.direction == -after.direction != 0:
        return reversal_saltation(sc, f_d, before.direction, tau, x, v)
    raise ValueError(
        f"no event between a {before.kind} and a {after.kind} segment (directions "
        f"{before.direction}, {after.direction})"
    )


def matmul(a: Matrix2, b: Matrix2) -> Matrix2:
    """The product a·b of two 2×2 matrices."""
    return (
        a[0] * b[0] + a[1] * b[2],
        a[0] * b[1] + a[1] * b[3],
        a[2] * b[0] + a[3] * b[2],
        a[2] * b[1] + a[3] * b[3],
    )


def monodromy(sc: SlipConstants, f_d: float, segments: Sequence[Segment]) -> Matrix2:
    """Monodromy matrix Φ_T = Φ_N S_{N−1} Φ_{N−1} ⋯ S_1 Φ_1 of consecutive ``segments`` (Eqs. 11, 12, 15).

    Start the period inside a slip phase (Sec. 2.2) so that the one-period map is differentiable at the section.
    """
    if not segments:
        raise ValueError("segments must not be empty")
    m = transition(sc, segments[0])
    for before, after in itertools.pairwise(segments):
        m = matmul(transition(sc, after), matmul(event_saltation(sc, f_d, before, after), m))
    return m


def sliding_orbit_monodromy(sc: SlipConstants, f_d: float, tau1: float, x1: float) -> Matrix2:
    """:func:`monodromy` of the symmetric continuous-sliding orbit (Eq. 31: reversals at τ1 and τ1 + π, x(τ1) = x1,
    x(τ1 + π) = −x1, v = cos τ there) over one period from the middle of its slip phase with friction −f_d (the
    section of Sec. 2.2), without building its segments.

    By the half-wave symmetry x(τ + π) = −x(τ) (Eq. 5) and the odd symmetry of both vector fields, the reversal at
    τ1 + π has the same saltation matrix (Eq. 16) as the one at τ1, so the period's product is the square of the
    half period's: quarter slip, reversal, quarter slip (the same matrices, ~1e-16 apart from the full product)."""
    quarter = slip_transition(sc, 0.5 * math.pi)
    reversal = reversal_saltation(sc, f_d, -1, tau1 + math.pi, -x1, -math.cos(tau1))
    half = matmul(quarter, matmul(reversal, quarter))
    return matmul(half, half)


def stick_slip_orbit_monodromy(
    sc: SlipConstants, f_d: float, tau1: float, tau2: float, x1: float, x2: float
) -> Matrix2:
    """:func:`monodromy` of the symmetric two-lock-up stick-slip orbit (Eqs. 27–30: slip with friction −f_d on
    [τ1, τ2] from x1 to x2, stick to τ1 + π, then the mirror image, Eq. 5) over one period from the middle of
    [τ1, τ2] (Sec. 2.2), without building its segments.

    As in :func:`sliding_orbit_monodromy`, the mirror image's lock-up and break-away have the same saltation matrices
    (Eqs. 13, B.3) as the first half's, so the product is the square of the half period's: half slip, lock-up,
    stick, break-away, half slip."""
    half_slip = slip_transition(sc, 0.5 * (tau2 - tau1))
    lockup = lockup_saltation(sc, f_d, -1, tau2, x2, math.cos(tau2))
    breakaway = breakaway_saltation(sc, f_d, 1, tau1 + math.pi, -x1, -math.cos(tau1))
    stick = stick_transition(tau1 + math.pi - tau2)
    half = matmul(half_slip, matmul(breakaway, matmul(stick, matmul(lockup, half_slip))))
    return matmul(half, half)


def multipliers(m: Matrix2) -> tuple[complex, complex]:
    """Floquet multipliers (eigenvalues of the monodromy matrix, Sec. 2.2), largest modulus first.

    A real pair is computed without cancellation: the larger root from the trace, the smaller from the determinant.
    """
    trace = m[0] + m[3]
    det = m[0] * m[3] - m[1] * m[2]
    disc = trace * trace - 4.0 * det
    if disc < 0.0:
        root = cmath.sqrt(disc)
        first, second = 0.5 * (trace + root), 0.5 * (trace - root)
    else:
        q = 0.5 * (trace + math.copysign(math.sqrt(disc), trace))
        first, second = (q, det / q) if q != 0.0 else (0.0, 0.0)
        first, second = complex(first), complex(second)
    return (first, second) if abs(first) >= abs(second) else (second, first)


def is_stable(values: Sequence[complex], neutral: bool) -> bool:
    """Linear stability of an orbit from its multipliers (Sec. 2.2): all |λ| < 1; with ``neutral`` (r = 0 or stuck
    orbits, where the position is a neutral coordinate) the largest may be 1 (to 1e-9)."""
    moduli = sorted([abs(complex(value)) for value in values], reverse=True)
    if neutral:
        return moduli[0] <= 1.0 + 1e-9 and all(modulus < 1.0 for modulus in moduli[1:])
    return moduli[0] < 1.0
