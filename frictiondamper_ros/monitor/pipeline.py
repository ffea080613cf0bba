"""The ROS-free squeal-monitor pipeline: chunks → windows → tone estimate → squeal decision → damper prediction.

One :class:`MonitorPipeline` owns the whole chain. The live node only converts messages to arrays and results to
messages; offline replay feeds the same object from a bag, so what replay tests prove holds live.

Time convention: a chunk's time is the instant its last sample was taken (a driver publishes a chunk when it is
complete); the time of a window is the instant of its last sample, derived from the time of the chunk that
completes it and the sample rate.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Hashable
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np

from frictiondamper_ros.errors import FrictionDamperError
from frictiondamper_ros.monitor import record_keys as keys
from frictiondamper_ros.monitor.config import MonitorConfig, StreamParts
from frictiondamper_ros.monitor.layout import Dimension, LayoutError, select_channel
from frictiondamper_ros.physics.dimensional import (
    Damper,
    DamperPrediction,
    Excitation,
    PredictionUncertainty,
    damper_optimum_seeds,
    predict_with_uncertainty,
)
from frictiondamper_ros.signals import Tone, ToneAnalysis

NANOSECONDS = 1_000_000_000
#: A publisher counts as active on the topic this long after its last chunk [ns]: a chunk from another publisher
#: meanwhile means several sources are interleaved on one topic.
PUBLISHER_TIMEOUT_NS = NANOSECONDS
#: Publishers remembered for their sequence numbers (the least recently heard is forgotten first).
MAX_PUBLISHERS = 16
#: Without a publisher identity (rclpy's message info has no publisher GID), a chunk continues the publisher whose
#: last sequence number is the highest below its own and at most this many chunks back; otherwise it is another
#: publisher's. Larger losses look like a new publisher, which restarts the stream all the same.
SEQUENCE_CONTINUATION = 100
#: Physically possible displacement amplitude X0 of a squealing wheel [m]: below 1 pm no accelerometer resolves a
#: vibration (it is 6e-6 m/s^2 at 400 Hz), above 1 mm the wheel would be at 4e4 m/s^2 at 1 kHz. A tone outside is
#: an error (a broken or mis-scaled sensor, denormal samples), never a number.
MIN_DISPLACEMENT = 1.0e-12
MAX_DISPLACEMENT = 1.0e-3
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
    chunks_rejected: int = 0  # received but unusable (bad layout, NaN, too large, bad time, several publishers)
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
    """A window the stream completed: its samples (oldest first), the time of its last sample [ns], and why its
    timing cannot be trusted (None when it can)."""

    samples: np.ndarray
    stamp_ns: int
    timing_fault: str | None = None


@dataclass(frozen=True)
class Ingested:
    """What one chunk did to the stream: a rejection (ERROR result of kind "chunk"), or the windows it completed,
    after the stream's events (ERROR results of kind "stream": a gap, lost chunks, a new publisher)."""

    rejection: MonitorResult | None
    windows: tuple[IngestedWindow, ...]
    events: tuple[MonitorResult, ...] = ()

    def with_events(self, events: list[MonitorResult]) -> Ingested:
        return replace(self, events=tuple(events))


@dataclass(frozen=True)
class PublisherState:
    """What is known of one publisher on the topic: when its last chunk came [ns], its last sequence number."""

    last_time_ns: int
    last_sequence: int | None


@dataclass(frozen=True)
class MonitorResult:
    """What the pipeline concludes about one window (or one rejected chunk, or one re-evaluation)."""

    kind: Literal["window", "chunk", "stream", "reconfigure"]  # stream: a gap, lost chunks, a new publisher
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
        """The numbers behind this result as (key, value) strings, for ``/diagnostics`` and CSV summaries (keys:
        :mod:`~frictiondamper_ros.monitor.record_keys`)."""
        items: list[tuple[str, str]] = [(keys.KIND, self.kind), (keys.SQUEAL, str(self.squeal).lower())]
        analysis = self.analysis
        if analysis is not None:
            items += [(keys.TONALITY, f"{analysis.tonality:.6g}"), (keys.NOISE_STD, f"{analysis.noise_std:.6g}"),
                      (keys.UNRESOLVED, str(analysis.unresolved).lower())]
            for index, tone in enumerate(analysis.tones):
                items += [
                    (keys.mode_key(index, keys.FREQUENCY), f"{tone.frequency:.9g}"),
                    (keys.mode_key(index, keys.FREQUENCY_STD), f"{tone.frequency_std:.3g}"),
                    (keys.mode_key(index, keys.AMPLITUDE), f"{tone.amplitude:.9g}"),
                    (keys.mode_key(index, keys.AMPLITUDE_STD), f"{tone.amplitude_std:.3g}"),
                    (keys.mode_key(index, keys.DISPLACEMENT_AMPLITUDE), f"{tone.displacement_amplitude:.9g}"),
                    (keys.mode_key(index, keys.DISPLACEMENT_AMPLITUDE_STD), f"{tone.displacement_amplitude_std:.3g}"),
                    (keys.mode_key(index, keys.SNR), f"{10.0 * math.log10(max(tone.snr, 1e-300)):.4g}"),
                ]
        p = self.prediction
        if p is not None:
            items += [
                (keys.REGIME, p.regime),
                (keys.NORMALIZED_FRICTION, f"{p.f_s:.9g}"),
                (keys.FREQUENCY_RATIO, f"{p.r:.9g}"),
                (keys.DAMPING_RATIO, f"{p.zeta:.6g}"),
                (keys.FRICTION_RATIO, f"{p.gamma:.6g}"),
                (keys.NORMALIZED_ENERGY, f"{p.e_d:.9g}"),
                (keys.ENERGY_PER_CYCLE, f"{p.energy_per_cycle:.9g}"),
                (keys.POWER, f"{p.power:.9g}"),
                (keys.OPTIMAL_NORMAL_FORCE, f"{p.optimal_normal_force:.9g}"),
                (keys.MAX_POWER, f"{p.max_power:.9g}"),
                (keys.FULL_STICK_NORMAL_FORCE, f"{p.full_stick_normal_force:.9g}"),
            ]
            optional = [(keys.SLIDING_ONSET_NORMAL_FORCE, p.sliding_onset_normal_force),
                        (keys.SLIDING_ENERGY_PER_CYCLE, p.sliding_energy_per_cycle),
                        (keys.SLIDING_POWER, p.sliding_power)]
            items += [(key, f"{value:.9g}") for key, value in optional if value is not None]
        u = self.uncertainty
        if u is not None:
            items += [
                (keys.ENERGY_PER_CYCLE_STD, f"{u.energy_per_cycle:.3g}"),
                (keys.POWER_STD, f"{u.power:.3g}"),
                (keys.OPTIMAL_NORMAL_FORCE_STD, f"{u.optimal_normal_force:.3g}"),
                (keys.MAX_POWER_STD, f"{u.max_power:.3g}"),
            ]
        c = self.counters
        if self.sequence_number is not None:
            items.append((keys.SEQUENCE_NUMBER, str(self.sequence_number)))
        items += [
            (keys.CHUNKS_RECEIVED, str(c.chunks_received)),
            (keys.DROPPED_CHUNKS, str(c.chunks_rejected + c.chunks_lost)),
            (keys.REJECTED_CHUNKS, str(c.chunks_rejected)),
            (keys.LOST_CHUNKS, str(c.chunks_lost)),
            (keys.GAPS, str(c.gaps)),
            (keys.STREAM_RESTARTS, str(c.stream_restarts)),
            (keys.WINDOWS_ANALYSED, str(c.windows_analysed)),
            (keys.WINDOWS_REJECTED, str(c.windows_rejected)),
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
        self._optimum_seeds = damper_optimum_seeds(self._config.damper, self._config.band)  # a cold window's seeds
        self._last_squeal: MonitorResult | None = None
        self._publishers: dict[Hashable, PublisherState] = {}  # by publisher (GID), least recently heard first
        self._current_publisher: Hashable | None = None
        self._inferred_publishers = 0
        self._install(self._config.stream_parts())

    @property
    def config(self) -> MonitorConfig:
        return self._config

    # -- set-up -----------------------------------------------------------------------------------------------
    def _install(self, parts: StreamParts) -> None:
        self._estimator, self._buffer, self._detector, self._timeline = parts
        self._restart_stream(count=False)

    def _restart_stream(self, *, count: bool = True) -> None:
        """Forget buffered samples and the chunk timeline (after a gap, a rejected chunk or a settings change)."""
        self._buffer.reset()
        self._timeline.reset()
        self._last_chunk_ns: int | None = None
        self._clear_timing_verdicts()
        if count:
            self.counters.stream_restarts += 1

    def _clear_timing_verdicts(self) -> None:
        self._rate_mismatch: str | None = None  # the observed sample rate is off: every window is an error
        self._mistimed_until = 0  # stream index one past the last chunk whose time did not fit its sample count
        self._mistimed: str | None = None

    def reconfigure(self, config: MonitorConfig) -> MonitorResult | None:
        """Apply a new configuration at once, or raise ValueError and keep the previous one entirely.

        Stream settings (sample rate, quantity, channel, window, hop, band, tones) restart the stream; detection
        settings restart the squeal decision; timing settings restart the chunk-time checks (a verdict of the old
        ones does not outlive them); a damper or normal-force change re-evaluates the model on the last squeal
        estimate, returned as a ``"reconfigure"`` result (None when there is no estimate to re-evaluate).
        """
        old = self._config
        stream_changed = old.stream_settings() != config.stream_settings()
        # Everything new is built before anything is replaced: a configuration the parts refuse changes nothing.
        parts = config.stream_parts()
        self._optimum_seeds = damper_optimum_seeds(config.damper, config.band)  # cached: only a new damper costs
        self._config = config
        if stream_changed:
            self._install(parts)
            self.counters.stream_restarts += 1
            self._last_squeal = None
            return None
        if old.timing_settings() != config.timing_settings():
            self._timeline = parts.timeline
            self._last_chunk_ns = None
            self._clear_timing_verdicts()
        if old.detection_settings() != config.detection_settings():
            self._detector = parts.detector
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

    def use_damper(self, damper: Damper) -> None:
        """Evaluate the next windows with ``damper`` (a calibrated one), without re-evaluating the last one;
        :meth:`reconfigure` puts its configuration's damper back."""
        if not isinstance(damper, Damper):
            raise ValueError(f"damper must be a Damper, got {type(damper).__name__}")
        self._config = replace(self._config, damper=damper)

    # -- streaming --------------------------------------------------------------------------------------------
    def _reject_chunk(self, stamp_ns: int, message: str) -> Ingested:
        self.counters.chunks_rejected += 1
        self._restart_stream()
        self._detector.reset()
        return Ingested(MonitorResult("chunk", stamp_ns, Level.ERROR, message, counters=self.counters.snapshot()), ())

    def _stream_event(self, stamp_ns: int, message: str) -> MonitorResult:
        """An ERROR for what happened to the stream (a gap, lost chunks): the windows after it are clean."""
        return MonitorResult("stream", stamp_ns, Level.ERROR, message, counters=self.counters.snapshot())

    def process_chunk(
        self,
        data: np.ndarray,
        chunk_time_ns: int,
        dims: tuple[Dimension, ...] | list[Dimension] = (),
        data_offset: int = 0,
        sequence_number: int | None = None,
        publisher: Hashable | None = None,
    ) -> list[MonitorResult]:
        """Feed one chunk of consecutive samples; return the stream's events and a result for each window it
        completes.

        Parameters
        ----------
        data : ndarray
            The flat sample buffer (float32 or float64) of a ``Float32MultiArray``.
        chunk_time_ns : int
            Time of the chunk's last sample [ns] (source timestamp, or receive time as a fallback), > 0.
        dims, data_offset
            The message's layout (see :func:`~frictiondamper_ros.monitor.layout.select_channel`).
        sequence_number : int, optional
            The publisher's sequence number of the chunk (DDS ``publication_sequence_number``): a skipped number is
            a chunk lost in transport, which restarts the stream however well the chunk times hide it.
        publisher : hashable, optional
            Who published the chunk (the DDS publisher GID): sequence numbers are counted per publisher, and chunks
            of several publishers interleaved on one topic are rejected ("several publishers on vibration").

        A chunk that cannot be used (empty, wrong layout, too large, non-finite or out-of-range samples, a time that
        is zero or does not increase, another publisher's chunks interleaved) yields one ERROR result of kind
        ``"chunk"`` and restarts the stream, so no window spans the bad data. A gap or lost chunks yield an ERROR
        of kind ``"stream"`` and restart the stream. A chunk whose time does not fit its sample count makes every
        window it touches an ERROR.
        """
        ingested = self._ingest(data, chunk_time_ns, dims, data_offset, sequence_number, publisher)
        results = list(ingested.events)
        if ingested.rejection is not None:
            results.append(ingested.rejection)
        else:
            results += [self._analyse(window.samples, window.stamp_ns, window.timing_fault)
                        for window in ingested.windows]
        if sequence_number is None:
            return results
        return [replace(result, sequence_number=sequence_number) for result in results]

    def _ingest(
        self,
        data: np.ndarray,
        chunk_time_ns: int,
        dims: tuple[Dimension, ...] | list[Dimension] = (),
        data_offset: int = 0,
        sequence_number: int | None = None,
        publisher: Hashable | None = None,
    ) -> Ingested:
        """The stream stage of :meth:`process_chunk`: checks, gaps, buffering; the windows it completes."""
        c = self._config
        self.counters.chunks_received += 1
        events: list[MonitorResult] = []
        interleaved = self._check_source(publisher, sequence_number, chunk_time_ns, events)
        if interleaved is not None:
            return self._reject_chunk(chunk_time_ns, interleaved).with_events(events)
        data = np.asarray(data)
        if data.ndim != 1 or data.dtype.kind not in _REAL_KINDS:
            return self._reject_chunk(
                chunk_time_ns, f"chunk is not a flat array of real numbers (shape {data.shape}, dtype {data.dtype})"
            ).with_events(events)
        try:
            samples = select_channel(data, dims, data_offset, c.channel)
        except LayoutError as error:
            return self._reject_chunk(chunk_time_ns, f"wrong layout: {error}").with_events(events)
        problem = self._sample_problem(samples)
        if problem is None:
            problem = self._time_problem(chunk_time_ns)
        if problem is not None:
            return self._reject_chunk(chunk_time_ns, problem).with_events(events)

        if self._last_chunk_ns is not None:
            jump_ns = chunk_time_ns - self._last_chunk_ns - samples.size * NANOSECONDS / c.sample_rate
            if jump_ns > c.gap_tolerance * NANOSECONDS:
                self.counters.gaps += 1
                self._restart_stream()
                events.append(self._stream_event(chunk_time_ns, f"gap of {jump_ns / 1e6:.1f} ms in the stream: "
                                                                f"restarted"))
        self._last_chunk_ns = chunk_time_ns
        self._check_timeline(samples.size, chunk_time_ns)
        self.counters.samples_received += samples.size

        windows = self._buffer.push(samples)
        received = self._buffer.samples_received
        return Ingested(None, tuple(
            IngestedWindow(window.samples,
                           chunk_time_ns - round((received - window.end_index) * NANOSECONDS / c.sample_rate),
                           self._timing_fault(window.start_index))
            for window in windows), tuple(events))

    def _sample_problem(self, samples: np.ndarray) -> str | None:
        """Why a chunk's samples cannot be used (empty, too many, non-finite, beyond the sensor's range), or None."""
        c = self._config
        if samples.size == 0:
            return "empty chunk"
        if samples.size > c.max_chunk_size:
            return f"chunk of {samples.size} samples exceeds max_chunk_size = {c.max_chunk_size}"
        bad = samples.size - int(np.count_nonzero(np.isfinite(samples)))
        if bad:
            return f"chunk has {bad} non-finite sample(s) (NaN/Inf)"
        peak = float(np.max(np.abs(samples)))
        if peak > c.sensor_range:
            return (f"chunk has samples up to {peak:.3g}, beyond sensor_range = {c.sensor_range:g} "
                    f"({c.measured_quantity}): not a measurement")
        return None

    def _time_problem(self, chunk_time_ns: int) -> str | None:
        """Why a chunk's time cannot be used (none, or not after the previous chunk's), or None."""
        if chunk_time_ns <= 0:
            return "chunk has no time stamp (0): its samples cannot be placed in time"
        if self._last_chunk_ns is not None and chunk_time_ns <= self._last_chunk_ns:
            return (f"chunk time did not increase ({(chunk_time_ns - self._last_chunk_ns) / 1e6:+.3f} ms after the "
                    f"previous chunk's): stream restarted")
        return None

    def _check_timeline(self, n_samples: int, chunk_time_ns: int) -> None:
        """Check the chunk's time against the configured sample rate (off when sample_rate_tolerance is 0)."""
        if self._config.sample_rate_tolerance <= 0.0:
            self._rate_mismatch = None  # never a verdict that outlives its check
            return
        timeline = self._timeline
        check = timeline.observe(n_samples, chunk_time_ns)
        self._rate_mismatch = timeline.rate_mismatch(check)
        fault = timeline.time_mismatch(check)
        if fault is not None:
            self._mistimed_until = self._buffer.samples_received + n_samples
            self._mistimed = fault

    def _timing_fault(self, window_start: int) -> str | None:
        """Why the window starting at stream index ``window_start`` cannot be trusted in time, or None."""
        if self._rate_mismatch is not None:
            return self._rate_mismatch
        if window_start < self._mistimed_until:
            return self._mistimed
        return None

    def _check_source(self, publisher: Hashable | None, sequence_number: int | None, time_ns: int,
                      events: list[MonitorResult]) -> str | None:
        """Sequence numbers per publisher (losses), and one publisher at a time; why the chunk is rejected, or
        None."""
        if publisher is None and sequence_number is not None:
            publisher = self._publisher_by_sequence(sequence_number)
        state = self._publishers.pop(publisher, None)
        active = [other for key, other in self._publishers.items()
                  if key != publisher and time_ns - other.last_time_ns <= PUBLISHER_TIMEOUT_NS]
        self._publishers[publisher] = PublisherState(time_ns, sequence_number if sequence_number is not None
                                                     else (state.last_sequence if state else None))
        while len(self._publishers) > MAX_PUBLISHERS:
            self._publishers.pop(next(iter(self._publishers)))
        if active:
            return (f"several publishers on vibration ({len(active) + 1} within "
                    f"{PUBLISHER_TIMEOUT_NS / 1e9:g} s): chunks of interleaved sources are not one stream")
        if publisher != self._current_publisher:
            changed = self._current_publisher is not None
            self._current_publisher = publisher
            if changed:
                self._restart_stream()
                events.append(self._stream_event(time_ns, "publisher changed: stream restarted"))
                return None
        last = state.last_sequence if state is not None else None
        if sequence_number is None or last is None:
            return None
        if sequence_number > last + 1:
            lost = sequence_number - last - 1
            self.counters.chunks_lost += lost
            self._restart_stream()
            events.append(self._stream_event(time_ns, f"{lost} chunk(s) lost in transport: stream restarted"))
        elif sequence_number <= last:
            self._restart_stream()
            events.append(self._stream_event(time_ns, "publisher restarted (sequence number went back): stream "
                                                      "restarted"))
        return None

    def _publisher_by_sequence(self, sequence_number: int) -> Hashable:
        """The publisher a sequence number continues (see :data:`SEQUENCE_CONTINUATION`), or a new one."""
        continued = [(state.last_sequence, key) for key, state in self._publishers.items()
                     if state.last_sequence is not None
                     and 0 < sequence_number - state.last_sequence <= SEQUENCE_CONTINUATION + 1]
        if continued:
            return max(continued, key=lambda pair: pair[0])[1]
        self._inferred_publishers += 1
        return ("by sequence", self._inferred_publishers)

    def _analyse(self, samples: np.ndarray, stamp_ns: int, timing_fault: str | None) -> MonitorResult:
        self.counters.windows_analysed += 1
        analysis = self._estimator.analyse(samples)
        if timing_fault is not None:
            self.counters.windows_rejected += 1
            self._detector.reset()
            self._last_squeal = None
            return MonitorResult("window", stamp_ns, Level.ERROR, timing_fault, analysis=analysis,
                                 counters=self.counters.snapshot())
        if not analysis.valid:
            self.counters.windows_rejected += 1
            self._detector.update(analysis)
            return MonitorResult("window", stamp_ns, Level.ERROR, f"window rejected: {analysis.reason}",
                                 analysis=analysis, counters=self.counters.snapshot())
        squeal = self._detector.update(analysis)
        if not squeal or not analysis.tones:
            self._last_squeal = None
            message = "no squeal" if not analysis.tones else "tonal, below the squeal decision"
            return MonitorResult("window", stamp_ns, Level.OK, message, analysis=analysis,
                                 counters=self.counters.snapshot())
        self.counters.squeal_windows += 1
        result = self._evaluate(analysis.tones[0], analysis, stamp_ns, kind="window")
        self._last_squeal = result if result.publishable else None
        return result

    # -- model ------------------------------------------------------------------------------------------------
    def _evaluate(self, tone: Tone, analysis: ToneAnalysis | None, stamp_ns: int, *,
                  kind: Literal["window", "reconfigure"]) -> MonitorResult:
        x0 = tone.displacement_amplitude
        if not MIN_DISPLACEMENT <= x0 <= MAX_DISPLACEMENT:
            return MonitorResult(kind, stamp_ns, Level.ERROR,
                                 f"squeal, but its displacement amplitude {x0:.3g} m is not physically possible "
                                 f"(bounds {MIN_DISPLACEMENT:g} to {MAX_DISPLACEMENT:g} m): sensor or scaling fault",
                                 squeal=True, analysis=analysis, tone=tone, counters=self.counters.snapshot())
        try:
            c = self._config
            last = self._last_squeal  # a warm start along a squeal: its optimum is continued to this frequency
            prediction, uncertainty = predict_with_uncertainty(
                c.damper, Excitation(tone.frequency, tone.displacement_amplitude), c.normal_force,
                tone.frequency_std, tone.displacement_amplitude_std,
                previous=None if last is None else last.prediction, seeds=self._optimum_seeds)
        except FrictionDamperError as error:  # the model refused this excitation or found no state
            return MonitorResult(kind, stamp_ns, Level.ERROR, f"squeal, but no valid model state: {error}",
                                 squeal=True, analysis=analysis, tone=tone, counters=self.counters.snapshot())
        numbers = (prediction.energy_per_cycle, prediction.power, prediction.optimal_normal_force,
                   prediction.max_power)
        if not all(math.isfinite(value) and value >= 0.0 for value in numbers):
            return MonitorResult(kind, stamp_ns, Level.ERROR, "squeal, but the model gave a non-finite result",
                                 squeal=True, analysis=analysis, tone=tone, counters=self.counters.snapshot())
        message = (f"squeal at {tone.frequency:.1f} Hz, {tone.displacement_amplitude * 1e6:.3g} um: "
                   f"{prediction.power:.4g} W dissipated ({prediction.regime}), "
                   f"optimum {prediction.optimal_normal_force:.4g} N")
        return MonitorResult(kind, stamp_ns, Level.WARN, message, squeal=True, analysis=analysis, tone=tone,
                             prediction=prediction, uncertainty=uncertainty, counters=self.counters.snapshot())
