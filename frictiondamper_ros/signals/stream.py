"""Streaming windows: a buffer that turns chunks of any length into windows of ``window_size`` every ``hop``."""

from __future__ import annotations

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
