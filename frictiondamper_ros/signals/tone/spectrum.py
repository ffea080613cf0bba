"""The seed: the Hann-windowed spectrum of a window, and a peak's frequency by 3-bin Hann interpolation.

One ``rfft`` of the Hann-windowed, mean-removed window gives the power in every bin but DC and Nyquist (the
analysed region; harmonics beyond the search band are fitted too). A peak's coarse frequency comes from the exact
3-bin interpolation of a complex exponential's Hann magnitudes; the least-squares fit (``tone_fit``) removes the
error the negative-frequency image and the noise leave in it.

The interpolation formula follows from the Hann kernel's three DFT taps (−¼, ½, −¼) on a complex exponential.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.fftpack

#: Narrowest analysable search band after clipping [bins].
MIN_BAND_BINS = 4
#: Lowest noise bandwidth used for the tone-to-noise ratio [bins].
MIN_NOISE_BINS = 8
#: Bins kept clear of DC and Nyquist.
EDGE_BINS = 3


class SpectrumGrid:
    """The bins of a window of ``n`` samples at ``sample_rate`` and the search ``band`` on them.

    Attributes
    ----------
    n : int
        Window length [samples]; ``centre`` = (N − 1)/2 is the time origin of the fit.
    bin_width : float
        Frequency resolution fs/N [Hz]; ``bin_omega_step`` = 2π/N [rad/sample] and ``bins_per_radian`` = N/2π.
    window, window_power : ndarray, float
        Periodic Hann window (three taps in the DFT domain) and Σ w² = 3N/8.
    k_lo, k_hi : int
        Search band [bins], clipped to ``EDGE_BINS`` from DC and Nyquist; ``usable`` if it spans ``MIN_BAND_BINS``.
    e_lo, size : int
        First bin (1) and length of the analysed region (every bin but DC and Nyquist); ``s_lo`` … ``s_hi`` is the
        search band as indices into the region.
    omega_lo, omega_hi : float
        Bounds of a mode's frequency [rad/sample] (half a bin beyond the search band).
    edge_lo, edge_hi : float
        Bounds of any other component's frequency [rad/sample] (``EDGE_BINS`` − ½ from DC and Nyquist).
    min_noise_bandwidth : float
        ``MIN_NOISE_BINS`` bins [Hz].
    """

    def __init__(self, n: int, sample_rate: float, band: tuple[float, float]) -> None:
        self.n = n
        self.centre = 0.5 * (n - 1)
        self.bin_width = sample_rate / n
        index = np.arange(n, dtype=np.float64)
        self.window = 0.5 - 0.5 * np.cos(2.0 * math.pi * index / n)
        self.window_power = float(self.window @ self.window)
        self.ones = np.ones(n)  # x·ones is the fastest float64 sum
        nyquist_bin = n // 2
        self.k_lo = max(math.ceil(band[0] / self.bin_width - 1e-9), EDGE_BINS)
        self.k_hi = min(math.floor(band[1] / self.bin_width + 1e-9), nyquist_bin - EDGE_BINS)
        self.usable = self.k_hi - self.k_lo + 1 >= MIN_BAND_BINS
        self.e_lo = 1
        self.e_hi = nyquist_bin - 1
        self.s_lo = self.k_lo - self.e_lo
        self.s_hi = self.k_hi - self.e_lo
        self.size = self.e_hi - self.e_lo + 1
        self.bins_per_radian = n / (2.0 * math.pi)
        self.bin_omega_step = 2.0 * math.pi / n
        self.min_noise_bandwidth = MIN_NOISE_BINS * self.bin_width
        self.omega_lo = 2.0 * math.pi * (self.k_lo - 0.5) / n
        self.omega_hi = 2.0 * math.pi * (self.k_hi + 0.5) / n
        self.edge_lo = 2.0 * math.pi * (EDGE_BINS - 0.5) / n
        self.edge_hi = 2.0 * math.pi * (nyquist_bin - EDGE_BINS + 0.5) / n


class SpectrumBuffers:
    """One thread's arrays for the spectrum of a window on ``grid``; ``centred`` is the mean-removed window.

    ``power`` keeps the measured power; ``residual_power`` starts as a copy of it and is then overwritten by what
    the fitted tones leave (``residual``). ``squares`` holds the squared real and imaginary parts, interleaved.
    """

    def __init__(self, grid: SpectrumGrid, centred: np.ndarray) -> None:
        n, size = grid.n, grid.size
        self.centred = centred
        self.centred_next, self.centred_previous = centred[1:], centred[:-1]
        self.equal = np.empty(n - 1, dtype=bool)
        self.windowed = np.empty(n)  # the Hann-windowed window, then its spectrum (``hann_power_spectrum``)
        self.spectrum_floats = self.windowed[2 * grid.e_lo - 1 : 2 * grid.e_hi + 1]
        self.spectrum = self.spectrum_floats.view(np.complex128)
        self.squares = np.empty(2 * size)
        self.squares_re, self.squares_im = self.squares[0::2], self.squares[1::2]
        self.residual_power = np.empty(size)
        self.band = self.residual_power[grid.s_lo : grid.s_hi + 1]
        self.power = np.empty(size)


def hann_power_spectrum(grid: SpectrumGrid, buffers: SpectrumBuffers) -> None:
    """The Hann spectrum of ``buffers.centred`` and its power per bin of the analysed region.

    Sets ``buffers.spectrum`` (complex, unnormalised), ``buffers.squares`` and ``buffers.residual_power`` (the
    measured power |X_k|² [measured quantity² · samples²], until the fitted tones are subtracted).
    """
    np.multiply(buffers.centred, grid.window, buffers.windowed)
    # In place, in FFTPACK's half-complex order X₀, Re X₁, Im X₁, Re X₂, …: ``spectrum_floats`` and ``spectrum`` view
    # bins e_lo … e_hi of it. Of the public FFTs this call costs least here (no backend dispatch, no output array):
    # 11.3 µs against 14.1 (scipy.fft.rfft) and 14.9 (numpy.fft.rfft with out=) at N = 2048; 19.9, 24.1 and 25.0 at
    # 4096.
    scipy.fftpack.rfft(buffers.windowed, overwrite_x=True)
    np.multiply(buffers.spectrum_floats, buffers.spectrum_floats, buffers.squares)
    np.add(buffers.squares_re, buffers.squares_im, buffers.residual_power)


def measured_power(buffers: SpectrumBuffers) -> np.ndarray:
    """``buffers.power`` set to the measured Hann power (from ``squares``), for when the residual overwrote it."""
    np.add(buffers.squares_re, buffers.squares_im, buffers.power)
    return buffers.power


def peak_frequency(grid: SpectrumGrid, power: np.ndarray, index: int) -> float:
    """Coarse frequency of a peak of a Hann power spectrum by exact 3-bin Hann interpolation.

    For a complex exponential the Hann magnitudes at the peak bin and its neighbours give the offset exactly,
    δ = 2(|H₊| − |H₋|)/(|H₋| + 2|H₀| + |H₊|), clipped to ±½ bin.

    Parameters
    ----------
    grid : SpectrumGrid
        The window's bins.
    power : ndarray
        Hann power over the analysed region.
    index : int
        The peak's index into the region.

    Returns
    -------
    float
        Frequency [rad/sample].
    """
    if 0 < index < power.size - 1:
        lo, mid, hi = power[index - 1 : index + 2].tolist()
        lo, mid, hi = math.sqrt(lo), math.sqrt(mid), math.sqrt(hi)
    else:
        lo = math.sqrt(power[index - 1]) if index > 0 else 0.0
        mid = math.sqrt(power[index])
        hi = math.sqrt(power[index + 1]) if index + 1 < power.size else 0.0
    denominator = lo + 2.0 * mid + hi
    offset = 2.0 * (hi - lo) / denominator if denominator > 0.0 else 0.0
    offset = min(max(offset, -0.5), 0.5)
    return (grid.e_lo + index + offset) / grid.bins_per_radian
