"""The report: fitted modes become ``Tone`` results (units, phase, bounds) and one ``ToneAnalysis`` per window.

A mode is reported when its coherent evidence η·N reaches ``detection_threshold``. Two modes closer than about two
bins cannot be separated: a fit that wandered from its seed, or a residual in the main lobe far above noise (and
above −20 dB of the tone), marks the window unresolved.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from frictiondamper_ros.signals.tone.results import Tone, ToneAnalysis
from frictiondamper_ros.signals.tone.spectrum import SpectrumGrid
from frictiondamper_ros.signals.tone.tone_fit import ToneFit
from frictiondamper_ros.signals.tone.tone_uncertainty import LOBE_BINS, ToneEvidence, cramer_rao_bounds, tone_evidence

#: Main-lobe residual over its noise expectation that marks a second mode,
_UNRESOLVED_RATIO = 10.0
#: and over the tone's peak-bin power (−20 dB): slow AM/FM leaves less, a second mode more.
_UNRESOLVED_FLOOR = 1e-2


class ReportSettings(NamedTuple):
    """What the report needs of the estimator's parameters."""

    sample_rate: float  #: [Hz]
    displacement_order: int  #: power of ω dividing the amplitude to give X0
    min_coherent_snr: float  #: ``detection_threshold``, linear
    inverse_peak_ratio: float  #: 1 / ``peak_threshold``, linear


def _blended(fit: ToneFit, residual_power: np.ndarray, index: int, evidence: ToneEvidence) -> bool:
    """True when the fit wandered, or the residual in its main lobe is far above noise and the −20 dB floor."""
    if fit.wandered:
        return True
    residual_lobe = sum(residual_power[index - LOBE_BINS : index + LOBE_BINS + 1].tolist())
    return (residual_lobe > _UNRESOLVED_RATIO * (2 * LOBE_BINS + 1) * evidence.noise_mean
            and residual_lobe > _UNRESOLVED_FLOOR * evidence.peak_power)


def _tone(grid: SpectrumGrid, fit: ToneFit, evidence: ToneEvidence, harmonics: tuple[float, ...],
          settings: ReportSettings) -> Tone:
    """The ``Tone`` of a fitted mode: frequency [Hz], amplitude, X0, phase at the first sample, CRLB σ."""
    hertz = settings.sample_rate / (2.0 * math.pi)
    n = grid.n
    amplitude = math.sqrt(fit.a * fit.a + fit.b * fit.b)
    frequency = fit.omega * hertz
    omega_std, amplitude_std = cramer_rao_bounds(evidence.snr, evidence.noise_var, n)
    frequency_std = omega_std * hertz
    order = settings.displacement_order
    displacement = amplitude / (2.0 * math.pi * frequency) ** order
    relative = math.hypot(amplitude_std / amplitude, order * frequency_std / frequency)
    phase = math.remainder(math.atan2(-fit.b, fit.a) - fit.omega * grid.centre, 2.0 * math.pi)
    if phase <= -math.pi:
        phase += 2.0 * math.pi
    return Tone(frequency, amplitude, displacement, phase, evidence.snr, frequency_std, amplitude_std,
                displacement * relative, harmonics, math.sqrt(evidence.noise_var), evidence.tonality)


def report(grid: SpectrumGrid, squares: np.ndarray, residual_power: np.ndarray, threshold: np.ndarray,
           modes: list[ToneFit], harmonics: list[ToneFit], noise_var: float, floor: float, unresolved: bool,
           settings: ReportSettings) -> ToneAnalysis:
    """The analysis of a valid window from its fitted modes.

    Parameters
    ----------
    grid : SpectrumGrid
        The window's bins.
    squares, residual_power, threshold : ndarray
        Measured Hann spectrum (squared parts, interleaved), final residual power, and its CFAR threshold.
    modes : list of ToneFit
        The fitted modes.
    harmonics : list of ToneFit
        The further fitted components; those with a ``parent`` are listed with it as harmonics.
    noise_var : float
        Broadband residual variance [measured quantity²]; ``floor`` its lowest value.
    unresolved : bool
        Whether a further mode already collapsed onto a reported one.
    settings : ReportSettings
        The estimator's parameters.

    Returns
    -------
    ToneAnalysis
        Modes above the detection threshold, largest amplitude first; tonality of the strongest candidate.
    """
    hertz = settings.sample_rate / (2.0 * math.pi)
    tones: list[Tone] = []
    best_tonality = -math.inf
    for fit in modes:
        index = min(max(round(fit.omega * grid.bins_per_radian) - grid.e_lo, grid.s_lo), grid.s_hi)
        evidence = tone_evidence(grid, squares, threshold, index, fit.a * fit.a + fit.b * fit.b, fit.omega * hertz,
                                 settings.inverse_peak_ratio, 0.5 * settings.sample_rate, floor)
        if evidence.tonality > best_tonality:
            best_tonality = evidence.tonality
        if evidence.evidence * grid.n < settings.min_coherent_snr:
            continue
        unresolved = unresolved or _blended(fit, residual_power, index, evidence)
        own = tuple(h.omega * hertz for h in harmonics if h.parent is fit) if harmonics else ()
        tones.append(_tone(grid, fit, evidence, own, settings))
    if len(tones) > 1:
        tones.sort(key=lambda tone: -tone.amplitude)
    reason = None
    if not tones:
        reason = "no tone above the detection threshold"
        unresolved = False
    elif unresolved:
        reason = (f"unresolved: a second mode closer than the resolution ({grid.bin_width:.3g} Hz) blends into "
                  "a reported tone")
    return ToneAnalysis(tuple(tones), math.sqrt(max(noise_var, floor)), best_tonality, True, reason, unresolved,
                        settings.sample_rate, grid.n)
