"""The node's raw vibration chunks (ros/raw_chunks.py, no rclpy): samples viewed in the message bytes, never copied;
an oversized message with a large layout refused before it is decoded."""

from __future__ import annotations

import struct

import numpy as np
import pytest

from frictiondamper_ros.bag import cdr
from frictiondamper_ros.ros.raw_chunks import (
    LAYOUT_ALLOWANCE_BYTES,
    OversizedMessageError,
    decode_raw_chunk,
    message_bound,
)


def test_a_chunk_is_a_view_of_the_message_bytes():
    samples = np.arange(1024, dtype=np.float32)
    raw = cdr.float32_multi_array(samples, "samples")
    chunk = decode_raw_chunk(raw, max_chunk_size=65536)
    assert np.array_equal(chunk.samples, samples) and chunk.dims == [("samples", 1024, 1024)]
    assert chunk.data_offset == 0
    assert np.shares_memory(chunk.samples, np.frombuffer(raw, dtype=np.uint8))  # no copy of the samples


def test_an_oversized_chunk_costs_no_copy_and_reaches_the_pipeline_whole():
    # 32x max_chunk_size: decoded as a view, so the pipeline refuses it by its size (its ERROR record).
    raw = cdr.float32_multi_array(np.zeros(32 * 1024, np.float32), "samples")
    assert len(raw) > message_bound(1024)
    chunk = decode_raw_chunk(raw, max_chunk_size=1024)
    assert chunk.samples.size == 32 * 1024 and np.shares_memory(chunk.samples, np.frombuffer(raw, dtype=np.uint8))


def test_an_oversized_message_with_a_large_layout_is_refused_undecoded():
    # Past the bound, a message declaring a million dimensions is not walked through: only its first 8 bytes
    # are read (the rest here is zeros, which a decoder would take for a million empty labels).
    raw = b"\x00\x01\x00\x00" + struct.pack("<I", 10**6) + bytes(message_bound(16))
    with pytest.raises(OversizedMessageError, match=r"10{6} layout dimensions: refused undecoded"):
        decode_raw_chunk(raw, max_chunk_size=16)


def test_within_the_bound_any_layout_is_decoded_and_bad_bytes_are_a_value_error():
    assert LAYOUT_ALLOWANCE_BYTES >= 4096  # labels of a few dimensions fit
    with pytest.raises(ValueError, match="little-endian CDR"):
        decode_raw_chunk(b"\x01\x00\x00\x00" + bytes(40), max_chunk_size=16)
