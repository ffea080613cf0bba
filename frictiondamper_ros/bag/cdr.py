"""CDR (XCDR1, little-endian) encoders for the few std_msgs types the simulator writes.

``rclpy.serialization.serialize_message`` leaves alignment padding uninitialised (a Bool comes out as
``00 01 00 00 01 ?? ?? ??``), so its bytes can differ from run to run. These encoders give the same bytes as
``serialize_message`` wherever it writes data and zeros in the padding, which keeps simulated bags
reproducible byte for byte; test_scenario.py checks them against ``serialize_message`` and
``deserialize_message``.
"""

from __future__ import annotations

import struct

import numpy as np

_ENCAPSULATION = b"\x00\x01\x00\x00"  # CDR_LE, options 0


def _pad4(length: int) -> bytes:
    return b"\x00" * (-length % 4)


def float32_multi_array(data: np.ndarray, label: str) -> bytes:
    """``std_msgs/msg/Float32MultiArray`` with one dimension (``label``, size = stride = len(data))."""
    values = np.ascontiguousarray(data, dtype="<f4")
    if values.ndim != 1:
        raise ValueError(f"data must be one-dimensional, got shape {values.shape}")
    text = label.encode("utf-8") + b"\x00"
    body = struct.pack("<II", 1, len(text)) + text
    body += _pad4(len(body))
    body += struct.pack("<IIII", values.size, values.size, 0, values.size)
    return _ENCAPSULATION + body + values.tobytes()


def float64(value: float) -> bytes:
    """``std_msgs/msg/Float64``."""
    return _ENCAPSULATION + struct.pack("<d", value)


def boolean(value: bool) -> bytes:
    """``std_msgs/msg/Bool`` (payload padded to 4 bytes with zeros)."""
    return _ENCAPSULATION + (b"\x01" if value else b"\x00") + b"\x00\x00\x00"
