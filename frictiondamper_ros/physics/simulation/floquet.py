"""Monodromy matrix and Floquet multipliers of a periodic stick/slip orbit (Sec. 2.2 and Appendix B of the paper):
the numpy-array API over the formulas of :mod:`.kernel`.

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

from collections.abc import Sequence
from typing import Literal

import numpy as np

from frictiondamper_ros.physics import kernel
from frictiondamper_ros.physics.kernel import Segment
from frictiondamper_ros.physics.parameters import OperatingPoint

__all__ = [
    "floquet_multipliers",
    "monodromy_matrix",
    "saltation_matrix",
    "saltation_matrix_between",
    "transition_matrix",
]

Transition = Literal["slip-stick", "stick-slip", "reversal"]

_SALTATIONS = {
    "slip-stick": kernel.lockup_saltation,
    "stick-slip": kernel.breakaway_saltation,
    "reversal": kernel.reversal_saltation,
}


def _as_array(m: kernel.Matrix2) -> np.ndarray:
    return np.array(m, dtype=float).reshape(2, 2)


def _constants(point: OperatingPoint) -> kernel.SlipConstants:
    return kernel.slip_constants(point.r, point.zeta)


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
    if direction not in (1, -1):
        raise ValueError(f"direction must be +1 or -1, got {direction!r}")
    if transition not in _SALTATIONS:
        raise ValueError(f"transition must be one of 'slip-stick', 'stick-slip', 'reversal', got {transition!r}")
    return _as_array(_SALTATIONS[transition](_constants(point), point.f_d, direction, tau, x, v))


def saltation_matrix_between(point: OperatingPoint, before: Segment, after: Segment) -> np.ndarray:
    """Saltation matrix of the event joining two consecutive segments (kind deduced from the segments)."""
    return _as_array(kernel.event_saltation(_constants(point), point.f_d, before, after))


def transition_matrix(point: OperatingPoint, segment: Segment) -> np.ndarray:
    """Transition matrix of one phase: e^{AΔτ} for slip (Eqs. B.1, B.2, B.7), [[1, Δτ], [0, 1]] for stick (B.6)."""
    return _as_array(kernel.transition(_constants(point), segment))


def monodromy_matrix(point: OperatingPoint, segments: Sequence[Segment]) -> np.ndarray:
    """Monodromy matrix Φ_T (Eqs. 11, 12, 15) of the consecutive ``segments`` (one orbit period).

    The product of the phase transition matrices with the saltation matrix of every event between them. Start the
    period inside a slip phase (Sec. 2.2) so that the map is differentiable at the section.
    """
    return _as_array(kernel.monodromy(_constants(point), point.f_d, segments))


def floquet_multipliers(monodromy: np.ndarray) -> np.ndarray:
    """Eigenvalues of the monodromy matrix (complex), largest modulus first (Sec. 2.2)."""
    monodromy = np.asarray(monodromy, dtype=float)
    if monodromy.shape != (2, 2) or not np.all(np.isfinite(monodromy)):
        raise ValueError("monodromy must be a finite 2x2 matrix")
    return np.array(kernel.multipliers(tuple(monodromy.ravel().tolist())))
