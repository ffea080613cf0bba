"""Input checks: the estimator's parameters, and why a window of samples cannot be analysed."""

from __future__ import annotations

import math

import numpy as np


def require_positive_finite(name: str, value: float) -> float:
    """``value`` as a float, or a ValueError naming ``name`` unless it is finite and > 0."""
    try:
        converted = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}") from None
    if not (math.isfinite(converted) and converted > 0.0):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return converted


def require_int(name: str, value: int, low: int, high: float = math.inf) -> int:
    """``value`` as an int, or a ValueError naming ``name`` unless it is an integer (not a bool) in [low, high]."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or not low <= value <= high:
        interval = f"[{low}, {high:g}]" if math.isfinite(high) else f"[{low}, inf)"
        raise ValueError(f"{name} must be an integer in {interval}, got {value!r}")
    return int(value)


def checked_samples(samples: np.ndarray, window_size: int | None) -> np.ndarray:
    """``samples`` as a 1-D float32 or float64 array of at most ``window_size`` samples, or a ValueError."""
    x = np.asarray(samples)
    if x.dtype not in (np.float32, np.float64):
        raise ValueError(f"samples must be a float32 or float64 array, got dtype {x.dtype}")
    if x.ndim != 1:
        raise ValueError(f"samples must be one-dimensional, got shape {x.shape}")
    if window_size is not None and x.size > window_size:
        raise ValueError(f"samples must hold window_size = {window_size} samples, got {x.size}")
    return x


def longest_run(mask: np.ndarray) -> int:
    """Length of the longest run of True in a boolean array [samples]."""
    edges = np.diff(np.concatenate(([0], mask.view(np.int8), [0])))
    starts = np.flatnonzero(edges == 1)
    if starts.size == 0:
        return 0
    return int((np.flatnonzero(edges == -1) - starts).max())


def unusable_window_reason(x: np.ndarray, clip_level: float | None, clip_run: int) -> str | None:
    """Why a window cannot be analysed, or None.

    Parameters
    ----------
    x : ndarray
        The window's samples [measured quantity].
    clip_level : float or None
        Sensor saturation level [measured quantity]: ``clip_run`` consecutive samples at |x| ≥ it are clipping.
    clip_run : int
        Run length [samples] that counts as saturation; a run at the window's own extreme value also counts when
        that value is far (half a standard deviation or more) from the mean.

    Returns
    -------
    str or None
        "non-finite …", "all-zero window", "constant window …", "clipped: …" or "saturated: …"; None if usable.
    """
    top = float(np.maximum.reduce(x))
    bottom = float(np.minimum.reduce(x))
    if not math.isfinite(top - bottom):
        bad = int(np.count_nonzero(~np.isfinite(x)))
        return f"non-finite samples: {bad} NaN/Inf"
    if top == bottom:
        return "all-zero window" if top == 0.0 else f"constant window (value {top:g})"
    if clip_level is not None:
        level = clip_level * (1.0 - 1e-6)  # float32 rounding of the rail value
        mask = np.abs(x) >= level
        if np.count_nonzero(mask) >= clip_run:
            longest = longest_run(mask)
            if longest >= clip_run:
                return f"clipped: {longest} consecutive samples at |x| >= clip_level = {clip_level:g}"
    for value in (top, bottom):
        if np.count_nonzero(x == value) >= clip_run:
            longest = longest_run(x == value)
            if longest >= clip_run:
                # An extreme only counts as a rail if it is far from the bulk (a lone impulse on zeros is not).
                mean = float(np.mean(x, dtype=np.float64))
                spread = float(np.std(x, dtype=np.float64))
                if abs(value - mean) >= 0.5 * spread:
                    return f"saturated: {longest} consecutive samples at the window's extreme value {value:g}"
    return None
