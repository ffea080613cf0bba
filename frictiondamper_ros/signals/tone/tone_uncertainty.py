"""Uncertainties: local noise, SNR, Cramér–Rao bounds and tonality of a fitted tone.

Noise σ comes from the residual: broadband from the time-domain residual energy, locally (for each tone's SNR,
CRLB and tonality) from the residual Hann spectrum 8 … 31 bins around the tone (the CFAR noise mean), so harmonics
and coloured noise elsewhere do not inflate the uncertainties.

The bounds at the measured SNR η = A²/(2σ²) are var(ω̂) = 12 / (η N (N² − 1)) [rad²/sample²] and var(Â) = 2σ²/N,
which the estimator attains in white noise (``benchmarks/bench_estimator.py``). They describe a stationary tone:
amplitude modulation, drift or growth within the window make the estimate the window's energy-weighted mean.

Tonality: the tone-to-noise ratio in the spirit of ECMA-418-1, TNR = 10·log10(tone power / noise power in the
critical band around the tone), the band widened to at least ``MIN_NOISE_BINS`` bins so that a noise-only window
scores about 0 dB or less whatever the window length. ECMA-418-1 calls a tone prominent above about 8 dB.

References
----------
D. C. Rife and R. R. Boorstyn, "Single-tone parameter estimation from discrete-time observations", IEEE Trans.
Inf. Theory 20 (1974) 591–598. S. M. Kay, Fundamentals of Statistical Signal Processing, Vol. I: Estimation Theory,
Prentice Hall 1993, §3.7. ECMA-418-1, Psychoacoustic metrics for ITT equipment — Part 1: Prominent discrete tones
(2nd ed.), Ecma International 2022.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from frictiondamper_ros.signals.tone.residual import CFAR_BLOCK
from frictiondamper_ros.signals.tone.results import critical_bandwidth
from frictiondamper_ros.signals.tone.spectrum import SpectrumGrid

#: Hann main-lobe half-width [bins].
LOBE_BINS = 2


class ToneEvidence(NamedTuple):
    """How strongly a fitted tone stands out of its local noise."""

    noise_mean: float  #: local noise mean per Hann bin [measured quantity² · samples²]
    noise_var: float  #: local noise variance σ² as white noise [measured quantity²]
    snr: float  #: per-sample SNR η = A²/(2σ²)
    peak_power: float  #: the tone's Hann peak-bin power (A·N/4)²
    evidence: float  #: η, reduced when the Hann main lobe holds less power than the tone predicts
    tonality: float  #: tone-to-noise ratio [dB]


def tone_evidence(grid: SpectrumGrid, squares: np.ndarray, threshold: np.ndarray, index: int, amplitude2: float,
                  frequency: float, inverse_peak_ratio: float, half_sample_rate: float, floor: float) -> ToneEvidence:
    """Local noise, SNR and tonality of a tone of squared amplitude ``amplitude2`` at region bin ``index``.

    Parameters
    ----------
    grid : SpectrumGrid
        The window's bins.
    squares : ndarray
        Squared real and imaginary parts of the measured Hann spectrum, interleaved.
    threshold : ndarray
        CFAR threshold per block of the residual; × ``inverse_peak_ratio`` it is the local noise mean.
    index : int
        The tone's nearest bin, as an index into the region (within the search band).
    amplitude2 : float
        A² [measured quantity²].
    frequency : float
        The tone's frequency [Hz].
    half_sample_rate : float
        Nyquist frequency [Hz].
    floor : float
        Lowest noise variance [measured quantity²] (float64 rounding: keeps σ and the SNR finite without noise).

    Returns
    -------
    ToneEvidence
        The Hann main lobe must hold the power the fitted tone predicts (Σ over 5 bins of the Hann kernel² is 1.5
        whatever the offset): a transient that the rectangular fit turns into a "tone" but the Hann window hardly
        sees (an impulse at the window's edge) is no evidence of a tone, so ``evidence`` is η times that share.
    """
    n = grid.n
    block = index // CFAR_BLOCK
    noise_mean = threshold.item(min(block, threshold.size - 1)) * inverse_peak_ratio
    noise_var = max(noise_mean / grid.window_power, floor)
    eta = amplitude2 / (2.0 * noise_var)
    peak_power = 0.0625 * amplitude2 * n * n
    lobe = sum(squares[2 * (index - LOBE_BINS) : 2 * (index + LOBE_BINS + 1)].tolist())  # measured power
    if peak_power > 0.0:
        share = lobe / (1.5 * peak_power)
        evidence = eta * share if share < 1.0 else eta
    else:
        evidence = 0.0
    bandwidth = max(critical_bandwidth(frequency), grid.min_noise_bandwidth)
    tonality = 10.0 * math.log10(max(evidence, 1e-300) * half_sample_rate / bandwidth)
    return ToneEvidence(noise_mean, noise_var, eta, peak_power, evidence, tonality)


def cramer_rao_bounds(snr: float, noise_var: float, n: int) -> tuple[float, float]:
    """1-σ Cramér–Rao bounds of a real tone's frequency and amplitude in white noise.

    Parameters
    ----------
    snr : float
        Per-sample SNR η = A²/(2σ²).
    noise_var : float
        σ² [measured quantity²].
    n : int
        Window length N [samples].

    Returns
    -------
    tuple of float
        σ(ω̂) = √(12 / (η N (N² − 1))) [rad/sample] and σ(Â) = √(2σ²/N) [measured quantity].
    """
    return math.sqrt(12.0 / (snr * n * (n * n - 1.0))), math.sqrt(2.0 * noise_var / n)
