"""Synthesize wheel axial acceleration for a :class:`~frictiondamper_ros.scenario.spec.Scenario` and write a bag.

Signal [m/s²], sample ``n`` at ``t_n = n / sample_rate``::

    a(t_n) = sum over modes  A(t_n) [sin φ(t_n) + sum_h r_h sin(h φ(t_n))]  +  rolling(t_n)  +  sensor(t_n)
    φ(t_n) = 2π sum_{k<n} f(t_k) / sample_rate

The phase integrates the instantaneous frequency sample by sample over the whole recording, so it is continuous
across chunks, segments and dropouts. Harmonics at or above the Nyquist frequency are left out. ``rolling`` is
white Gaussian noise through a Butterworth low-pass, scaled to the segment's RMS level; ``sensor`` is white
Gaussian noise. The random numbers come from ``numpy.random.default_rng(seed)`` only; nothing reads the clock, so
a scenario and a seed give the same bag byte for byte.

The bag (see :func:`write_bag`):

- ``/vibration`` (``std_msgs/msg/Float32MultiArray``): ``chunk_samples`` samples [m/s², float32] per message,
  layout one dimension labelled ``layout_label`` (size = stride = chunk_samples). Publish time (the source
  timestamp) = log time = the time of the chunk's LAST sample, as for a driver that publishes a chunk when it is
  complete; this is the pipeline's time convention (:mod:`frictiondamper_ros.monitor.pipeline`).
- ground truth, one message per chunk on each topic, log time = the chunk's log time (so a truth message sits
  next to its chunk), publish time = the time of the chunk's CENTRE ``first + (chunk_samples - 1) / 2 /
  sample_rate``, where the values hold:

  - ``/truth/frequency`` (Float64) [Hz]: frequency of the strongest mode present, NaN when none is;
  - ``/truth/amplitude`` (Float64) [m/s²]: its fundamental acceleration amplitude (0 when none);
  - ``/truth/displacement_amplitude`` (Float64) [m]: amplitude / (2π frequency)² (0 when none);
  - ``/truth/squeal`` (Bool): some mode has amplitude >= ``squeal_threshold``;
  - ``/truth/modes/<name>/frequency`` and ``.../amplitude`` (Float64) for every mode (NaN and 0 where absent).

- A dropout segment drops every chunk whose first sample falls in it, vibration and truth alike: a real gap in
  the chunk times (the signal, and its phase, go on underneath).
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path

import numpy as np
from scipy import signal

from frictiondamper_ros.bag import cdr
from frictiondamper_ros.bag.writer import BagWriter
from frictiondamper_ros.monitor.recorded_parameters import RecordedParameters
from frictiondamper_ros.scenario.spec import Scenario

__all__ = ["ChunkTruth", "SimulationSummary", "Synthesis", "mode_states", "simulate", "stream_chunks", "synthesize",
           "write_bag"]

FLOAT32_MULTI_ARRAY = "std_msgs/msg/Float32MultiArray"
FLOAT64 = "std_msgs/msg/Float64"
BOOL = "std_msgs/msg/Bool"
_WARM_UP_SAMPLES = 8192  # discarded start of the filtered rolling noise (filter transient)


@dataclass(frozen=True)
class ChunkTruth:
    """Ground truth of one chunk, evaluated at its centre.

    Attributes
    ----------
    index : int
        Chunk number (0 = first chunk of the scenario, dropped ones included).
    first_sample_time_ns, last_sample_time_ns, centre_time_ns : int
        Times of the first and last samples and of the centre [ns since the epoch]; the chunk's log and publish
        time in the bag is ``last_sample_time_ns``.
    dropped : bool
        Lost in a dropout (not in the bag).
    frequency : float
        Strongest mode's frequency [Hz]; NaN without modes.
    amplitude : float
        Its fundamental acceleration amplitude [m/s²].
    displacement_amplitude : float
        ``amplitude / (2π frequency)²`` [m].
    squeal : bool
        Some mode at or above the scenario's squeal threshold.
    mode_frequencies, mode_amplitudes : tuple of float
        Per mode, in scenario order [Hz], [m/s²] (NaN, 0 where the mode is absent).
    """

    index: int
    first_sample_time_ns: int
    last_sample_time_ns: int
    centre_time_ns: int
    dropped: bool
    frequency: float
    amplitude: float
    displacement_amplitude: float
    squeal: bool
    mode_frequencies: tuple[float, ...]
    mode_amplitudes: tuple[float, ...]


@dataclass(frozen=True)
class Synthesis:
    """A synthesized scenario: every sample (dropped chunks included) and the truth of every chunk."""

    scenario: Scenario
    seed: int
    acceleration: np.ndarray = field(repr=False)  # float32 [m/s²]
    chunks: tuple[ChunkTruth, ...] = field(repr=False)

    def chunk(self, index: int) -> np.ndarray:
        """Samples of chunk ``index`` [m/s²]."""
        size = self.scenario.chunk_samples
        return self.acceleration[index * size:(index + 1) * size]


@dataclass(frozen=True)
class SimulationSummary:
    """What :func:`write_bag` wrote."""

    path: str
    chunks_written: int
    chunks_dropped: int
    duration_s: float
    message_count: int
    size_bytes: int


def sample_time_ns(scenario: Scenario, sample: float) -> int:
    """Time of (possibly fractional) sample position ``sample`` [ns since the epoch], exact to the nanosecond."""
    return scenario.start_time_ns + round(Fraction(sample) * 1_000_000_000 / Fraction(scenario.sample_rate))


def _segment_index(scenario: Scenario, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    starts = np.concatenate([[0.0], np.cumsum([s.duration for s in scenario.segments])[:-1]])
    index = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(starts) - 1)
    return index, starts


def mode_states(scenario: Scenario, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per mode, at times ``t`` [s from the first sample]: frequency [Hz], amplitude [m/s²], present (bool).

    Returns arrays of shape ``(modes, len(t))``. Where a mode is absent its frequency is held at the nearest
    segment where it is present (the phase keeps integrating) and its amplitude is 0.
    """
    t = np.asarray(t, dtype=float)
    index, starts = _segment_index(scenario, t)
    shape = (len(scenario.modes), t.size)
    frequency, amplitude, present = np.zeros(shape), np.zeros(shape), np.zeros(shape, dtype=bool)
    for m, mode in enumerate(scenario.modes):
        # Frequency held over segments without the mode: the last one before, else the first one after.
        held: list[float | None] = [None] * len(scenario.segments)
        last = None
        for s, segment in enumerate(scenario.segments):
            if mode.name in segment.modes:
                last = segment.modes[mode.name].frequency.end
            held[s] = last
        following = None
        for s in reversed(range(len(scenario.segments))):
            segment = scenario.segments[s]
            if mode.name in segment.modes:
                following = segment.modes[mode.name].frequency.start
            if held[s] is None:
                held[s] = following
        for s, segment in enumerate(scenario.segments):
            mask = index == s
            if not mask.any():
                continue
            local = t[mask] - starts[s]
            fraction = np.clip(local / segment.duration, 0.0, 1.0)
            state = segment.modes.get(mode.name)
            if state is None:
                frequency[m, mask] = held[s] if held[s] is not None else 0.0
                continue
            present[m, mask] = True
            frequency[m, mask] = state.frequency.at(fraction)
            envelope = state.amplitude.at(fraction)
            if state.modulation_depth:
                envelope = envelope * (1 + state.modulation_depth
                                       * np.sin(2 * np.pi * state.modulation_frequency * local))
            amplitude[m, mask] = envelope
    return frequency, amplitude, present


def _rolling_level(scenario: Scenario, t: np.ndarray) -> np.ndarray:
    index, starts = _segment_index(scenario, t)
    level = np.full(t.size, scenario.rolling_noise.rms)
    for s, segment in enumerate(scenario.segments):
        if segment.rolling_noise_rms is None:
            continue
        mask = index == s
        level[mask] = segment.rolling_noise_rms.at(np.clip((t[mask] - starts[s]) / segment.duration, 0.0, 1.0))
    return level


def _normal_blocks(rng: np.random.Generator, count: int, block: int) -> Iterator[np.ndarray]:
    """``rng.standard_normal(count)`` in consecutive pieces of at most ``block`` (the same numbers)."""
    for start in range(0, count, block):
        yield rng.standard_normal(min(block, count - start))


def _skip_normals(rng: np.random.Generator, count: int, block: int) -> np.random.Generator:
    """``rng`` after ``count`` standard normal draws (drawn and dropped piece by piece)."""
    for _ in _normal_blocks(rng, count, block):
        pass
    return rng


class _RollingNoise:
    """Unit-variance rolling noise (white Gaussian through the Butterworth low-pass), block by block: the filter
    state carries over, so the blocks join into what one call over the whole recording gives."""

    def __init__(self, scenario: Scenario, rng: np.random.Generator) -> None:
        noise = scenario.rolling_noise
        self._sos = signal.butter(noise.order, noise.corner_frequency, fs=scenario.sample_rate, output="sos")
        self._rng = rng
        # Output variance for unit white input = mean of |H|² over (0, Nyquist).
        _, response = signal.sosfreqz(self._sos, worN=2**16)
        self._scale = 1 / math.sqrt(float(np.mean(np.abs(response) ** 2)))
        self._state = np.zeros((self._sos.shape[0], 2))
        self.next(_WARM_UP_SAMPLES)  # the filter transient, discarded

    def next(self, count: int) -> np.ndarray:
        coloured, self._state = signal.sosfilt(self._sos, self._rng.standard_normal(count), zi=self._state)
        return coloured * self._scale


def stream_chunks(scenario: Scenario, seed: int | None = None, *, block_chunks: int = 64
                  ) -> Iterator[tuple[ChunkTruth, np.ndarray]]:
    """Every chunk of ``scenario`` in order (dropped ones included), with its truth and samples [m/s², float32],
    generated ``block_chunks`` chunks at a time: memory stays bounded whatever the duration.

    The blocks join exactly into one synthesis of the whole recording: the random numbers are drawn in the same
    order (rolling noise first, then sensor noise, from two generators on the same seed, the second one skipped
    past the first one's draws), the filter state and the phase sums carry over from block to block.
    """
    seed = scenario.seed if seed is None else seed
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    if block_chunks < 1:
        raise ValueError(f"block_chunks must be >= 1, got {block_chunks}")
    fs = scenario.sample_rate
    size = scenario.chunk_samples
    chunk_count = math.floor(scenario.duration * fs / size + 1e-9)
    count = chunk_count * size
    block = block_chunks * size
    rolling = _RollingNoise(scenario, np.random.default_rng(seed))
    sensor = _skip_normals(np.random.default_rng(seed), count + _WARM_UP_SAMPLES, block)
    cycles_so_far = np.zeros(len(scenario.modes))  # sum of f(t_k) over the samples before the block [Hz]
    for first_chunk in range(0, chunk_count, block_chunks):
        chunks = range(first_chunk, min(first_chunk + block_chunks, chunk_count))
        start, stop = chunks.start * size, chunks.stop * size
        t = np.arange(start, stop) / fs
        acceleration = rolling.next(stop - start) * _rolling_level(scenario, t)
        acceleration = acceleration + sensor.standard_normal(stop - start) * scenario.sensor_noise_rms
        frequency, amplitude, _ = mode_states(scenario, t)
        for m, mode in enumerate(scenario.modes):
            sums = np.cumsum(np.concatenate([[cycles_so_far[m]], frequency[m]]))  # sequential, as one cumsum
            cycles_so_far[m] = sums[-1]
            if not amplitude[m].any():
                continue
            cycles = sums[:-1] / fs
            tone = np.sin(2 * np.pi * cycles)
            for order, relative in enumerate(mode.harmonics, start=2):
                if relative:
                    below_nyquist = order * frequency[m] < fs / 2
                    tone += relative * np.sin(2 * np.pi * order * cycles) * below_nyquist
            acceleration += amplitude[m] * tone
        samples = acceleration.astype(np.float32)
        for truth in _truth(scenario, chunks):
            offset = (truth.index - chunks.start) * size
            yield truth, samples[offset:offset + size]


def synthesize(scenario: Scenario, seed: int | None = None) -> Synthesis:
    """Generate the samples and the per-chunk truth of ``scenario`` (``seed`` overrides the scenario's), all
    held in memory (:func:`stream_chunks` gives the same chunks one block at a time)."""
    seed = scenario.seed if seed is None else seed
    truths, samples = [], []
    for truth, chunk in stream_chunks(scenario, seed):
        truths.append(truth)
        samples.append(chunk)
    acceleration = np.concatenate(samples) if samples else np.zeros(0, np.float32)
    return Synthesis(scenario, seed, acceleration, tuple(truths))


def _truth(scenario: Scenario, indices: range) -> list[ChunkTruth]:
    """The truth of chunks ``indices``."""
    fs, size = scenario.sample_rate, scenario.chunk_samples
    first = np.arange(indices.start, indices.stop) * size
    centre = first + (size - 1) / 2
    frequency, amplitude, present = mode_states(scenario, centre / fs)
    segment, _ = _segment_index(scenario, first / fs)
    chunks = []
    for k in range(len(indices)):
        frequencies = tuple(float(frequency[m, k]) if present[m, k] else math.nan
                            for m in range(len(scenario.modes)))
        amplitudes = tuple(float(amplitude[m, k]) if present[m, k] else 0.0 for m in range(len(scenario.modes)))
        strongest = max(range(len(amplitudes)), key=amplitudes.__getitem__, default=None)
        if strongest is None or amplitudes[strongest] <= 0:
            dominant_frequency, dominant_amplitude, displacement = math.nan, 0.0, 0.0
        else:
            dominant_frequency, dominant_amplitude = frequencies[strongest], amplitudes[strongest]
            displacement = dominant_amplitude / (2 * math.pi * dominant_frequency) ** 2
        chunks.append(ChunkTruth(
            index=indices.start + k,
            first_sample_time_ns=sample_time_ns(scenario, int(first[k])),
            last_sample_time_ns=sample_time_ns(scenario, int(first[k]) + size - 1),
            centre_time_ns=sample_time_ns(scenario, Fraction(int(first[k])) + Fraction(size - 1, 2)),
            dropped=scenario.segments[int(segment[k])].dropout,
            frequency=dominant_frequency,
            amplitude=dominant_amplitude,
            displacement_amplitude=displacement,
            squeal=any(a >= scenario.squeal_threshold for a in amplitudes),
            mode_frequencies=frequencies,
            mode_amplitudes=amplitudes,
        ))
    return chunks


def write_bag(
    synthesis: Synthesis, output: str | os.PathLike[str], *, overwrite: bool = False
) -> SimulationSummary:
    """Write a synthesis as a rosbag2 MCAP bag directory (topics and times: see the module docstring)."""
    chunks = ((truth, synthesis.chunk(truth.index)) for truth in synthesis.chunks)
    return _write_chunks(synthesis.scenario, synthesis.seed, chunks, output, overwrite)


def simulate(scenario: Scenario, output: str | os.PathLike[str], seed: int | None = None, *,
             overwrite: bool = False) -> SimulationSummary:
    """Synthesize ``scenario`` straight into a bag directory, chunk block by chunk block (:func:`stream_chunks`):
    the same bag as ``write_bag(synthesize(scenario, seed), output)`` in bounded memory, whatever the duration.
    The bag takes its name only once complete: an interrupted run leaves none (and a bag it was to replace as it
    was)."""
    seed = scenario.seed if seed is None else seed
    return _write_chunks(scenario, seed, stream_chunks(scenario, seed), output, overwrite)


def _write_chunks(scenario: Scenario, seed: int, chunks: Iterable[tuple[ChunkTruth, np.ndarray]],
                  output: str | os.PathLike[str], overwrite: bool) -> SimulationSummary:
    vibration = "/" + scenario.topic.lstrip("/")
    scalar_topics = ["/truth/frequency", "/truth/amplitude", "/truth/displacement_amplitude"]
    mode_topics = [(f"/truth/modes/{mode.name}/frequency", f"/truth/modes/{mode.name}/amplitude")
                   for mode in scenario.modes]
    written = dropped = 0
    # The monitor parameters the recording needs, which analyse uses by default (the rest: the defaults).
    monitor = RecordedParameters({"sample_rate": float(scenario.sample_rate), "measured_quantity": "acceleration"})
    custom = {"frictiondamper.scenario": scenario.name, "frictiondamper.seed": str(seed), **monitor.custom_data()}
    with BagWriter(output, overwrite=overwrite, custom_data=custom, staged=True) as bag:
        bag.add_topic(vibration, FLOAT32_MULTI_ARRAY)
        for name in scalar_topics:
            bag.add_topic(name, FLOAT64)
        bag.add_topic("/truth/squeal", BOOL)
        for frequency_topic, amplitude_topic in mode_topics:
            bag.add_topic(frequency_topic, FLOAT64)
            bag.add_topic(amplitude_topic, FLOAT64)
        for truth, samples in chunks:
            if truth.dropped:
                dropped += 1
                continue
            written += 1
            log_time = truth.last_sample_time_ns
            centre = truth.centre_time_ns
            bag.write(vibration, cdr.float32_multi_array(samples, scenario.layout_label), log_time, log_time)
            for name, value in zip(scalar_topics, (truth.frequency, truth.amplitude, truth.displacement_amplitude),
                                   strict=True):
                bag.write(name, cdr.float64(value), log_time, centre)
            bag.write("/truth/squeal", cdr.boolean(truth.squeal), log_time, centre)
            for (frequency_topic, amplitude_topic), frequency, amplitude in zip(
                    mode_topics, truth.mode_frequencies, truth.mode_amplitudes, strict=True):
                bag.write(frequency_topic, cdr.float64(frequency), log_time, centre)
                bag.write(amplitude_topic, cdr.float64(amplitude), log_time, centre)
        message_count = bag.message_count
        path = bag.file_path
    size = path.stat().st_size
    return SimulationSummary(str(Path(output)), written, dropped,
                             (written + dropped) * scenario.chunk_samples / scenario.sample_rate,
                             message_count, size)
