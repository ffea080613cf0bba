"""The node's vibration chunks taken raw: CDR bytes, never deserialised into a message, the samples never copied.

A ``std_msgs/Float32MultiArray`` deserialised by rclpy is copied twice (the C message, then its Python ``array``)
before the pipeline can refuse it for ``max_chunk_size``: a flood of oversized messages cost the node two copies
of each. Taken raw (``create_subscription(..., raw=True)``), the callback holds the serialized bytes only, and
:func:`decode_raw_chunk` makes the samples a NumPy view of them
(:func:`frictiondamper_ros.bag.cdr.decode_float32_multi_array`): an oversized chunk then costs no copy, and the
pipeline refuses it with its ERROR record (``chunk of N samples exceeds max_chunk_size``). A message beyond
:func:`message_bound` whose layout has more than :data:`MAX_DIMENSIONS` dimensions is refused before any decoding
(decoding a layout is a loop over its dimensions).
"""

from __future__ import annotations

import struct
from typing import NamedTuple

import numpy as np

from frictiondamper_ros.bag import cdr
from frictiondamper_ros.errors import InputError

#: Bytes a Float32MultiArray may hold besides its samples: encapsulation, dimension labels, sizes, offsets.
LAYOUT_ALLOWANCE_BYTES = 64 * 1024
#: Dimensions decoded in a message beyond :func:`message_bound` (its samples, not its layout, make it large).
MAX_DIMENSIONS = 4


class OversizedMessageError(InputError):
    """A vibration message beyond :func:`message_bound` with a layout too large to decode: refused undecoded."""


class RawChunk(NamedTuple):
    """One decoded chunk: the flat samples (a read-only view of the message bytes) and the layout."""

    samples: np.ndarray
    dims: list[tuple[str, int, int]]
    data_offset: int


def message_bound(max_chunk_size: int) -> int:
    """The largest message [bytes] ``max_chunk_size`` float32 samples and a layout can fill."""
    return 4 * int(max_chunk_size) + LAYOUT_ALLOWANCE_BYTES


def decode_raw_chunk(raw: bytes, max_chunk_size: int) -> RawChunk:
    """Decode the CDR bytes of one ``Float32MultiArray`` chunk without copying its samples.

    Raises
    ------
    OversizedMessageError
        ``raw`` is longer than :func:`message_bound` and declares more than :data:`MAX_DIMENSIONS` dimensions.
    ValueError
        The bytes are not a little-endian CDR ``Float32MultiArray``.
    """
    if len(raw) > message_bound(max_chunk_size) and len(raw) >= 8:
        (dimensions,) = struct.unpack_from("<I", raw, 4)  # after the 4-byte encapsulation header
        if dimensions > MAX_DIMENSIONS:
            raise OversizedMessageError(
                f"message of {len(raw)} bytes (max_chunk_size = {max_chunk_size} samples allows "
                f"{message_bound(max_chunk_size)}) with {dimensions} layout dimensions: refused undecoded")
    view = cdr.decode_float32_multi_array(raw)
    return RawChunk(view.data, [tuple(dim) for dim in view.dims], view.data_offset)
