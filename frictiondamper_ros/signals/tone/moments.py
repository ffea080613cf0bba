"""Moments of a window, Z_p(ω) = Σ_m u^p x_m e^{jωm} (u = 2m/N, m centred), and their Taylor continuation in ω.

The least-squares fit needs the correlations C(ω) = Σ x_m cos(ωm), S(ω) = Σ x_m sin(ωm) and their first two
derivatives at several nearby frequencies. The six moments Z_0 … Z_5 at one frequency ω_e carry them to
ω = ω_e + δ by the Taylor series Σ_k (jδN/2)^k Z_k / k!, with a remainder below 10⁻⁶ for |δ|·N/2 ≤ ``REACH``: one
pass over the samples serves a whole Newton search.

The pass itself is a block decomposition. With N = QL + r, u = α_q + β_r, α_q = (qL − c)/h, β_r = r/h (c the
centre, h = N/2) and e^{jωm} = a_q·b_r:

    Z_p = Σ_q a_q Σ_j V[q, j, p] Y[q, j],  Y[q, j] = Σ_r x[q, r] b_r β_r^j,  V[q, j, p] = C(p, j) α_q^(p−j)

that is one real matrix product over the samples (Q × L by L × 2·6) and one over the blocks: complex matrix
products, or the direct sums, are several times slower at these sizes.
"""

from __future__ import annotations

import math

import numpy as np

#: Moments u^0 … u^5 kept for the Taylor continuation.
MOMENT_COUNT = 6
#: |δω|·N/2 [rad] beyond which the moments are evaluated afresh (Taylor remainder < 1e-6).
REACH = 0.4
_THIRD = 1.0 / 3.0


class MomentBasis:
    """The block decomposition of a window of ``n`` samples (depends on the length only).

    Attributes
    ----------
    half : float
        N/2 [samples], the scale of u = m/(N/2).
    block, blocks : int
        Block length L [samples] (a power of two near √N) and the number of blocks Q (the last zero-padded).
    phase_indices : ndarray, complex, (Q + L, 1)
        j·(qL − c) then j·r: e^{ω ·} of these are a_q, then b_r.
    beta_powers : ndarray, complex, (L, 6)
        β_r^j.
    moment_weights : ndarray, (6, 2·6·Q)
        V[q, j, p] arranged so that one product with the interleaved a_q·Y[q, j] gives Z_p.
    """

    def __init__(self, n: int) -> None:
        self.n = n
        self.half = 0.5 * n
        centre = 0.5 * (n - 1)
        block = 1 << max(3, math.ceil(math.log2(math.sqrt(n))))
        blocks = -(-n // block)
        self.block = block
        self.blocks = blocks
        offsets = np.arange(blocks, dtype=np.float64) * block - centre
        steps = np.arange(block, dtype=np.float64)
        self.phase_indices = 1j * np.concatenate((offsets, steps))[:, None]
        self.beta_powers = np.vander(steps / self.half, MOMENT_COUNT, increasing=True).astype(np.complex128)
        alpha_powers = np.vander(offsets / self.half, MOMENT_COUNT, increasing=True)  # (Q, 6)
        weights = np.zeros((blocks, MOMENT_COUNT, MOMENT_COUNT))
        for i in range(MOMENT_COUNT):
            for j in range(MOMENT_COUNT - i):
                weights[:, j, i + j] = math.comb(i + j, i) * alpha_powers[:, i]
        self.moment_weights = np.ascontiguousarray(weights.reshape(blocks * MOMENT_COUNT, MOMENT_COUNT).T)


class MomentBuffers:
    """One thread's arrays for the moments: the mean-removed window (``centred``) and the products' outputs.

    Allocated once per thread and length, with every view prebuilt, so a window costs no allocation: at N = 2048
    numpy's per-call overhead, not arithmetic, dominates the cost.
    """

    def __init__(self, basis: MomentBasis) -> None:
        q, length = basis.blocks, basis.block
        self.padded = np.zeros(q * length)  # the mean-removed window, zero-padded to whole blocks
        self.centred = self.padded[: basis.n]
        self.blocks = self.padded.reshape(q, length)  # (Q, L)
        self.phases = np.empty((q + length, 1), dtype=np.complex128)
        self.block_phases, self.step_phases = self.phases[:q], self.phases[q:]
        self.steps = np.empty((length, MOMENT_COUNT), dtype=np.complex128)
        self.steps_floats = self.steps.view(np.float64)
        self.inner = np.empty((q, 2 * MOMENT_COUNT))
        self.inner_complex = self.inner.view(np.complex128)
        self.inner_pairs = self.inner.reshape(-1, 2)
        self.moments = np.empty((MOMENT_COUNT, 2))
        self.moments_complex = self.moments.view(np.complex128)[:, 0]


class Moments:
    """The moments Z_0 … Z_5 of the mean-removed window at ω_e, and the correlations they give near ω_e.

    Parameters
    ----------
    basis : MomentBasis
        The window length's block decomposition.
    buffers : MomentBuffers
        This thread's arrays; ``buffers.centred`` holds the mean-removed window.
    omega : float
        Expansion frequency ω_e [rad/sample].
    """

    __slots__ = ("half", "omega", "z")

    def __init__(self, basis: MomentBasis, buffers: MomentBuffers, omega: float) -> None:
        phases = buffers.phases
        np.multiply(basis.phase_indices, omega, phases)
        np.exp(phases, phases)  # a_q, then b_r
        np.multiply(buffers.step_phases, basis.beta_powers, buffers.steps)  # b_r β_r^j
        buffers.blocks.dot(buffers.steps_floats, buffers.inner)  # Y[q, j]
        np.multiply(buffers.inner_complex, buffers.block_phases, buffers.inner_complex)  # a_q Y[q, j]
        basis.moment_weights.dot(buffers.inner_pairs, buffers.moments)
        self.z: list[complex] = buffers.moments_complex.tolist()
        self.omega = omega
        self.half = basis.half

    def correlations(self, omega: float) -> tuple[float, float]:
        """(C, S) at ``omega`` [rad/sample]: Σ x_m cos(ωm) and Σ x_m sin(ωm)."""
        z0, z1, z2, z3, z4, z5 = self.z
        t = 1j * (omega - self.omega) * self.half
        a0 = z0 + t * (z1 + t / 2 * (z2 + t / 3 * (z3 + t / 4 * (z4 + t / 5 * z5))))
        return a0.real, a0.imag

    def correlation_derivatives(self, omega: float) -> tuple[float, float, float, float, float, float]:
        """(C, S, S', −C', −C'', −S'') at ``omega`` [rad/sample]: the real and imaginary parts of
        Σ_m m^k x_m e^{jωm} for k = 0, 1, 2, the form the fit subtracts the held tones from."""
        z0, z1, z2, z3, z4, z5 = self.z
        h = self.half
        if omega == self.omega:  # at the expansion point (the first step from a seed)
            a0, a1, a2 = z0, z1, z2
        else:
            t = 1j * h * (omega - self.omega)
            t2, t3, t4 = 0.5 * t, _THIRD * t, 0.25 * t
            a0 = z0 + t * (z1 + t2 * (z2 + t3 * (z3 + t4 * (z4 + 0.2 * t * z5))))
            a1 = z1 + t * (z2 + t2 * (z3 + t3 * (z4 + t4 * z5)))
            a2 = z2 + t * (z3 + t2 * (z4 + t3 * z5))
        h2 = h * h
        return a0.real, a0.imag, h * a1.real, h * a1.imag, h2 * a2.real, h2 * a2.imag
