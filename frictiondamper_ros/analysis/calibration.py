"""Offline calibration of recordings: their windows through the monitor pipeline, then the identification.

:func:`calibration_series` feeds each recording's ``/vibration`` chunks, in log-time order with its
``/damper/applied_normal_force`` messages (the force the windows are evaluated at; ``damper.normal_force`` where the
recording has none), through :class:`~frictiondamper_ros.monitor.MonitorPipeline`, and keeps per window the
dominant tone's displacement amplitude with its CRLB σ, its frequency and the applied force. Windows are flagged
(kept out of the fit, and reported) when a chunk they span is clipped (many samples at the chunk's extreme value:
a saturating accelerometer) or when a second tone within 10 dB of the first makes the amplitude beat.
Several recordings are joined on their log time.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from frictiondamper_ros.analysis.recording import vibration_topic
from frictiondamper_ros.bag.cdr import decode_float32_multi_array, decode_float64
from frictiondamper_ros.bag.reader import BagError, BagReader
from frictiondamper_ros.monitor import MonitorConfig, MonitorPipeline
from frictiondamper_ros.monitor.layout import select_channel
from frictiondamper_ros.monitor.topics import APPLIED_NORMAL_FORCE_TOPIC, VIBRATION_TOPIC
from frictiondamper_ros.physics.coupled import Calibration, KnownParameters, WindowSeries, identify

__all__ = ["BEATING", "CLIPPED", "RecordingCalibration", "calibrate_recordings", "calibration_series"]

CLIPPED = "saturating sensor: samples clipped at the chunk's extreme value"
BEATING = "two modes beating: a second tone within 10 dB of the first"
#: A chunk is clipped when at least this many samples sit within 1e-4 of its largest magnitude.
_CLIPPED_SAMPLES = 4
#: A second tone above this amplitude ratio to the first beats with it.
_BEATING_RATIO = 10.0 ** (-10.0 / 20.0)


@dataclass(frozen=True)
class RecordingCalibration:
    """The identification of some recordings, and the series it was made from (times from the first's start)."""

    bags: tuple[Path, ...]
    series: WindowSeries
    calibration: Calibration
    force_from_topic: bool


def _clipped(samples: np.ndarray) -> bool:
    magnitude = np.abs(samples)
    peak = float(magnitude.max()) if magnitude.size else 0.0
    return peak > 0.0 and int(np.count_nonzero(magnitude >= peak * (1.0 - 1e-4))) >= _CLIPPED_SAMPLES


def _window_flag(result, clipped_recently: bool) -> str:
    if clipped_recently:
        return CLIPPED
    tones = result.analysis.tones
    if len(tones) > 1 and tones[1].amplitude > _BEATING_RATIO * tones[0].amplitude:
        return BEATING
    return ""


def _stored(reader: BagReader, topic: str) -> str | None:
    other = topic[1:] if topic.startswith("/") else "/" + topic
    return next((name for name in (topic, other) if name in reader.topics), None)


def _windows_of(bag: Path, config: MonitorConfig, origin_ns: int | None, rows: list) -> tuple[int, bool]:
    """Append (time [s], X, σ, f, N, flag) per analysed tonal window of one recording; (its origin, force seen)."""
    pipeline = MonitorPipeline(config)
    force, force_seen = config.normal_force, False
    chunk_window = max(1, -(-config.window_size // 1024) + 1)
    recent: deque[bool] = deque(maxlen=chunk_window)
    with BagReader(bag) as reader:
        vibration = vibration_topic(reader, VIBRATION_TOPIC)
        applied = _stored(reader, APPLIED_NORMAL_FORCE_TOPIC)
        origin_ns = reader.start_time_ns if origin_ns is None else origin_ns
        topics = [vibration] + ([applied] if applied else [])
        for item in reader.messages(topics=topics, deserialize=False):
            if item.topic == applied:
                value = decode_float64(item.data)
                if np.isfinite(value) and value > 0.0:
                    force, force_seen = value, True
                    pipeline.use_normal_force(value)
                continue
            chunk = decode_float32_multi_array(item.data)
            try:
                recent.append(_clipped(select_channel(chunk.data, chunk.dims, chunk.data_offset, config.channel)))
            except ValueError:
                recent.append(False)
            for result in pipeline.process_chunk(chunk.data, item.publish_time_ns, chunk.dims, chunk.data_offset):
                analysis = result.analysis
                if result.kind != "window" or analysis is None or not analysis.valid or not analysis.tones:
                    continue
                tone = analysis.tones[0]
                centre = (result.stamp_ns - origin_ns) / 1e9 - 0.5 * config.window_size / config.sample_rate
                rows.append((centre, tone.displacement_amplitude, tone.displacement_amplitude_std, tone.frequency,
                             force, _window_flag(result, any(recent))))
    return origin_ns, force_seen


def calibration_series(bags: Sequence[str | Path], config: MonitorConfig) -> tuple[WindowSeries, bool]:
    """The per-window series of the recordings (module docstring), and whether any had the applied-force topic.

    Raises BagError (or its subclasses) for a recording that cannot be read or has nothing to analyse.
    """
    rows: list = []
    origin, force_seen = None, False
    for bag in bags:
        origin, seen = _windows_of(Path(bag), config, origin, rows)
        force_seen |= seen
    rows.sort(key=lambda row: row[0])
    columns = list(zip(*rows, strict=True)) if rows else [()] * 6
    arrays = [np.asarray(c, dtype=float) for c in columns[:5]]
    return WindowSeries(*arrays, config.window_size / config.sample_rate, tuple(columns[5])), force_seen


def calibrate_recordings(bags: Sequence[str | Path], config: MonitorConfig,
                         known: KnownParameters) -> RecordingCalibration:
    """:func:`calibration_series`, then :func:`~frictiondamper_ros.physics.coupled.identify`."""
    if not bags:
        raise BagError("no recording to calibrate")
    series, force_seen = calibration_series(bags, config)
    return RecordingCalibration(tuple(Path(b) for b in bags), series, identify(series, known), force_seen)
