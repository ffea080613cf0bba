"""SquealDetector: hysteresis on the tonality, and the estimator + detector on real windows."""

from __future__ import annotations

import math

import numpy as np
import pytest

from frictiondamper_ros.signals import SquealDetector, Tone, ToneAnalysis, ToneEstimator

FS = 51200.0
TONE = Tone(3000.0, 1.0, 2.8e-9, 0.0, 1e4, 1e-3, 1e-3, 1e-12)


def window(tonality, *, valid=True, tone=True):
    if not valid:
        return ToneAnalysis.invalid("test", FS, 2048)
    return ToneAnalysis((TONE,) if tone else (), 0.01, tonality, True, None, False, FS, 2048)


def run(detector, tonalities):
    return [detector.update(window(t)) for t in tonalities]


def test_needs_consecutive_loud_windows_to_start():
    detector = SquealDetector(on_threshold=15.0, off_threshold=10.0, on_windows=2, off_windows=3)
    assert run(detector, [20.0, 0.0, 20.0, 12.0, 20.0, 0.0]) == [False] * 6  # never two loud in a row
    assert run(detector, [20.0, 20.0]) == [False, True]
    assert detector.present


def test_one_quiet_window_does_not_end_squeal():
    detector = SquealDetector(on_threshold=15.0, off_threshold=10.0, on_windows=2, off_windows=3)
    run(detector, [20.0, 20.0])
    assert run(detector, [0.0, 20.0, 0.0, 0.0, 12.0, 0.0, 0.0]) == [True] * 7  # quiet runs of 1, 2, 2: held
    assert run(detector, [0.0]) == [False]  # third consecutive quiet window


def test_between_thresholds_holds_the_state_and_breaks_runs():
    detector = SquealDetector(on_threshold=15.0, off_threshold=10.0, on_windows=2, off_windows=2)
    assert run(detector, [12.0] * 5) == [False] * 5
    run(detector, [16.0, 16.0])
    assert run(detector, [12.0] * 5) == [True] * 5
    assert run(detector, [5.0, 12.0, 5.0]) == [True] * 3
    assert run(detector, [5.0]) == [False]


def test_invalid_and_toneless_windows_count_as_quiet():
    detector = SquealDetector(on_threshold=15.0, off_threshold=10.0, on_windows=1, off_windows=2)
    assert detector.update(window(30.0))
    assert detector.update(window(math.nan, valid=False))
    assert not detector.update(window(30.0, tone=False))
    assert not detector.update(window(math.nan))


def test_reset_forgets():
    detector = SquealDetector(on_threshold=15.0, off_threshold=10.0, on_windows=1, off_windows=5)
    detector.update(window(20.0))
    detector.reset()
    assert not detector.present
    assert run(detector, [0.0] * 4 + [20.0]) == [False] * 4 + [True]


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"on_threshold": 10.0, "off_threshold": 12.0}, "off_threshold must not exceed on_threshold"),
        ({"on_threshold": math.nan, "off_threshold": 1.0}, "on_threshold must be a finite number"),
        ({"on_threshold": 15.0, "off_threshold": 10.0, "on_windows": 0}, "on_windows must be an integer >= 1"),
        ({"on_threshold": 15.0, "off_threshold": 10.0, "off_windows": 1.5}, "off_windows"),
    ],
)
def test_bad_parameters_raise(kwargs, match):
    with pytest.raises(ValueError, match=match):
        SquealDetector(**kwargs)


def test_estimator_and_detector_on_noise_silence_impulse_and_squeal():
    n = 2048
    rng = np.random.default_rng(3)
    estimator = ToneEstimator(FS, window_size=n)
    detector = SquealDetector(on_threshold=15.0, off_threshold=10.0)
    t = np.arange(n) / FS
    impulse = np.zeros(n)
    impulse[1000] = 50.0
    quiet = [rng.standard_normal(n) for _ in range(20)] + [np.zeros(n), impulse, np.zeros(n)]
    assert not any(detector.update(estimator.analyse(x)) for x in quiet)
    # Squeal 20 dB above the noise per sample: tonality ≈ 20 + 10·log10(fs / (2·Δf_c)) ≈ 37 dB.
    loud = [10 * np.cos(2 * np.pi * 3150.0 * t + k) + rng.standard_normal(n) for k in range(4)]
    assert [detector.update(estimator.analyse(x)) for x in loud] == [False, True, True, True]
    # One noisy window in the squeal does not end it; three do.
    assert detector.update(estimator.analyse(rng.standard_normal(n)))
    assert detector.update(estimator.analyse(loud[0]))
    assert [detector.update(estimator.analyse(rng.standard_normal(n))) for _ in range(3)] == [True, True, False]
