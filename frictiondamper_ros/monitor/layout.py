"""Picking one channel's samples out of a ``std_msgs/MultiArrayLayout``-described buffer, without ROS types.

A layout is given as ``(label, size, stride)`` triples, outermost first, plus a data offset, exactly the fields of
``std_msgs/msg/MultiArrayDimension``; element (i, j) of a 2-D array sits at ``offset + dims[1].stride * i + j``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from frictiondamper_ros.errors import RecordingError

Dimension = tuple[str, int, int]  # (label, size, stride)


class LayoutError(RecordingError, ValueError):
    """The buffer's layout cannot be read as one or several channels of consecutive samples."""


def _is_channel_label(label: str) -> bool:
    return "chan" in label.lower()


def select_channel(data: np.ndarray, dims: Sequence[Dimension], data_offset: int, channel: int) -> np.ndarray:
    """Return the samples of ``channel`` (a view where possible) from a flat buffer and its layout.

    Parameters
    ----------
    data : ndarray
        The flat buffer (``Float32MultiArray.data``).
    dims : sequence of (label, size, stride)
        The layout's dimensions, outermost first. No dimension means one channel filling the buffer; one dimension
        is one channel of ``size`` samples; two dimensions are channels × samples or samples × channels, the
        channel dimension being the one whose label contains "chan".
    data_offset : int
        ``layout.data_offset``: elements to skip at the start of the buffer.
    channel : int
        Channel index to return.

    Raises
    ------
    LayoutError
        If the layout does not describe the buffer, has no recognisable channel dimension, or lacks ``channel``.
    """
    if data_offset < 0 or data_offset > data.size:
        raise LayoutError(f"layout data_offset {data_offset} outside a buffer of {data.size} elements")
    body = data[data_offset:]
    if len(dims) == 0:
        if channel != 0:
            raise LayoutError(f"channel {channel} requested but the layout has no channel dimension")
        return body
    if len(dims) == 1:
        label, size, _stride = dims[0]
        if _is_channel_label(label) and size > 1:
            raise LayoutError(f"1-D layout labelled {label!r} has {size} channels of one sample each")
        if channel != 0:
            raise LayoutError(f"channel {channel} requested but the layout has one dimension ({label!r})")
        if size > body.size:
            raise LayoutError(f"layout declares {size} samples but the buffer holds {body.size}")
        return body[:size] if size else body
    if len(dims) == 2:
        (outer_label, outer_size, _outer_stride), (inner_label, inner_size, inner_stride) = dims
        channel_outer = _is_channel_label(outer_label)
        channel_inner = _is_channel_label(inner_label)
        if channel_outer == channel_inner:
            raise LayoutError(
                f"2-D layout ({outer_label!r}, {inner_label!r}) needs exactly one dimension labelled 'channels'"
            )
        row = inner_stride if inner_stride else inner_size
        if outer_size * row > body.size or inner_size > row:
            raise LayoutError(
                f"layout {outer_size}x{inner_size} (row stride {row}) does not fit a buffer of {body.size} elements"
            )
        grid = body[: outer_size * row].reshape(outer_size, row)[:, :inner_size]
        channels = outer_size if channel_outer else inner_size
        if not 0 <= channel < channels:
            raise LayoutError(f"channel {channel} requested but the layout has {channels} channel(s)")
        return grid[channel] if channel_outer else grid[:, channel]
    raise LayoutError(f"layout has {len(dims)} dimensions; expected at most 2 (channels x samples)")
