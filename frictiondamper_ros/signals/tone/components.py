"""Further components: which residual peaks are further modes, harmonics, or leakage worth fitting.

Residual peaks (``residual.Residual.peaks``) are, strongest first: further modes (in the search band, local maxima
of the measured spectrum, not harmonics; up to ``max_tones``), harmonics k·f of a mode (anywhere below Nyquist),
or other peaks whose rectangular leakage r/(πΔ) [bins] onto a mode would exceed a fifth of its CRLB σ. The last
two are fitted jointly with the modes but not reported as modes: a harmonic at −18 dB, left out, biases the mode by
tens of σ at high SNR.
"""

from __future__ import annotations

import math

import numpy as np

from frictiondamper_ros.signals.tone.moments import MomentBasis, MomentBuffers
from frictiondamper_ros.signals.tone.residual import CFAR_BLOCK
from frictiondamper_ros.signals.tone.spectrum import SpectrumGrid, peak_frequency
from frictiondamper_ros.signals.tone.tone_fit import ToneFit

#: Most further components fitted (not reported) for their leakage.
MAX_NUISANCE = 3


def next_mode_candidate(grid: SpectrumGrid, power: np.ndarray, residual_power: np.ndarray, peaks: list[int],
                        modes: list[ToneFit], max_harmonics: int) -> int | None:
    """The strongest significant peak in the search band that may be a further mode, or None.

    By residual power, not by CFAR ratio (coloured rolling noise would favour a harmonic in a quiet part of the
    spectrum over its louder fundamental); excluded are harmonics (within 2.5 bins of k·f, k = 2 …
    ``max_harmonics``) of the modes and bins that are not local maxima of the measured ``power`` (a mis-fit blend
    leaves residual skirts, not new maxima).

    Returns
    -------
    int or None
        The peak's index into the analysed region.
    """
    fundamentals = [mode.omega * grid.bins_per_radian for mode in modes]  # absolute bins
    best, best_power = None, 0.0
    for index in peaks:
        if not grid.s_lo <= index <= grid.s_hi:
            continue
        value = float(residual_power[index])
        if value <= best_power or not (power[index] >= power[index - 1] and power[index] >= power[index + 1]):
            continue
        position = index + grid.e_lo
        if any(2 <= round(position / f) <= max_harmonics and abs(position - round(position / f) * f) <= 2.5
               for f in fundamentals):
            continue
        best, best_power = index, value
    return best


def collapsed(fits: list[ToneFit], bin_step: float) -> bool:
    """True when the newest fit ended within two bins (``bin_step`` [rad/sample] each) of another."""
    newest = fits[-1].omega
    return any(abs(f.omega - newest) < 2.0 * bin_step for f in fits[:-1])


def _leakage_scales(grid: SpectrumGrid, threshold: np.ndarray, modes: list[ToneFit], inverse_peak_ratio: float,
                    centres: list[float]) -> list[float]:
    """Per mode, 1 / (a fifth of its CRLB σ [bins] × π × its Hann peak magnitude): a peak of magnitude r·that,
    Δ bins away, matters when r·scale/Δ ≥ 1 (``threshold`` is the CFAR threshold per block, ``centres`` the modes'
    region positions [bins])."""
    scales = []
    for mode, centre in zip(modes, centres, strict=True):
        amplitude2 = mode.a * mode.a + mode.b * mode.b
        noise_mean = float(threshold[min(round(centre) // CFAR_BLOCK, threshold.size - 1)]) * inverse_peak_ratio
        coherent_snr = amplitude2 * grid.window_power * grid.n / max(2.0 * noise_mean, 1e-300)
        sigma_bins = math.sqrt(12.0 / max(coherent_snr, 1e-300)) / (2.0 * math.pi)
        scales.append(1.0 / (0.2 * sigma_bins * math.pi * 0.25 * grid.n * math.sqrt(amplitude2) + 1e-300))
    return scales


def _harmonic_parent(position: float, modes: list[ToneFit], fundamentals: list[float],
                     max_harmonics: int) -> ToneFit | None:
    """The mode whose k·f (k = 2 … ``max_harmonics``) lies within half a bin of ``position`` [bins], or None."""
    for mode, fundamental in zip(modes, fundamentals, strict=True):
        order = round(position / fundamental)
        if 2 <= order <= max_harmonics and abs(position - order * fundamental) <= 0.5:
            return mode
    return None


def further_components(grid: SpectrumGrid, basis: MomentBasis, buffers: MomentBuffers, residual_power: np.ndarray,
                       threshold: np.ndarray, peaks: list[int], modes: list[ToneFit], max_harmonics: int,
                       inverse_peak_ratio: float) -> list[ToneFit]:
    """The harmonics of the modes, and the peaks whose leakage would bias one, as unfitted tones at their seeds.

    Parameters
    ----------
    grid, basis, buffers
        The window's bins, moment basis and this thread's moment arrays.
    residual_power, threshold, peaks
        The residual after the modes (``residual.Residual``).
    modes : list of ToneFit
        The fitted modes.
    max_harmonics : int
        Highest harmonic order.
    inverse_peak_ratio : float
        1 / ``peak_threshold`` (linear), turning the CFAR threshold back into the noise mean.

    Returns
    -------
    list of ToneFit
        Harmonics (with their ``parent`` mode), then at most ``MAX_NUISANCE`` other peaks, strongest influence
        first; amplitude 0, so the joint sweep that follows fits each with all the others held.
    """
    step = grid.bin_omega_step
    centres = [mode.omega * grid.bins_per_radian - grid.e_lo for mode in modes]
    scales = _leakage_scales(grid, threshold, modes, inverse_peak_ratio, centres)
    fundamentals = [mode.omega * grid.bins_per_radian for mode in modes]  # absolute bins
    extras: list[ToneFit] = []
    nuisance: list[tuple[float, int]] = []
    for index in peaks:
        value = residual_power[index]
        if not (value >= residual_power[index - 1] and value >= residual_power[index + 1]):
            continue
        seed = peak_frequency(grid, residual_power, index)
        parent = _harmonic_parent(seed * grid.bins_per_radian, modes, fundamentals, max_harmonics)
        if parent is not None:
            lo, hi = max(seed - step, grid.edge_lo), min(seed + step, grid.edge_hi)
            extras.append(ToneFit.at_seed(basis, buffers, seed, lo, hi, parent))
            continue
        amplitude = math.sqrt(float(value))
        influence = max(amplitude * scale / max(abs(index - centre), 1.0)
                        for scale, centre in zip(scales, centres, strict=True))
        if influence >= 1.0:
            nuisance.append((influence, index))
    for _, index in sorted(nuisance, reverse=True)[:MAX_NUISANCE]:
        seed = peak_frequency(grid, residual_power, index)
        lo, hi = max(seed - step, grid.edge_lo), min(seed + step, grid.edge_hi)
        extras.append(ToneFit.at_seed(basis, buffers, seed, lo, hi))
    return extras
