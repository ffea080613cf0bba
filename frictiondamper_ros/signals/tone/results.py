"""The estimator's results: one ``Tone`` per wheel mode, one ``ToneAnalysis`` per window; the critical bandwidth.

Both are ``NamedTuple``s (immutable, named fields, ``_asdict``/``_replace``): one is built per window, and a
NamedTuple costs a fraction of a frozen dataclass's ``__init__`` there.
"""

from __future__ import annotations

import math
from typing import Literal, NamedTuple, get_args

Quantity = Literal["acceleration", "velocity", "displacement"]
QUANTITIES: tuple[str, ...] = get_args(Quantity)
#: Power of ω dividing the measured amplitude to give the displacement amplitude X0 = a/ω², v/ω or x.
DISPLACEMENT_ORDER = {"acceleration": 2, "velocity": 1, "displacement": 0}


class Tone(NamedTuple):
    """One tonal component (a wheel mode) of a window.

    Attributes
    ----------
    frequency : float
        Frequency [Hz].
    amplitude : float
        Peak amplitude in the measured quantity [m/s², m/s or m].
    displacement_amplitude : float
        Displacement amplitude X0 [m]: a/ω², v/ω or x with ω = 2π·frequency.
    phase : float
        Phase φ [rad] in (−π, π] of ``amplitude·cos(2π f t + φ)`` at the window's first sample.
    snr : float
        Per-sample SNR η = A²/(2σ²) [-] (linear), σ the local noise level at the tone (``noise_std``).
    frequency_std, amplitude_std : float
        1-σ Cramér–Rao bounds at the measured SNR [Hz] and [measured quantity].
    displacement_amplitude_std : float
        1-σ of X0 [m], propagated from the amplitude and (through ω) the frequency uncertainties.
    harmonics : tuple of float
        Frequencies [Hz] of significant peaks at integer multiples k·f (k ≥ 2, within the search band).
    noise_std : float
        Local noise σ at the tone's frequency, as the σ of equivalent white noise [measured quantity].
    tonality : float
        Tone-to-noise ratio of this tone [dB] (``frictiondamper_ros.signals.tone`` defines it).
    """

    frequency: float
    amplitude: float
    displacement_amplitude: float
    phase: float
    snr: float
    frequency_std: float
    amplitude_std: float
    displacement_amplitude_std: float
    harmonics: tuple[float, ...] = ()
    noise_std: float = math.nan
    tonality: float = math.nan

    @property
    def snr_db(self) -> float:
        """Per-sample SNR η in dB."""
        return 10.0 * math.log10(self.snr) if self.snr > 0.0 else -math.inf


class ToneAnalysis(NamedTuple):
    """The analysis of one window.

    Attributes
    ----------
    tones : tuple of Tone
        Wheel modes, largest amplitude first, at most ``max_tones``; harmonics are not modes. Empty when the window
        is invalid or holds no tone above the detection threshold.
    noise_std : float
        Broadband noise σ [measured quantity]: RMS of the residual after fitting the modes (NaN when invalid).
    tonality : float
        Tone-to-noise ratio of the strongest tonal candidate [dB]; computed even when that candidate is below the
        tone detection threshold; NaN when the window is invalid.
    valid : bool
        False when the window cannot be analysed (``reason`` says why).
    reason : str or None
        Why the window is invalid, or notes on a valid one (unresolved modes, no tone above threshold).
    unresolved : bool
        True when a second mode closer than the resolution was detected next to a reported one: that tone is then
        a blend of the two and should not be taken for a single mode.
    sample_rate : float
        Sample rate [Hz].
    window_size : int
        Samples in the window.
    """

    tones: tuple[Tone, ...]
    noise_std: float
    tonality: float
    valid: bool
    reason: str | None
    unresolved: bool
    sample_rate: float
    window_size: int

    @classmethod
    def invalid(cls, reason: str, sample_rate: float, window_size: int) -> ToneAnalysis:
        """The result for a window that cannot be analysed: no tones, NaN numbers, the reason."""
        return cls((), math.nan, math.nan, False, reason, False, sample_rate, window_size)


def critical_bandwidth(frequency: float) -> float:
    """Critical bandwidth around a frequency (Zwicker & Terhardt 1980, as used by ECMA-418-1).

    Parameters
    ----------
    frequency : float
        Centre frequency [Hz].

    Returns
    -------
    float
        Δf_c = 25 + 75 (1 + 1.4 (f/kHz)²)^0.69 [Hz].

    References
    ----------
    E. Zwicker and E. Terhardt, "Analytical expressions for critical-band rate and critical bandwidth as a function
    of frequency", J. Acoust. Soc. Am. 68 (1980) 1523–1525.
    """
    khz = frequency / 1000.0
    return 25.0 + 75.0 * (1.0 + 1.4 * khz * khz) ** 0.69
