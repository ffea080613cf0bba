"""Streaming windows: a buffer that turns chunks of any length into windows of ``window_size`` every ``hop``, and
the check of chunk times against the sample rate."""

from __future__ import annotations

import collections
import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Window:
    """One window of the stream.

    Attributes
    ----------
    samples : ndarray
        float64 copy of the samples, length ``window_size``.
    start_index : int
        Index of the first sample in the stream since the last reset.
    end_index : int
        Index one past the last sample.
    """

    samples: np.ndarray
    start_index: int
    end_index: int


class StreamBuffer:
    """Collect samples from chunks and yield overlapping (hop < window_size) or gapped (hop > window_size) windows.

    Window k covers stream samples [k·hop, k·hop + window_size). No sample is lost or duplicated across chunk
    boundaries; with hop > window_size the samples between windows are skipped on purpose.

    Parameters
    ----------
    window_size : int
        Samples per window, ≥ 1.
    hop : int
        Samples between the starts of consecutive windows, ≥ 1.
    max_buffer : int or None
        Capacity of the internal buffer [samples], ≥ window_size; default 2·window_size. Memory stays bounded
        whatever the chunk size: large chunks are consumed in pieces.
    """

    def __init__(self, window_size: int, hop: int, *, max_buffer: int | None = None) -> None:
        for name, value in (("window_size", window_size), ("hop", hop)):
            if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
                raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
        self.window_size = int(window_size)
        self.hop = int(hop)
        if max_buffer is None:
            max_buffer = 2 * self.window_size
        if isinstance(max_buffer, bool) or not isinstance(max_buffer, int | np.integer) or max_buffer < window_size:
            raise ValueError(f"max_buffer must be an integer >= window_size = {window_size}, got {max_buffer!r}")
        self.max_buffer = int(max_buffer)
        self._storage = np.empty(self.max_buffer, dtype=np.float64)
        self.reset()

    def reset(self) -> None:
        """Drop buffered samples and restart stream indices at 0 (after a gap or a sample-rate change)."""
        self._received = 0
        self._fill = 0  # samples held in storage
        self._storage_start = 0  # stream index of storage[0]
        self._next_start = 0  # stream index where the next window starts

    @property
    def samples_received(self) -> int:
        """Samples pushed since the last reset."""
        return self._received

    def push(self, chunk: np.ndarray) -> list[Window]:
        """Append a chunk; return every window it completes, oldest first.

        Raises
        ------
        ValueError
            If the chunk is not a 1-D array of real numbers.
        """
        data = np.asarray(chunk)
        if data.ndim != 1:
            raise ValueError(f"chunk must be one-dimensional, got shape {data.shape}")
        if data.dtype.kind not in "fiu":  # floating or integer
            raise ValueError(f"chunk must hold real numbers (float or integer dtype), got {data.dtype}")
        windows: list[Window] = []
        position = 0
        total = data.size
        size, hop = self.window_size, self.hop
        while position < total:
            # Skip samples that no window needs (hop > window_size, or before the next window's start).
            stream_end = self._storage_start + self._fill
            if self._fill == 0 and self._next_start > stream_end:
                skip = min(self._next_start - stream_end, total - position)
                position += skip
                self._received += skip
                self._storage_start += skip
                continue
            take = min(self.max_buffer - self._fill, total - position)
            self._storage[self._fill : self._fill + take] = data[position : position + take]
            self._fill += take
            position += take
            self._received += take
            while self._next_start + size <= self._storage_start + self._fill:
                offset = self._next_start - self._storage_start
                windows.append(Window(self._storage[offset : offset + size].copy(), self._next_start,
                                      self._next_start + size))
                self._next_start += hop
            # Keep only what the next window needs; move it to the front.
            keep_from = min(self._next_start - self._storage_start, self._fill)
            if keep_from > 0:
                remaining = self._fill - keep_from
                self._storage[:remaining] = self._storage[keep_from : self._fill]
                self._fill = remaining
                self._storage_start += keep_from
        return windows


#: Recent chunks whose median offset from the sample-rate timeline anchors the next chunk's residual.
ANCHOR_CHUNKS = 8
#: Chunks over which the observed sample rate is fitted, and the fewest the fit needs before it speaks.
RATE_FIT_CHUNKS = 64
RATE_FIT_MINIMUM = 32
_NANOSECONDS = 1e9
_ROUNDING = 1e-6  # [s] allowance for stamps rounded to ns and offsets in float seconds


class ChunkTimeline:
    """Checks each chunk's time against the timeline that the configured sample rate draws through the stream.

    Chunk *i* ends ``S_i`` samples after the stream (re)started, so its time should be ``t_0 + S_i / fs`` plus
    scheduling jitter. The offset ``a_i = t_i - S_i / fs`` is therefore constant up to the jitter; the chunk's
    residual is ``a_i`` minus the median offset of the previous :data:`ANCHOR_CHUNKS` chunks. Both lie within
    ``±jitter`` when the jitter does, so their difference is within ``2·jitter`` whatever the anchor: a residual
    beyond ``2·jitter`` is a chunk whose time does not match its sample count (a changed pace, a duplicated or
    delayed stamp), detected on that very chunk. A change of pace by Δ seconds per chunk is caught on its first
    chunk when Δ > 2·jitter without jitter (4·jitter in the worst case with it) and by the chunk after next at the
    latest, as the drift accumulates. Independently, a least-squares line through the offsets of the last
    :data:`RATE_FIT_CHUNKS` chunks gives the observed sample rate, compared with ``rate_tolerance``: a slow rate error
    the residual check would absorb. (Replaces the median of pairwise intervals, which needed 32 intervals to move
    after a change and rejected windows on ±8 ms of jitter.)

    Parameters
    ----------
    sample_rate : float
        Configured sample rate [Hz], > 0.
    jitter : float
        Chunk-time jitter tolerated [s], ≥ 0 (± about the timeline).
    rate_tolerance : float
        Relative sample-rate mismatch tolerated [-], ≥ 0.
    """

    def __init__(self, sample_rate: float, *, jitter: float, rate_tolerance: float) -> None:
        if not (math.isfinite(sample_rate) and sample_rate > 0.0):
            raise ValueError(f"sample_rate must be a finite number > 0, got {sample_rate!r}")
        for name, value in (("jitter", jitter), ("rate_tolerance", rate_tolerance)):
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
        self.sample_rate = float(sample_rate)
        self.jitter = float(jitter)
        self.rate_tolerance = float(rate_tolerance)
        self.reset()

    def reset(self) -> None:
        """Forget the timeline (after a gap or a restart of the stream)."""
        self._origin_ns: int | None = None
        self._samples = 0
        self._offsets: collections.deque[tuple[float, float]] = collections.deque(maxlen=RATE_FIT_CHUNKS)

    def observe(self, n_samples: int, time_ns: int) -> TimelineCheck:
        """Account for a chunk of ``n_samples`` ending at ``time_ns``; how its time fits the timeline."""
        if self._origin_ns is None:
            self._origin_ns = time_ns - round(n_samples * _NANOSECONDS / self.sample_rate)
        self._samples += n_samples
        offset = (time_ns - self._origin_ns) / _NANOSECONDS - self._samples / self.sample_rate  # [s]
        residual = None
        if self._offsets:
            recent = [a for _, a in list(self._offsets)[-ANCHOR_CHUNKS:]]
            residual = offset - float(np.median(recent))
        self._offsets.append((self._samples / self.sample_rate, offset))
        return TimelineCheck(residual, self._observed_rate())

    def _observed_rate(self) -> float | None:
        if len(self._offsets) < RATE_FIT_MINIMUM:
            return None
        x, a = np.array(self._offsets).T
        x = x - x.mean()
        slope = float(x @ (a - a.mean()) / (x @ x))  # d offset / d nominal time = fs / fs_observed - 1
        return self.sample_rate / (1.0 + slope)

    def rate_mismatch(self, check: TimelineCheck) -> str | None:
        """Why the sample rate that ``check`` (a result of :meth:`observe`) shows is not the configured one, or
        None."""
        if check.observed_rate is not None and abs(check.observed_rate / self.sample_rate - 1.0) > self.rate_tolerance:
            return (f"chunk times show {check.observed_rate:.6g} samples/s but sample_rate = {self.sample_rate:.6g} Hz "
                    f"(tolerance {self.rate_tolerance:.0%}): frequencies cannot be trusted")
        return None

    def time_mismatch(self, check: TimelineCheck) -> str | None:
        """Why the chunk's time in ``check`` does not fit its sample count, or None."""
        if check.residual is not None and abs(check.residual) > 2.0 * self.jitter + _ROUNDING:
            return (f"chunk time is {check.residual * 1e3:+.1f} ms off the timeline of its sample count at "
                    f"sample_rate = {self.sample_rate:.6g} Hz (tolerance ±{2e3 * self.jitter:.3g} ms)")
        return None


@dataclass(frozen=True)
class TimelineCheck:
    """How one chunk's time fits the timeline: its residual [s] (None for the first chunk) and the sample rate the
    recent chunk times show [Hz] (None until :data:`RATE_FIT_MINIMUM` chunks)."""

    residual: float | None
    observed_rate: float | None
