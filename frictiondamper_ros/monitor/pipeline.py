"""The ROS-free squeal-monitor pipeline: chunks → windows → tone estimate → squeal decision → damper prediction.

One :class:`MonitorPipeline` owns the whole chain. The live node only converts messages to arrays and results to
messages; offline replay feeds the same object from a bag, so what replay tests prove holds live.

Time convention: a chunk's time is the instant its last sample was taken (a driver publishes a chunk when it is
complete); the time of a window is the instant of its last sample, derived from the time of the chunk that
completes it and the sample rate.
"""

from __future__ import annotations

import collections
import enum
import math
import statistics
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np

from frictiondamper_ros.monitor.config import MonitorConfig
from frictiondamper_ros.monitor.layout import Dimension, LayoutError, select_channel
from frictiondamper_ros.physics.dimensional import (
    DamperPrediction,
    Excitation,
    PredictionUncertainty,
    predict_with_uncertainty,
)
from frictiondamper_ros.signals import SquealDetector, StreamBuffer, Tone, ToneAnalysis, ToneEstimator

NANOSECONDS = 1_000_000_000
#: Chunk intervals whose median gives the observed sample rate (robust to a late or early chunk, unlike a ratio of
#: elapsed time to samples, which one 60 ms scheduling hiccup shifts by 6 % over a second).
RATE_CHECK_INTERVALS = 64
#: Intervals needed before the check speaks.
RATE_CHECK_MINIMUM = 32
_REAL_KINDS = frozenset("iuf")  # dtype kinds of real numbers: signed, unsigned, floating (not bool, complex)


class Level(enum.IntEnum):
    """Severity of a result, numerically equal to ``diagnostic_msgs/DiagnosticStatus`` levels."""

    OK = 0
    WARN = 1
    ERROR = 2


@dataclass
class Counters:
    """Running counts since the pipeline was created."""

    chunks_received: int = 0
    chunks_rejected: int = 0  # received but unusable (bad layout, NaN, too large, time going backwards)
    chunks_lost: int = 0  # never received: publication sequence numbers skipped in transport
    samples_received: int = 0
    gaps: int = 0
    stream_restarts: int = 0
    windows_analysed: int = 0
    windows_rejected: int = 0
    squeal_windows: int = 0

    def snapshot(self) -> Counters:
        return replace(self)


@dataclass(frozen=True)
class IngestedWindow:
    """A window the stream completed: its samples (oldest first) and the time of its last sample [ns]."""

    samples: np.ndarray
    stamp_ns: int


@dataclass(frozen=True)
class Ingested:
    """What one chunk did to the stream: a rejection (ERROR result of kind "chunk"), or the windows it completed."""

    rejection: MonitorResult | None
    windows: tuple[IngestedWindow, ...]


@dataclass(frozen=True)
class MonitorResult:
    """What the pipeline concludes about one window (or one rejected chunk, or one re-evaluation)."""

    kind: Literal["window", "chunk", "reconfigure"]
    stamp_ns: int  # end of the window / chunk [ns], in the stream's clock
    level: Level
    message: str
    squeal: bool = False
    analysis: ToneAnalysis | None = None
    tone: Tone | None = None  # the dominant wheel mode, when squeal is present
    prediction: DamperPrediction | None = None  # only with squeal and a valid model state
    uncertainty: PredictionUncertainty | None = None
    counters: Counters = field(default_factory=Counters)
    sequence_number: int | None = None  # publisher's sequence number of the chunk completing the window, if known

    @property
    def publishable(self) -> bool:
        """True when the numeric outputs (frequency, amplitude, energy, power, forces) can be published."""
        return self.squeal and self.prediction is not None and self.level != Level.ERROR

    def key_values(self) -> list[tuple[str, str]]:
        """The numbers behind this result as (key, value) strings, for ``/diagnostics`` and CSV summaries."""
        items: list[tuple[str, str]] = [("kind", self.kind), ("squeal", str(self.squeal).lower())]
        analysis = self.analysis
        if analysis is not None:
            items += [("tonality [dB]", f"{analysis.tonality:.6g}"), ("noise_std", f"{analysis.noise_std:.6g}"),
                      ("unresolved", str(analysis.unresolved).lower())]
            for index, tone in enumerate(analysis.tones):
                prefix = f"mode{index}."
                items += [
                    (prefix + "frequency [Hz]", f"{tone.frequency:.9g}"),
                    (prefix + "frequency_std [Hz]", f"{tone.frequency_std:.3g}"),
                    (prefix + "amplitude", f"{tone.amplitude:.9g}"),
                    (prefix + "amplitude_std", f"{tone.amplitude_std:.3g}"),
                    (prefix + "displacement_amplitude [m]", f"{tone.displacement_amplitude:.9g}"),
                    (prefix + "displacement_amplitude_std [m]", f"{tone.displacement_amplitude_std:.3g}"),
                    (prefix + "snr [dB]", f"{10.0 * math.log10(max(tone.snr, 1e-300)):.4g}"),
                ]
        p = self.prediction
        if p is not None:
            items += [
                ("regime", p.regime),
                ("normalized_friction", f"{p.f_s:.9g}"),
                ("frequency_ratio", f"{p.r:.9g}"),
                ("damping_ratio", f"{p.zeta:.6g}"),
                ("friction_ratio", f"{p.gamma:.6g}"),
                ("normalized_energy", f"{p.e_d:.9g}"),
                ("energy_per_cycle [J]", f"{p.energy_per_cycle:.9g}"),
                ("power [W]", f"{p.power:.9g}"),
                ("optimal_normal_force [N]", f"{p.optimal_normal_force:.9g}"),
                ("max_power [W]", f"{p.max_power:.9g}"),
                ("full_stick_normal_force [N]", f"{p.full_stick_normal_force:.9g}"),
            ]
            optional = [("sliding_onset_normal_force [N]", p.sliding_onset_normal_force),
                        ("sliding_branch_energy_per_cycle [J]", p.sliding_energy_per_cycle),
                        ("sliding_branch_power [W]", p.sliding_power)]
            items += [(key, f"{value:.9g}") for key, value in optional if value is not None]
        u = self.uncertainty
        if u is not None:
            items += [
                ("energy_per_cycle_std [J]", f"{u.energy_per_cycle:.3g}"),
                ("power_std [W]", f"{u.power:.3g}"),
                ("optimal_normal_force_std [N]", f"{u.optimal_normal_force:.3g}"),
                ("max_power_std [W]", f"{u.max_power:.3g}"),
            ]
        c = self.counters
        if self.sequence_number is not None:
            items.append(("sequence_number", str(self.sequence_number)))
        items += [
            ("chunks_received", str(c.chunks_received)),
            ("dropped_chunks", str(c.chunks_rejected + c.chunks_lost)),
            ("rejected_chunks", str(c.chunks_rejected)),
            ("lost_chunks", str(c.chunks_lost)),
            ("gaps", str(c.gaps)),
            ("stream_restarts", str(c.stream_restarts)),
            ("windows_analysed", str(c.windows_analysed)),
            ("windows_rejected", str(c.windows_rejected)),
        ]
        return items


class MonitorPipeline:
    """Streaming squeal analysis and ring-damper prediction, independent of ROS.

    Parameters
    ----------
    config : MonitorConfig
        Validated configuration; replace it live with :meth:`reconfigure`.
    """

    def __init__(self, config: MonitorConfig | None = None) -> None:
        self.counters = Counters()
        self._config = config or MonitorConfig()
        self._last_squeal: MonitorResult | None = None
        self._notes: list[str] = []  # events (gaps) to report with the next window
        self._last_sequence: int | None = None
        self._build_stream()
        self._detector = self._new_detector()

    @property
    def config(self) -> MonitorConfig:
        return self._config

    # -- set-up -----------------------------------------------------------------------------------------------
    def _build_stream(self) -> None:
        c = self._config
        self._estimator = ToneEstimator(
            c.sample_rate,
            quantity=c.measured_quantity,
            band=(c.band[0], min(c.band[1], 0.49 * c.sample_rate)),
            max_tones=c.max_tones,
            window_size=c.window_size,
        )
        self._buffer = StreamBuffer(c.window_size, c.hop)
        self._restart_stream(count=False)

    def _new_detector(self) -> SquealDetector:
        c = self._config
        return SquealDetector(on_threshold=c.on_threshold, off_threshold=c.off_threshold,
                              on_windows=c.on_windows, off_windows=c.off_windows)

    def _restart_stream(self, *, count: bool = True) -> None:
        """Forget buffered samples (after a gap, a rejected chunk or a stream-settings change)."""
        self._buffer.reset()
        self._last_chunk_ns: int | None = None
        self._seconds_per_sample: collections.deque[float] = collections.deque(maxlen=RATE_CHECK_INTERVALS)
        self._rate_mismatch: str | None = None
        if count:
            self.counters.stream_restarts += 1

    def reconfigure(self, config: MonitorConfig) -> MonitorResult | None:
        """Apply a new configuration at once.

        Stream settings (sample rate, quantity, channel, window, hop, band, tones) restart the stream; detection
        settings restart the squeal decision; a damper or normal-force change re-evaluates the model on the last
        squeal estimate, returned as a ``"reconfigure"`` result (None when there is no estimate to re-evaluate).
        """
        old, self._config = self._config, config
        if old.stream_settings() != config.stream_settings():
            self._build_stream()
            self.counters.stream_restarts += 1
            self._detector = self._new_detector()
            self._last_squeal = None
            return None
        if (old.on_threshold, old.off_threshold, old.on_windows, old.off_windows) != (
            config.on_threshold, config.off_threshold, config.on_windows, config.off_windows
        ):
            self._detector = self._new_detector()
        last = self._last_squeal
        if last is None or last.tone is None or (old.damper, old.normal_force) == (config.damper, config.normal_force):
            return None
        result = self._evaluate(last.tone, last.analysis, last.stamp_ns, kind="reconfigure")
        if result.publishable:
            self._last_squeal = result
        return result

    def use_normal_force(self, normal_force: float) -> None:
        """Evaluate the next windows at ``normal_force`` [N] (the actuator's applied force, when it is measured),
        without re-evaluating the last one; :meth:`reconfigure` puts its configuration's force back."""
        if isinstance(normal_force, bool) or not isinstance(normal_force, (int, float)) or not (
                math.isfinite(normal_force) and normal_force > 0.0):
            raise ValueError(f"normal_force must be in (0, inf) N, got {normal_force!r}")
        self._config = replace(self._config, normal_force=float(normal_force))

    # -- streaming --------------------------------------------------------------------------------------------
    def _reject_chunk(self, stamp_ns: int, message: str) -> Ingested:
        self.counters.chunks_rejected += 1
        self._restart_stream()
        self._detector.reset()
        return Ingested(MonitorResult("chunk", stamp_ns, Level.ERROR, message, counters=self.counters.snapshot()), ())

    def process_chunk(
        self,
        data: np.ndarray,
        chunk_time_ns: int,
        dims: tuple[Dimension, ...] | list[Dimension] = (),
        data_offset: int = 0,
        sequence_number: int | None = None,
    ) -> list[MonitorResult]:
        """Feed one chunk of consecutive samples; return a result for each window it completes.

        Parameters
        ----------
        data : ndarray
            The flat sample buffer (float32 or float64) of a ``Float32MultiArray``.
        chunk_time_ns : int
            Time of the chunk's last sample [ns] (source timestamp, or receive time as a fallback).
        dims, data_offset
            The message's layout (see :func:`~frictiondamper_ros.monitor.layout.select_channel`).
        sequence_number : int, optional
            The publisher's sequence number of the chunk (DDS ``publication_sequence_number``): a skipped number is
            a chunk lost in transport, which restarts the stream however well the chunk times hide it.

        A chunk that cannot be used (empty, wrong layout, too large, non-finite samples, time going backwards)
        yields one ERROR result of kind ``"chunk"`` and restarts the stream, so no window spans the bad data.
        """
        ingested = self._ingest(data, chunk_time_ns, dims, data_offset, sequence_number)
        if ingested.rejection is not None:
            return [ingested.rejection]
        results = []
        for window in ingested.windows:
            result = self._analyse(window.samples, window.stamp_ns, self._notes)
            results.append(result if sequence_number is None else replace(result, sequence_number=sequence_number))
            self._notes = []
        return results

    def _ingest(
        self,
        data: np.ndarray,
        chunk_time_ns: int,
        dims: tuple[Dimension, ...] | list[Dimension] = (),
        data_offset: int = 0,
        sequence_number: int | None = None,
    ) -> Ingested:
        """The stream stage of :meth:`process_chunk`: checks, gaps, buffering; the windows it completes."""
        c = self._config
        self.counters.chunks_received += 1
        self._check_sequence(sequence_number)
        data = np.asarray(data)
        if data.ndim != 1 or data.dtype.kind not in _REAL_KINDS:
            return self._reject_chunk(
                chunk_time_ns, f"chunk is not a flat array of real numbers (shape {data.shape}, dtype {data.dtype})")
        try:
            samples = select_channel(data, dims, data_offset, c.channel)
        except LayoutError as error:
            return self._reject_chunk(chunk_time_ns, f"wrong layout: {error}")
        if samples.size == 0:
            return self._reject_chunk(chunk_time_ns, "empty chunk")
        if samples.size > c.max_chunk_size:
            return self._reject_chunk(
                chunk_time_ns, f"chunk of {samples.size} samples exceeds max_chunk_size = {c.max_chunk_size}"
            )
        bad = samples.size - int(np.count_nonzero(np.isfinite(samples)))
        if bad:
            return self._reject_chunk(chunk_time_ns, f"chunk has {bad} non-finite sample(s) (NaN/Inf)")

        duration_ns = samples.size * NANOSECONDS / c.sample_rate
        if self._last_chunk_ns is not None:
            if chunk_time_ns < self._last_chunk_ns:
                return self._reject_chunk(chunk_time_ns, "chunk time went backwards: stream restarted")
            jump_ns = chunk_time_ns - self._last_chunk_ns - duration_ns
            if jump_ns > c.gap_tolerance * NANOSECONDS:
                self.counters.gaps += 1
                self._restart_stream()
                self._notes.append(f"gap of {jump_ns / 1e6:.1f} ms in the stream: restarted")
            else:
                self._check_rate(samples.size, chunk_time_ns - self._last_chunk_ns)
        self._last_chunk_ns = chunk_time_ns
        self.counters.samples_received += samples.size

        windows = self._buffer.push(samples)
        received = self._buffer.samples_received
        return Ingested(None, tuple(
            IngestedWindow(window.samples,
                           chunk_time_ns - round((received - window.end_index) * NANOSECONDS / c.sample_rate))
            for window in windows))

    def _check_sequence(self, sequence_number: int | None) -> None:
        last, self._last_sequence = self._last_sequence, sequence_number
        if sequence_number is None or last is None:
            return
        if sequence_number > last + 1:
            self.counters.chunks_lost += sequence_number - last - 1
            self._restart_stream()
            self._notes.append(f"{sequence_number - last - 1} chunk(s) lost in transport: stream restarted")
        elif sequence_number <= last:
            self._restart_stream()
            self._notes.append("publisher restarted or changed: stream restarted")

    def _check_rate(self, n_samples: int, interval_ns: int) -> None:
        """Compare the configured sample rate with the median rate of the last chunk intervals."""
        tolerance = self._config.sample_rate_tolerance
        if tolerance <= 0.0 or interval_ns <= 0:
            return
        self._seconds_per_sample.append(interval_ns / NANOSECONDS / n_samples)
        if len(self._seconds_per_sample) < RATE_CHECK_MINIMUM:
            return
        observed = 1.0 / statistics.median(self._seconds_per_sample)
        configured = self._config.sample_rate
        if abs(observed / configured - 1.0) > tolerance:
            self._rate_mismatch = (
                f"chunk times show {observed:.6g} samples/s but sample_rate = {configured:.6g} Hz "
                f"(tolerance {tolerance:.0%}): frequencies cannot be trusted"
            )
        else:
            self._rate_mismatch = None

    def _analyse(self, samples: np.ndarray, stamp_ns: int, notes: list[str]) -> MonitorResult:
        self.counters.windows_analysed += 1
        analysis = self._estimator.analyse(samples)
        prefix = "; ".join(notes) + ("; " if notes else "")
        if self._rate_mismatch is not None:
            self.counters.windows_rejected += 1
            self._detector.reset()
            return MonitorResult("window", stamp_ns, Level.ERROR, prefix + self._rate_mismatch, analysis=analysis,
                                 counters=self.counters.snapshot())
        if not analysis.valid:
            self.counters.windows_rejected += 1
            self._detector.update(analysis)
            return MonitorResult("window", stamp_ns, Level.ERROR, prefix + f"window rejected: {analysis.reason}",
                                 analysis=analysis, counters=self.counters.snapshot())
        squeal = self._detector.update(analysis)
        if not squeal or not analysis.tones:
            self._last_squeal = None
            message = "no squeal" if not analysis.tones else "tonal, below the squeal decision"
            return MonitorResult("window", stamp_ns, Level.OK, prefix + message, analysis=analysis,
                                 counters=self.counters.snapshot())
        self.counters.squeal_windows += 1
        result = self._evaluate(analysis.tones[0], analysis, stamp_ns, kind="window", prefix=prefix)
        self._last_squeal = result if result.publishable else None
        return result

    # -- model ------------------------------------------------------------------------------------------------
    def _evaluate(self, tone: Tone, analysis: ToneAnalysis | None, stamp_ns: int, *,
                  kind: Literal["window", "reconfigure"], prefix: str = "") -> MonitorResult:
        try:
            c = self._config
            prediction, uncertainty = predict_with_uncertainty(
                c.damper, Excitation(tone.frequency, tone.displacement_amplitude), c.normal_force,
                tone.frequency_std, tone.displacement_amplitude_std)
        except (ValueError, ArithmeticError) as error:
            return MonitorResult(kind, stamp_ns, Level.ERROR, prefix + f"squeal, but no valid model state: {error}",
                                 squeal=True, analysis=analysis, tone=tone, counters=self.counters.snapshot())
        numbers = (prediction.energy_per_cycle, prediction.power, prediction.optimal_normal_force,
                   prediction.max_power)
        if not all(math.isfinite(value) and value >= 0.0 for value in numbers):
            return MonitorResult(kind, stamp_ns, Level.ERROR, prefix + "squeal, but the model gave a non-finite result",
                                 squeal=True, analysis=analysis, tone=tone, counters=self.counters.snapshot())
        message = (f"squeal at {tone.frequency:.1f} Hz, {tone.displacement_amplitude * 1e6:.3g} um: "
                   f"{prediction.power:.4g} W dissipated ({prediction.regime}), "
                   f"optimum {prediction.optimal_normal_force:.4g} N")
        return MonitorResult(kind, stamp_ns, Level.WARN, prefix + message, squeal=True, analysis=analysis, tone=tone,
                             prediction=prediction, uncertainty=uncertainty, counters=self.counters.snapshot())
