"""What the fitted tones leave of the Hann spectrum, and which residual peaks stand out (cell-averaging CFAR).

A fitted real tone a·cos(ωm) + b·sin(ωm) has the rectangular spectrum ½[(a − jb) D(ω_k − ω) + (a + jb) D(ω_k + ω)]
times the bin phase e^{−jω_k c} (D the Dirichlet kernel, c the centre); three taps (−¼, ½, −¼) make it the Hann
spectrum. It is subtracted over ±``MODEL_BINS`` bins of the tone (the leakage beyond is below −84 dB). Since
D(ω ∓ ω_k) = (−1)^k sin(Nω/2)/sin((ω ∓ ω_k)/2), a slice of bins shares one numerator, and the denominators are one
matrix-vector product of precomputed sines and cosines with (cos ω/2, sin ω/2).

Significance: a block of ``CFAR_BLOCK`` bins has as noise mean the mean power of the blocks 2 and 3 away on either
side (bins 8 … 31 away, clipped at the ends of the region); a bin is a peak when its residual power exceeds
``peak_threshold`` times its block's noise mean.

References
----------
H. Rohling, "Radar CFAR thresholding in clutter and multiple target situations", IEEE Trans. Aerosp. Electron.
Syst. 19 (1983) 608–621 (cell-averaging CFAR).
"""

from __future__ import annotations

import itertools
import math
from typing import TYPE_CHECKING

import numpy as np

from frictiondamper_ros.signals.tone.spectrum import EDGE_BINS, SpectrumBuffers, SpectrumGrid

if TYPE_CHECKING:
    from collections.abc import Sequence

    from frictiondamper_ros.signals.tone.tone_fit import ToneFit

#: Half-width over which a fitted tone's Hann spectrum is subtracted [bins].
MODEL_BINS = 16
#: Half-width around a fitted tone within which no further peak is sought [bins].
GUARD_BINS = 3
#: Bins per CFAR block.
CFAR_BLOCK = 8
_ONES = np.ones(CFAR_BLOCK)
# Rectangular spectrum over L + 2 bins @ these taps = Hann spectrum over the L middle ones.
_SPAN = 2 * MODEL_BINS + 1
_HANN_TAPS = (np.eye(_SPAN + 2, _SPAN, -1) * 0.5
              - 0.25 * (np.eye(_SPAN + 2, _SPAN) + np.eye(_SPAN + 2, _SPAN, -2))).astype(np.complex128)


class ResidualTables:
    """Per-length constants of the tone-spectrum model and the CFAR (see the module docstring)."""

    def __init__(self, grid: SpectrumGrid, peak_ratio: float) -> None:
        n = grid.n
        # Bins e_lo − 1 … e_hi + 1 (the Hann taps need one neighbour each side): frequency and DFT phase factor.
        bins = np.arange(grid.e_lo - 1, grid.e_hi + 2, dtype=np.float64)
        self.bin_omega = 2.0 * math.pi * bins / n
        self.bin_phase = np.exp(-1j * self.bin_omega * grid.centre)
        self.bin_sign_phase = np.where(bins % 2 == 0, 1.0, -1.0) * self.bin_phase
        self.half_angles = np.stack((-0.5 * self.bin_omega, 0.5 * self.bin_omega))  # (ω ∓ ω_k)/2 − ω/2
        # Row 2k + t holds (sin, cos) of angle t at bin k: sin((ω ∓ ω_k)/2) = (sin, cos) · (cos ω/2, sin ω/2).
        self.half_trig = np.stack((np.sin(self.half_angles.T), np.cos(self.half_angles.T)), axis=-1).reshape(-1, 2)
        self.slice_phase = np.exp(1j * math.pi / n * np.arange(grid.size)).tolist()  # e^{jπ i0/N}
        # Hann taps with the bins' phase e^{jπk/N} relative to a slice's first bin.
        hann_taps = _HANN_TAPS * np.exp(1j * math.pi / n * np.arange(_HANN_TAPS.shape[0]))[:, None]
        self.hann_taps_floats = hann_taps.view(np.float64)  # (L + 2, 2L): real and imaginary parts
        self.cfar_blocks = grid.size // CFAR_BLOCK
        b = np.arange(self.cfar_blocks)
        count = (np.minimum(self.cfar_blocks, b + 4) - np.maximum(0, b - 3)) - (
            np.minimum(self.cfar_blocks, b + 2) - np.maximum(0, b - 1))
        self.cfar_scale = peak_ratio / (CFAR_BLOCK * np.maximum(count, 1))  # block sums → threshold


class ResidualBuffers:
    """One thread's arrays for the residual and the CFAR, views into ``spectrum``'s residual power included."""

    def __init__(self, tables: ResidualTables, spectrum: SpectrumBuffers) -> None:
        blocks = tables.cfar_blocks
        self.cells = spectrum.residual_power[: blocks * CFAR_BLOCK].reshape(blocks, CFAR_BLOCK)
        padded_sums = np.zeros(blocks + 6)  # block sums with three empty blocks at each end
        self.sums = padded_sums[3 : 3 + blocks]
        self.pairs = np.empty(blocks + 5)  # blocks b−3 + b−2, …
        self.pairs_left, self.pairs_right = padded_sums[:-1], padded_sums[1:]
        self.pairs_low, self.pairs_high = self.pairs[:blocks], self.pairs[5:]
        self.threshold = np.empty(blocks)  # ``peak_threshold`` × the CFAR noise mean, per block
        self.threshold_column = self.threshold[:, None]
        self.excess = np.empty((blocks, CFAR_BLOCK), dtype=bool)
        # (cos ω/2, sin ω/2) and the two complex coefficients of a tone, in one array.
        self.parameters = np.empty(6)
        self.half_phase = self.parameters[:2]
        self.coefficients = self.parameters[2:].view(np.complex128)
        self.inverse = np.empty((_SPAN + 2, 2))
        self.inverse_flat = self.inverse.reshape(-1)
        self.inverse_rows = self.inverse.T
        self.kernel = np.empty((2, 2 * _SPAN))
        self.kernel_complex = self.kernel.view(np.complex128)
        self.model = np.empty(_SPAN, dtype=np.complex128)
        self.region = np.empty(_SPAN, dtype=np.complex128)
        self.region_floats = self.region.view(np.float64)
        self.region_squares = np.empty(2 * _SPAN)
        self.region_re, self.region_im = self.region_squares[0::2], self.region_squares[1::2]


def dirichlet_array(theta: np.ndarray, n: int) -> np.ndarray:
    """D(θ) = Σ_m cos(θm) over N centred indices for an array of θ [rad], N where sin(θ/2) = 0."""
    s = np.sin(0.5 * theta)
    return np.divide(np.sin((0.5 * n) * theta), s, out=np.full_like(theta, float(n)), where=s != 0.0)


def _subtract_interior(tables: ResidualTables, buffers: ResidualBuffers, residual: np.ndarray,
                       residual_power: np.ndarray, fit: ToneFit, n: int, i0: int) -> np.ndarray:
    """Subtract a tone's Hann spectrum from ``residual[i0 : i0 + 2·MODEL_BINS + 1]`` (off a bin, inside the region);
    sets that slice of ``residual_power`` and returns the subtracted slice (in ``buffers.region``)."""
    omega = fit.omega
    # The bin phase (−1)^k e^{−jω_k c} = e^{jπk/N} is e^{jπ i0/N} times the phase in the Hann taps.
    scale = 0.5 * math.sin(0.5 * n * omega) * tables.slice_phase[i0]
    minus, plus = scale * complex(fit.a, -fit.b), scale * complex(fit.a, fit.b)
    buffers.parameters[:] = (math.cos(0.5 * omega), math.sin(0.5 * omega), minus.real, minus.imag, plus.real,
                             plus.imag)
    i1 = i0 + 2 * MODEL_BINS
    tables.half_trig[2 * i0 : 2 * i1 + 6].dot(buffers.half_phase, buffers.inverse_flat)  # sin((ω ∓ ω_k)/2)
    np.divide(1.0, buffers.inverse, buffers.inverse)
    buffers.inverse_rows.dot(tables.hann_taps_floats, buffers.kernel)  # Hann spectra of e^{±jωm}
    buffers.coefficients.dot(buffers.kernel_complex, buffers.model)
    region = buffers.region
    np.subtract(residual[i0 : i1 + 1], buffers.model, region)
    np.multiply(buffers.region_floats, buffers.region_floats, buffers.region_squares)
    np.add(buffers.region_re, buffers.region_im, residual_power[i0 : i1 + 1])
    return region


def _subtract_clipped(tables: ResidualTables, residual: np.ndarray, residual_power: np.ndarray, fit: ToneFit,
                      n: int, i0: int, i1: int, on_bin: bool) -> np.ndarray:
    """As ``_subtract_interior`` for a slice ``i0 … i1`` clipped at an end of the region, or a tone on a bin
    (where the shared numerator form divides 0 by 0)."""
    omega = fit.omega
    if not on_bin:
        scale = 0.5 * math.sin(0.5 * n * omega)
        coefficients = np.array((complex(scale * fit.a, -scale * fit.b), complex(scale * fit.a, scale * fit.b)))
        inverse = np.sin(tables.half_angles[:, i0 : i1 + 3] + 0.5 * omega)
        np.divide(1.0, inverse, inverse)
        rect = (coefficients @ inverse) * tables.bin_sign_phase[i0 : i1 + 3]
    else:
        wk = tables.bin_omega[i0 : i1 + 3]
        rect = 0.5 * tables.bin_phase[i0 : i1 + 3] * (
            complex(fit.a, -fit.b) * dirichlet_array(omega - wk, n)
            + complex(fit.a, fit.b) * dirichlet_array(omega + wk, n))
    region = residual[i0 : i1 + 1] - (0.5 * rect[1:-1] - 0.25 * (rect[:-2] + rect[2:]))  # Hann taps
    squares = region.view(np.float64) ** 2
    np.add(squares[0::2], squares[1::2], residual_power[i0 : i1 + 1])
    return region


def _subtract_tone_spectra(grid: SpectrumGrid, tables: ResidualTables, buffers: ResidualBuffers,
                           spectrum: SpectrumBuffers, fits: Sequence[ToneFit]) -> None:
    """Subtract the exact Hann spectra of the fitted tones, ±``MODEL_BINS`` bins around each, from
    ``spectrum.residual_power`` (which holds the measured power on entry)."""
    n, size = grid.n, grid.size
    residual_power = spectrum.residual_power
    residual = spectrum.spectrum  # each tone's model is subtracted from it; a copy when their regions overlap
    if len(fits) > 1:
        centres = sorted(round(fit.omega * grid.bins_per_radian) for fit in fits)
        if any(high - low <= 2 * MODEL_BINS for low, high in itertools.pairwise(centres)):
            residual = residual.copy()
    for fit in fits:
        offset = fit.omega * grid.bins_per_radian
        nearest = round(offset)
        centre = nearest - grid.e_lo
        i0, i1 = centre - MODEL_BINS, centre + MODEL_BINS
        on_bin = abs(offset - nearest) <= 1e-6
        if i0 >= 0 and i1 < size and not on_bin:  # the usual case
            region = _subtract_interior(tables, buffers, residual, residual_power, fit, n, i0)
        else:
            i0, i1 = max(0, i0), min(size - 1, i1)
            if i1 < i0:
                continue
            region = _subtract_clipped(tables, residual, residual_power, fit, n, i0, i1, on_bin)
        if residual is not spectrum.spectrum:
            residual[i0 : i1 + 1] = region


def _peaks_off_the_fits(grid: SpectrumGrid, excess: np.ndarray, fits: Sequence[ToneFit]) -> list[int]:
    """The region indices set in ``excess`` (bins above their CFAR threshold), except next to DC and Nyquist and
    within ``GUARD_BINS`` of a fitted tone."""
    excess[0, : EDGE_BINS - 1] = False  # next to DC: the window's mean leaks there
    if not np.count_nonzero(excess):
        return []
    flat = excess.ravel()
    flat[grid.size - EDGE_BINS + 1 :] = False  # next to Nyquist
    for fit in fits:  # the fitted tones' main lobes
        lobe = round(fit.omega * grid.bins_per_radian) - grid.e_lo
        flat[max(lobe - GUARD_BINS, 0) : lobe + GUARD_BINS + 1] = False
    return np.flatnonzero(excess).tolist()


def residual_spectrum(grid: SpectrumGrid, tables: ResidualTables, buffers: ResidualBuffers,
                      spectrum: SpectrumBuffers, fits: Sequence[ToneFit], *, measured: bool = False,
                      peaks: bool = True) -> list[int]:
    """What ``fits`` leave of the Hann power, its CFAR threshold, and (if ``peaks``) the bins that stand out.

    Sets ``spectrum.residual_power`` (the measured power on entry if ``measured``) to the power with each fitted
    tone's exact Hann spectrum subtracted over ±``MODEL_BINS`` bins, and ``buffers.threshold`` to ``peak_threshold``
    × the CFAR noise mean per block of ``CFAR_BLOCK`` bins.

    Returns
    -------
    list of int
        The region indices whose residual power exceeds their block's threshold, except next to DC and Nyquist
        and within ``GUARD_BINS`` of a fitted tone (empty unless ``peaks``).
    """
    if not measured:
        np.add(spectrum.squares_re, spectrum.squares_im, spectrum.residual_power)
    _subtract_tone_spectra(grid, tables, buffers, spectrum, fits)
    buffers.cells.dot(_ONES, buffers.sums)  # CFAR: the blocks 2 and 3 away on either side
    threshold = buffers.threshold
    np.add(buffers.pairs_left, buffers.pairs_right, buffers.pairs)  # blocks b−3 + b−2, …, b+2 + b+3
    np.add(buffers.pairs_low, buffers.pairs_high, threshold)
    np.multiply(threshold, tables.cfar_scale, threshold)
    if not peaks:
        return []
    excess = buffers.excess
    np.greater(buffers.cells, buffers.threshold_column, excess)
    if not np.count_nonzero(excess):  # the usual case: nothing stands out
        return []
    return _peaks_off_the_fits(grid, excess, fits)
