"""Squeal decision with hysteresis over consecutive windows.

A window is *loud* when it is valid, reports at least one tone and its tonality (the tone-to-noise ratio of
:class:`~frictiondamper_ros.signals.tone.ToneAnalysis`, in dB) is at or above ``on_threshold``; it is *quiet* when
it is invalid, reports no tone, or its tonality is below ``off_threshold``; in between it is neither and changes
nothing. Squeal starts after ``on_windows`` consecutive loud windows and ends after ``off_windows`` consecutive quiet
ones, so one noisy window never toggles the decision. ECMA-418-1 calls a tone prominent from a tone-to-noise ratio
of about 8 dB (at 1 kHz and above); thresholds of 15 dB on / 10 dB off keep well clear of broadband noise, whose
tonality stays near 0 dB or below.
"""

from __future__ import annotations

import math

from frictiondamper_ros.signals.tone import ToneAnalysis


class SquealDetector:
    """Hysteresis on the tonality of consecutive windows.

    Parameters
    ----------
    on_threshold : float
        Tonality [dB] at or above which a window counts as loud.
    off_threshold : float
        Tonality [dB] below which a window counts as quiet; ≤ ``on_threshold``.
    on_windows : int
        Consecutive loud windows that start squeal, ≥ 1.
    off_windows : int
        Consecutive quiet windows that end squeal, ≥ 1.
    """

    def __init__(self, *, on_threshold: float, off_threshold: float, on_windows: int = 2, off_windows: int = 3) -> None:
        for name, value in (("on_threshold", on_threshold), ("off_threshold", off_threshold)):
            if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
                raise ValueError(f"{name} must be a finite number [dB], got {value!r}")
        if off_threshold > on_threshold:
            raise ValueError(f"off_threshold must not exceed on_threshold = {on_threshold:g}, got {off_threshold:g}")
        for name, value in (("on_windows", on_windows), ("off_windows", off_windows)):
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
        self.on_threshold = float(on_threshold)
        self.off_threshold = float(off_threshold)
        self.on_windows = on_windows
        self.off_windows = off_windows
        self.reset()

    def reset(self) -> None:
        """Forget the history: no squeal, no counted windows."""
        self._present = False
        self._loud = 0
        self._quiet = 0

    @property
    def present(self) -> bool:
        """Whether squeal is present after the last window."""
        return self._present

    def update(self, analysis: ToneAnalysis) -> bool:
        """Take one window's analysis into account; return whether squeal is present after it."""
        tonality = analysis.tonality
        if not analysis.valid or not analysis.tones or not tonality >= self.off_threshold:  # NaN counts as quiet
            self._loud = 0
            self._quiet += 1
        elif tonality >= self.on_threshold:
            self._quiet = 0
            self._loud += 1
        else:  # between the thresholds: neither loud nor quiet
            self._loud = 0
            self._quiet = 0
        if not self._present and self._loud >= self.on_windows:
            self._present = True
        elif self._present and self._quiet >= self.off_windows:
            self._present = False
        return self._present
