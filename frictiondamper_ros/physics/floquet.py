"""Monodromy matrix and Floquet multipliers of a periodic stick/slip orbit (Sec. 2.2 and Appendix B of the paper).

State z = (x, v) with x = x2/X0 and v = dx/dτ (τ = ω0 t). A perturbation δz propagates through each phase with the
phase's transition matrix and through each event with a saltation matrix (Eq. B.3):

    S = I + (f₊ − f₋) nᵀ / (nᵀ f₋ + ∂h/∂τ),

with f₋, f₊ the vector fields before and after the event, h(τ, z) = 0 the switching boundary and n = ∇_z h.
The monodromy matrix is the ordered product Φ_T = Φ_N S_{N−1} Φ_{N−1} ⋯ S_1 Φ_1 (Eqs. 11, 12, 15). Transitions:

- slip (direction s) → stick: h = v − cos τ, n = (0, 1), ∂h/∂τ = sin τ (Eq. B.4); f₋ = (v, s f_d − r² x − 2ζ r v),
  f₊ = (v, −sin τ) (Eq. B.5). Gives S₁ = [[1, 0], [0, 0]] (Eq. 13): singular, so one multiplier is 0.
- stick → slip (direction s): h = −sin τ + 2ζ r v + r² x − s f_s (the stick limit |F_req| = f_s), n = (r², 2ζr),
  ∂h/∂τ = −cos τ; f₋ = (v, −sin τ), f₊ = (v, s f_d − r² x − 2ζ r v). The jump f₊ − f₋ = (0, −s (1 − γ) f_s)
  vanishes for γ = 1, so S₂ = I (Eq. 13), but not when γ < 1.
- slip reversal s → −s: h = v − cos τ, n = (0, 1), ∂h/∂τ = sin τ; f₊ − f₋ = (0, −2 s f_d) (Eq. B.10). Gives
  S = diag(1, α), 0 < α < 1 (Eqs. 16, B.11).

Phase transition matrices: slip Φ(Δτ) = e^{AΔτ} with A = [[0, 1], [−r², −2ζr]] (Eq. B.1 as corrected in the errata;
Eqs. B.2, B.7), stick Φ^S(Δτ) = [[1, Δτ], [0, 1]] (Eq. B.6).

References
----------
I. López, J. M. Busturia, H. Nijmeijer, J. Sound Vib. 278 (2004) 539–561, Eqs. (10)–(18), (B.1)–(B.14).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from typing import Literal

import numpy as np

from frictiondamper_ros.physics.parameters import OperatingPoint
from frictiondamper_ros.physics.simulator import Segment, _basis, _Coefficients

__all__ = [
    "floquet_multipliers",
    "monodromy_matrix",
    "saltation_matrix",
    "saltation_matrix_between",
    "transition_matrix",
]

Transition = Literal["slip-stick", "stick-slip", "reversal"]


Matrix2 = tuple[float, float, float, float]  # (m00, m01, m10, m11), row-major: plain floats are ~10x faster here


def _general_saltation(
    f_minus: tuple[float, float], f_plus: tuple[float, float], n: tuple[float, float], h_t: float
) -> Matrix2:
    """Eq. (B.3): S = I + (f₊ − f₋) nᵀ / (nᵀ f₋ + ∂h/∂τ)."""
    denominator = n[0] * f_minus[0] + n[1] * f_minus[1] + h_t
    if denominator == 0.0:
        raise ValueError("saltation matrix undefined: the orbit grazes the switching boundary (n·f + dh/dt = 0)")
    d0 = (f_plus[0] - f_minus[0]) / denominator
    d1 = (f_plus[1] - f_minus[1]) / denominator
    return 1.0 + d0 * n[0], d0 * n[1], d1 * n[0], 1.0 + d1 * n[1]


def _saltation(point: OperatingPoint, transition: str, tau: float, x: float, v: float, direction: int) -> Matrix2:
    if direction not in (1, -1):
        raise ValueError(f"direction must be +1 or -1, got {direction!r}")
    k = point.r * point.r
    c = 2.0 * point.zeta * point.r
    f_d = point.f_d
    s = float(direction)
    slip_field = (v, s * f_d - k * x - c * v)
    stick_field = (v, -math.sin(tau))
    if transition == "slip-stick":
        return _general_saltation(slip_field, stick_field, (0.0, 1.0), math.sin(tau))
    if transition == "stick-slip":
        return _general_saltation(stick_field, slip_field, (k, c), -math.cos(tau))
    if transition == "reversal":
        reversed_field = (v, -s * f_d - k * x - c * v)
        return _general_saltation(slip_field, reversed_field, (0.0, 1.0), math.sin(tau))
    raise ValueError(f"transition must be one of 'slip-stick', 'stick-slip', 'reversal', got {transition!r}")


def _as_array(m: Matrix2) -> np.ndarray:
    return np.array([[m[0], m[1]], [m[2], m[3]]])


def saltation_matrix(
    point: OperatingPoint,
    transition: Transition,
    tau: float,
    x: float,
    v: float,
    direction: int,
) -> np.ndarray:
    """Saltation matrix (Eq. B.3) of one event of the stick/slip dynamics.

    Parameters
    ----------
    point : OperatingPoint
        Operating point (f_s, γ, r, ζ).
    transition : {"slip-stick", "stick-slip", "reversal"}
        Event kind: arrest of a slip phase, break-away from stick, or reversal of the friction force in slip.
    tau, x, v : float
        Event instant and state (v = cos τ at every event).
    direction : int
        Slip direction s = ±1: before the event for "slip-stick" and "reversal", after it for "stick-slip".

    Returns
    -------
    numpy.ndarray
        2×2 matrix mapping the perturbation just before the event to the one just after.
    """
    return _as_array(_saltation(point, transition, tau, x, v, direction))


def _saltation_between(point: OperatingPoint, before: Segment, after: Segment) -> Matrix2:
    tau, x, v = before.tau_end, before.x_end, before.v_end
    if before.kind == after.kind and before.direction == after.direction:
        return 1.0, 0.0, 0.0, 1.0  # no event: one phase cut in two (e.g. at a period boundary)
    if before.kind == "slip" and after.kind == "stick":
        return _saltation(point, "slip-stick", tau, x, v, before.direction)
    if before.kind == "stick" and after.kind == "slip":
        return _saltation(point, "stick-slip", tau, x, v, after.direction)
    if before.kind == "slip" and after.kind == "slip" and before.direction == -after.direction:
        return _saltation(point, "reversal", tau, x, v, before.direction)
    raise ValueError(
        f"no event between a {before.kind} and a {after.kind} segment (directions "
        f"{before.direction}, {after.direction})"
    )


def _transition(co: _Coefficients, segment: Segment) -> Matrix2:
    dt = segment.tau_end - segment.tau_start
    if segment.kind == "stick":
        return 1.0, dt, 0.0, 1.0
    p, g, gp, _ = _basis(co, dt)
    return p, g, -co.k * g, gp


def _product(a: Matrix2, b: Matrix2) -> Matrix2:
    return (
        a[0] * b[0] + a[1] * b[2],
        a[0] * b[1] + a[1] * b[3],
        a[2] * b[0] + a[3] * b[2],
        a[2] * b[1] + a[3] * b[3],
    )


def saltation_matrix_between(point: OperatingPoint, before: Segment, after: Segment) -> np.ndarray:
    """Saltation matrix of the event joining two consecutive segments (kind deduced from the segments)."""
    return _as_array(_saltation_between(point, before, after))


def transition_matrix(point: OperatingPoint, segment: Segment, co: _Coefficients | None = None) -> np.ndarray:
    """Transition matrix of one phase: e^{AΔτ} for slip (Eqs. B.1, B.2, B.7), [[1, Δτ], [0, 1]] for stick (B.6)."""
    return _as_array(_transition(co or _Coefficients(point), segment))


def monodromy_matrix(point: OperatingPoint, segments: Sequence[Segment]) -> np.ndarray:
    """Monodromy matrix Φ_T (Eqs. 11, 12, 15) of the consecutive ``segments`` (one orbit period).

    The product of the phase transition matrices with the saltation matrix of every event between them. Start the
    period inside a slip phase (Sec. 2.2) so that the map is differentiable at the section.
    """
    if not segments:
        raise ValueError("segments must not be empty")
    co = _Coefficients(point)
    M = _transition(co, segments[0])
    for before, after in itertools.pairwise(segments):
        M = _product(_saltation_between(point, before, after), M)
        M = _product(_transition(co, after), M)
    return _as_array(M)


def floquet_multipliers(monodromy: np.ndarray) -> np.ndarray:
    """Eigenvalues of the monodromy matrix (complex), largest modulus first (Sec. 2.2)."""
    monodromy = np.asarray(monodromy, dtype=float)
    if monodromy.shape != (2, 2) or not np.all(np.isfinite(monodromy)):
        raise ValueError("monodromy must be a finite 2x2 matrix")
    (a, b), (c, d) = monodromy.tolist()
    trace = a + d
    det = a * d - b * c
    disc = trace * trace - 4.0 * det
    if disc >= 0.0:  # real pair; the larger-modulus root without cancellation, the other from the product
        q = 0.5 * (trace + math.copysign(math.sqrt(disc), trace))
        first, second = (q, det / q) if q != 0.0 else (0.0, 0.0)
        values = np.array([first, second], dtype=complex)
    else:
        half = 0.5 * math.sqrt(-disc)
        values = np.array([complex(0.5 * trace, half), complex(0.5 * trace, -half)])
    return values[np.argsort(-np.abs(values), kind="stable")]
