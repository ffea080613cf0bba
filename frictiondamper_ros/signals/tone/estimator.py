"""``ToneEstimator``: parameters, per-length tables, and one window's analysis as its steps.

seed from the spectrum (``spectrum``) → least-squares refinement (``tone_fit``) → further modes, harmonics and
leakage, fitted jointly (``residual``, ``components``) → uncertainties (``tone_uncertainty``) → the report
(``report``).
"""

from __future__ import annotations

import math
import threading
from typing import NamedTuple

import numpy as np

from frictiondamper_ros.signals.tone import components, tone_fit
from frictiondamper_ros.signals.tone.moments import MomentBasis, MomentBuffers
from frictiondamper_ros.signals.tone.report import ReportSettings, report
from frictiondamper_ros.signals.tone.residual import ResidualBuffers, ResidualTables, residual_spectrum
from frictiondamper_ros.signals.tone.results import DISPLACEMENT_ORDER, QUANTITIES, Quantity, ToneAnalysis
from frictiondamper_ros.signals.tone.screening import (
    checked_samples,
    require_int,
    require_positive_finite,
    unusable_window_reason,
)
from frictiondamper_ros.signals.tone.spectrum import (
    MIN_BAND_BINS,
    SpectrumBuffers,
    SpectrumGrid,
    hann_power_spectrum,
    measured_power,
    peak_frequency,
)
from frictiondamper_ros.signals.tone.tone_fit import NewtonConstants, ToneFit

#: Shortest window the estimator analyses [samples].
MIN_WINDOW = 64
#: [bins] a fit this close to a mode reaches its lobe and CFAR cells (31 + MODEL_BINS, with margin).
_NEAR_MODE_BINS = 64
_FLOATS = (np.dtype(np.float64), np.dtype(np.float32))
_FLOAT64 = _FLOATS[0]


class _ThreadBuffers(NamedTuple):
    """One thread's arrays for one window length."""

    moments: MomentBuffers
    spectrum: SpectrumBuffers
    residual: ResidualBuffers


class _FittedModes(NamedTuple):
    """The modes of a window, whether one collapsed onto another, and the peaks of the residual they leave."""

    modes: list[ToneFit]
    unresolved: bool
    peaks: list[int]  #: ``residual_spectrum``'s peaks after the modes


class _LengthTables:
    """Everything that depends only on the window length, and each thread's arrays for it."""

    def __init__(self, n: int, sample_rate: float, band: tuple[float, float], peak_ratio: float) -> None:
        self.grid = SpectrumGrid(n, sample_rate, band)
        self.basis = MomentBasis(n)
        self.residual = ResidualTables(self.grid, peak_ratio)
        self.newton = NewtonConstants.for_length(n)
        self._local = threading.local()

    def buffers(self) -> _ThreadBuffers:
        """This thread's arrays (created on first use)."""
        buffers = getattr(self._local, "buffers", None)
        if buffers is None:
            moments = MomentBuffers(self.basis)
            spectrum = SpectrumBuffers(self.grid, moments.centred)
            buffers = self._local.buffers = _ThreadBuffers(moments, spectrum, ResidualBuffers(self.residual, spectrum))
        return buffers


class ToneEstimator:
    """Estimate the squeal tone(s) of windows of wheel-vibration samples (``frictiondamper_ros.signals.tone``
    describes the method).

    Parameters
    ----------
    sample_rate : float
        Sample rate [Hz], > 0.
    quantity : {"acceleration", "velocity", "displacement"}
        What the samples measure, in m/s², m/s or m; sets the conversion to the displacement amplitude X0.
    band : (float, float)
        Search band [Hz] for the wheel modes; its upper edge is clipped to 3 bins below Nyquist and its lower edge
        to 3 bins above DC.
    max_tones : int
        Most wheel modes reported per window, ≥ 1.
    window_size : int or None
        Window length [samples], ≥ ``MIN_WINDOW``, which lets everything be precomputed; then shorter windows are
        invalid ("too short") and longer ones a ValueError. None accepts any length (tables are cached per length).
    clip_level : float or None
        Saturation level of the sensor [measured quantity], > 0: a run of ``clip_run`` samples with
        |x| ≥ clip_level makes the window invalid. Independently of it, a run of ``clip_run`` samples at the
        window's own maximum or minimum value (far from the mean) is treated as saturation.
    clip_run : int
        Run length [samples] that counts as saturation, ≥ 2.
    detection_threshold : float
        Lowest coherent SNR η·N [dB] at which a component is reported as a tone (default 15 dB: a noise-only window
        exceeds it about once in 10³–10⁴ windows).
    peak_threshold : float
        Lowest ratio [dB] of a residual spectral peak to its local (CFAR) noise mean for it to be a further mode
        candidate or a harmonic.
    max_harmonics : int
        Highest harmonic order checked, ≥ 1 (1 disables harmonic detection).

    Notes
    -----
    ``analyse`` keeps its work arrays per thread (allocated on a thread's first window of a given length), so one
    estimator may serve several threads.
    """

    def __init__(
        self,
        sample_rate: float,
        *,
        quantity: Quantity = "acceleration",
        band: tuple[float, float] = (400.0, 10_000.0),
        max_tones: int = 2,
        window_size: int | None = None,
        clip_level: float | None = None,
        clip_run: int = 3,
        detection_threshold: float = 15.0,
        peak_threshold: float = 14.0,
        max_harmonics: int = 10,
    ) -> None:
        self.sample_rate = require_positive_finite("sample_rate", sample_rate)
        if quantity not in QUANTITIES:
            raise ValueError(f"quantity must be one of {', '.join(QUANTITIES)}, got {quantity!r}")
        self.quantity: Quantity = quantity
        self.band = self._checked_band(band)
        self.max_tones = require_int("max_tones", max_tones, 1)
        self.window_size = None if window_size is None else require_int("window_size", window_size, MIN_WINDOW)
        self.clip_level = None if clip_level is None else require_positive_finite("clip_level", clip_level)
        self.clip_run = require_int("clip_run", clip_run, 2)
        self.max_harmonics = require_int("max_harmonics", max_harmonics, 1)
        for name, value in (("detection_threshold", detection_threshold), ("peak_threshold", peak_threshold)):
            if not math.isfinite(float(value)):
                raise ValueError(f"{name} must be a finite number [dB], got {value!r}")
        self.detection_threshold = float(detection_threshold)
        self.peak_threshold = float(peak_threshold)
        self._peak_ratio = 10.0 ** (self.peak_threshold / 10.0)
        self._report_settings = ReportSettings(self.sample_rate, DISPLACEMENT_ORDER[quantity],
                                               10.0 ** (self.detection_threshold / 10.0), 1.0 / self._peak_ratio)
        self._tables_by_length: dict[int, _LengthTables] = {}
        self._fixed_tables: _LengthTables | None = None
        if self.window_size is not None:
            tables = self._fixed_tables = self._tables(self.window_size)
            if not tables.grid.usable:
                raise ValueError(
                    f"band {self.band[0]:g}–{self.band[1]:g} Hz spans fewer than {MIN_BAND_BINS} usable bins of "
                    f"{tables.grid.bin_width:g} Hz with window_size = {self.window_size} at sample_rate = "
                    f"{self.sample_rate:g} Hz: widen the band or lengthen the window"
                )

    def _checked_band(self, band: tuple[float, float]) -> tuple[float, float]:
        """The search band [Hz] as floats, its top clipped to Nyquist, or a ValueError."""
        try:
            low, high = (float(edge) for edge in band)
        except (TypeError, ValueError):
            raise ValueError(f"band must be a pair (low, high) of frequencies [Hz], got {band!r}") from None
        nyquist = 0.5 * self.sample_rate
        if not (math.isfinite(low) and math.isfinite(high) and 0.0 <= low < high):
            raise ValueError(f"band must satisfy 0 <= low < high (finite, Hz), got {band!r}")
        if low >= nyquist:
            raise ValueError(f"band low edge must be below Nyquist = sample_rate / 2 = {nyquist:g} Hz, got {low:g}")
        return low, min(high, nyquist)

    def _tables(self, n: int) -> _LengthTables:
        """The tables for windows of ``n`` samples (the last eight lengths are cached)."""
        tables = self._tables_by_length.get(n)
        if tables is None:
            if len(self._tables_by_length) >= 8:
                self._tables_by_length.pop(next(iter(self._tables_by_length)))
            tables = self._tables_by_length[n] = _LengthTables(n, self.sample_rate, self.band, self._peak_ratio)
        return tables

    def search_bins(self, n: int) -> tuple[int, int]:
        """First and last bin of the search band for windows of ``n`` samples (after clipping)."""
        grid = self._tables(n).grid
        return grid.k_lo, grid.k_hi

    def _invalid(self, reason: str, n: int) -> ToneAnalysis:
        return ToneAnalysis.invalid(reason, self.sample_rate, n)

    def analyse(self, samples: np.ndarray) -> ToneAnalysis:
        """Analyse one window.

        Parameters
        ----------
        samples : ndarray
            1-D float32 or float64 samples in the measured quantity, oldest first.

        Returns
        -------
        ToneAnalysis
            Invalid (``valid=False``, no tones, a ``reason``) for NaN/Inf, constant or all-zero, saturated and too
            short windows.

        Raises
        ------
        ValueError
            For a non-float dtype, a non-1-D array, or more samples than ``window_size``.
        """
        x = samples
        if type(x) is np.ndarray and x.dtype is _FLOAT64 and x.ndim == 1 and x.size == self.window_size:
            tables = self._fixed_tables  # the usual window: float64, window_size samples, a usable band
        else:
            if type(x) is not np.ndarray or x.ndim != 1 or x.dtype not in _FLOATS or (
                    self.window_size is not None and x.size > self.window_size):
                x = checked_samples(samples, self.window_size)
            n = x.size
            required = self.window_size or MIN_WINDOW
            if n < required:
                return self._invalid(f"too short: {n} samples, need {required}", n)
            tables = self._fixed_tables if n == self.window_size else self._tables(n)
            if not tables.grid.usable:
                return self._invalid(
                    f"too short for the band: {n} samples give fewer than {MIN_BAND_BINS} bins in "
                    f"{self.band[0]:g}–{self.band[1]:g} Hz", n)
        buffers = tables.buffers()
        reason, energy = self._remove_mean(x, tables.grid, buffers.spectrum)
        if reason is not None:
            return self._invalid(reason, x.size)
        return self._analyse(tables, buffers, energy)

    def _remove_mean(self, x: np.ndarray, grid: SpectrumGrid, spectrum: SpectrumBuffers) -> tuple[str | None, float]:
        """Write the mean-removed window (float64) to ``spectrum.centred``; return why it is unusable (or None)
        and its energy Σ (x − x̄)² [measured quantity²]."""
        n = x.size
        double = x.dtype == _FLOAT64
        mean = (x.dot(grid.ones) if double else float(np.add.reduce(x, dtype=np.float64))) / n
        if not math.isfinite(mean):
            return self._screen(x) or "samples too large (sum overflows)", 0.0
        centred = spectrum.centred
        if double:
            np.subtract(x, mean, centred)
        else:  # in float64, not float32 (a Python float does not promote)
            np.subtract(x, mean, out=centred, dtype=np.float64)
        # Saturation needs equal consecutive samples: without any (the usual case for real, noisy data) only the
        # energy has to be checked, which NaN and Inf make non-finite. (Equal samples stay equal without the mean;
        # the converse can fail by rounding, which only costs the exact screen.)
        if self.clip_level is not None or np.count_nonzero(np.equal(spectrum.centred_next, spectrum.centred_previous,
                                                                    spectrum.equal)):
            reason = self._screen(x)
            if reason is not None:
                return reason, 0.0
        energy = float(centred.dot(centred))
        if not (math.isfinite(energy) and energy > 0.0):
            return self._screen(x) or ("constant window" if energy == 0.0 else
                                       "samples too large (energy overflows)"), 0.0
        return None, energy

    def _screen(self, x: np.ndarray) -> str | None:
        return unusable_window_reason(x, self.clip_level, self.clip_run)

    def _fit_modes(self, tables: _LengthTables, buffers: _ThreadBuffers) -> _FittedModes:
        """Seed and fit the strongest band peak, then further modes from the residual's peaks (each refit jointly)
        until ``max_tones``, no candidate, or a candidate collapsing onto a mode (then ``unresolved``)."""
        grid, basis, newton = tables.grid, tables.basis, tables.newton
        moment_buffers, spectrum, residual_buffers = buffers
        residual_power = spectrum.residual_power
        seed = peak_frequency(grid, residual_power, grid.s_lo + int(spectrum.band.argmax()))
        mode = ToneFit.at_seed(basis, moment_buffers, seed, grid.omega_lo, grid.omega_hi)
        tone_fit.refine_frequency(basis, moment_buffers, mode, (), newton)
        modes = [mode]
        peaks = residual_spectrum(grid, tables.residual, residual_buffers, spectrum, modes, measured=True)
        if not peaks:  # the usual case
            return _FittedModes(modes, False, peaks)
        power = measured_power(spectrum)
        unresolved = False
        while peaks and len(modes) < self.max_tones:
            candidate = components.next_mode_candidate(grid, power, residual_power, peaks, modes, self.max_harmonics)
            if candidate is None:
                break
            seed = peak_frequency(grid, residual_power, candidate)
            mode = ToneFit.at_seed(basis, moment_buffers, seed, grid.omega_lo, grid.omega_hi)
            tone_fit.refine_frequency(basis, moment_buffers, mode, modes, newton)
            modes.append(mode)
            tone_fit.sweep(basis, moment_buffers, modes, newton)
            collapsed = components.collapsed(modes, grid.bin_omega_step)
            if collapsed:  # the candidate was the skirt of a blend, not a separate mode
                modes.pop()
                unresolved = True
                tone_fit.sweep(basis, moment_buffers, modes, newton)
            tone_fit.joint_amplitudes(modes, grid.n)
            peaks = residual_spectrum(grid, tables.residual, residual_buffers, spectrum, modes)
            if collapsed:
                break
        return _FittedModes(modes, unresolved, peaks)

    def _analyse(self, tables: _LengthTables, buffers: _ThreadBuffers, energy: float) -> ToneAnalysis:
        grid, basis = tables.grid, tables.basis
        spectrum, threshold = buffers.spectrum, buffers.residual.threshold
        hann_power_spectrum(grid, spectrum)
        modes, unresolved, peaks = self._fit_modes(tables, buffers)
        # Other strong components leak into the modes' rectangular fit (a bias ∝ amplitude ratio / distance in bins,
        # tens of CRLB σ at high SNR for a harmonic at −18 dB): fit the significant harmonics, and any other peak
        # whose leakage matters, jointly with the modes. They are not reported as modes.
        fits, extras = modes, []
        if peaks:
            extras = components.further_components(grid, basis, buffers.moments, spectrum.residual_power, threshold,
                                                   peaks, modes, self.max_harmonics,
                                                   self._report_settings.inverse_peak_ratio)
            if extras:
                fits = modes + extras
                tone_fit.sweep(basis, buffers.moments, extras + modes, tables.newton, sweeps=2)
                tone_fit.joint_amplitudes(fits, grid.n)
                # From here on only the bins near a mode are read (its main lobe and CFAR cells, ±31 bins): the
                # fits whose ±MODEL_BINS-bin spectra reach them are enough.
                reach = _NEAR_MODE_BINS * grid.bin_omega_step
                near = [fit for fit in fits if any(abs(fit.omega - mode.omega) <= reach for mode in modes)]
                residual_spectrum(grid, tables.residual, buffers.residual, spectrum, near, peaks=False)
        fitted = sum(fit.energy for fit in fits) if len(fits) > 1 else fits[0].energy
        noise_var = max(energy - fitted, 0.0) / (grid.n - 1 - 3 * len(fits))
        floor = 1e-32 * energy / grid.n  # float64 rounding: keeps σ and the SNR finite for noiseless windows
        return report(grid, spectrum.squares, spectrum.residual_power, threshold, modes, extras, noise_var, floor,
                      unresolved, self._report_settings)


def estimate_tones(
    samples: np.ndarray,
    sample_rate: float,
    *,
    quantity: Quantity = "acceleration",
    band: tuple[float, float] = (400.0, 10_000.0),
    max_tones: int = 2,
) -> ToneAnalysis:
    """Analyse one window with a one-off :class:`ToneEstimator` (same parameters and result)."""
    return ToneEstimator(sample_rate, quantity=quantity, band=band, max_tones=max_tones).analyse(samples)
