"""Signal processing: squeal tone estimation at the Cramér–Rao bound, squeal detection, streaming windows. No ROS.

``ToneEstimator`` / ``estimate_tones`` measure the wheel modes of a window (frequency, amplitude, X0, phase, SNR and
CRLB uncertainties, harmonics); ``SquealDetector`` decides squeal with hysteresis on the tonality (tone-to-noise
ratio, dB); ``StreamBuffer`` cuts a chunked stream into windows.
"""

from frictiondamper_ros.signals.detection import SquealDetector
from frictiondamper_ros.signals.stream import ChunkTimeline, StreamBuffer, TimelineCheck, Window
from frictiondamper_ros.signals.tone import (
    MIN_WINDOW,
    QUANTITIES,
    Quantity,
    Tone,
    ToneAnalysis,
    ToneEstimator,
    critical_bandwidth,
    estimate_tones,
)

__all__ = [
    "MIN_WINDOW",
    "QUANTITIES",
    "ChunkTimeline",
    "Quantity",
    "SquealDetector",
    "StreamBuffer",
    "TimelineCheck",
    "Tone",
    "ToneAnalysis",
    "ToneEstimator",
    "Window",
    "critical_bandwidth",
    "estimate_tones",
]
