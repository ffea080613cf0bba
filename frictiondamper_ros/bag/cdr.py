"""CDR (XCDR1, little-endian) encoders for the message types this package writes, decoders for the ones it reads
back without rclpy (``Float64``, ``Bool``, ``String``, ``DiagnosticArray``), and a zero-copy decoder for
``std_msgs/msg/Float32MultiArray`` (the vibration chunks), ~20x faster than ``deserialize_message``.

The encoders cover the simulator's ``std_msgs`` and the node's outputs (``Float64``, ``String``,
``diagnostic_msgs/DiagnosticArray``); the node publishes these bytes and offline replay writes them, without
building message objects (a DiagnosticArray of 40 key/values costs ~30 µs to build and serialize in rclpy).

``rclpy.serialization.serialize_message`` leaves alignment padding uninitialised (a Bool comes out as
``00 01 00 00 01 ?? ?? ??``), so its bytes can differ from run to run. These encoders give the same bytes as
``serialize_message`` wherever it writes data and zeros in the padding, which keeps simulated bags
reproducible byte for byte; test_scenario.py checks them against ``serialize_message`` and
``deserialize_message``.
"""

from __future__ import annotations

import struct
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

_ENCAPSULATION = b"\x00\x01\x00\x00"  # CDR_LE, options 0
_UINT32 = struct.Struct("<I").pack


def _pad4(length: int) -> bytes:
    """The zeros that align the offset ``length`` to 4."""
    return _PADDING[-length % 4]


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


def string(value: str) -> bytes:
    """``std_msgs/msg/String``."""
    parts = [_ENCAPSULATION]
    _strings(parts, 0, (value,))
    return b"".join(parts)


@dataclass(frozen=True)
class DiagnosticStatusFields:
    """The fields of one ``diagnostic_msgs/msg/DiagnosticStatus`` (``level`` 0 OK, 1 WARN, 2 ERROR, 3 STALE)."""

    level: int
    name: str
    message: str
    hardware_id: str
    values: Sequence[tuple[str, str]]


def diagnostic_array(stamp_ns: int, statuses: Iterable[DiagnosticStatusFields], frame_id: str = "") -> bytes:
    """``diagnostic_msgs/msg/DiagnosticArray`` with ``header.stamp`` = ``stamp_ns`` [ns since the epoch]."""
    sec, nanosec = divmod(int(stamp_ns), 1_000_000_000)
    if not -(2**31) <= sec < 2**31:
        raise ValueError(f"stamp_ns must fit a builtin_interfaces/Time (int32 seconds), got {stamp_ns}")
    statuses = list(statuses)
    parts = [_ENCAPSULATION, struct.pack("<iI", sec, nanosec)]
    position = _strings(parts, 8, (frame_id,))  # offsets relative to the body, after the encapsulation
    parts.append(_pad4(position))
    position += -position % 4
    parts.append(struct.pack("<I", len(statuses)))
    position += 4
    for status in statuses:
        if not 0 <= status.level <= 255:
            raise ValueError(f"level must be a byte in [0, 255], got {status.level}")
        parts.append(bytes((status.level,)))
        position = _strings(parts, position + 1, (status.name, status.message, status.hardware_id))
        parts.append(_pad4(position))
        position += -position % 4
        parts.append(struct.pack("<I", len(status.values)))
        position = _key_values(parts, position + 4, status.values)
    return b"".join(parts)


_PADDING = (b"", b"\x00", b"\x00\x00", b"\x00\x00\x00")
_TERMINATED = (b"\x00" * 4, b"\x00" * 3, b"\x00" * 2, b"\x00")  # NUL + padding, by byte length % 4
_KEYS: dict[str, bytes] = {}  # key -> its padded string (keys repeat in every message; values rarely do)
_MAX_KEYS = 1024


def _strings(parts: list[bytes], position: int, texts: Iterable[str]) -> int:
    """Append CDR strings to ``parts`` from body offset ``position``; return the offset after them."""
    padding, pack = _PADDING, _UINT32
    for text in texts:
        data = text.encode("utf-8")
        pad = -position % 4
        parts += (padding[pad], pack(len(data) + 1), data, b"\x00")
        position += pad + 5 + len(data)
    return position


def _padded(text: str) -> bytes:
    """A CDR string from an aligned offset: length, bytes, NUL, and zeros up to the next multiple of 4."""
    data = text.encode("utf-8")
    return _UINT32(len(data) + 1) + data + _TERMINATED[len(data) % 4]


def _key_values(parts: list[bytes], position: int, pairs: Iterable[tuple[str, str]]) -> int:
    """Append ``diagnostic_msgs/KeyValue`` strings from the aligned body offset ``position``; return the offset
    after them. Each string is followed by the padding that aligns the next one, except the last (what follows a
    status needs no alignment), so a string's bytes do not depend on where it lands and keys are encoded once."""
    keys = _KEYS
    start = len(parts)
    for key, value in pairs:
        encoded = keys.get(key)
        if encoded is None:
            encoded = _padded(key)
            if len(keys) < _MAX_KEYS:
                keys[key] = encoded
        parts += (encoded, _padded(value))
    if len(parts) == start:
        return position
    last = parts[-1]
    parts[-1] = last[: 4 + int.from_bytes(last[:4], "little")]  # the last string without its padding
    return position + sum(map(len, parts[start:]))


def boolean(value: bool) -> bytes:
    """``std_msgs/msg/Bool`` (payload padded to 4 bytes with zeros)."""
    return _ENCAPSULATION + (b"\x01" if value else b"\x00") + b"\x00\x00\x00"


@dataclass(frozen=True)
class Float32MultiArrayView:
    """A decoded ``Float32MultiArray``: ``data`` is a read-only float32 view of the message bytes.

    Attributes
    ----------
    dims : tuple of (label, size, stride)
        ``layout.dim``, outermost first.
    data_offset : int
        ``layout.data_offset``.
    data : ndarray
        ``data`` (float32, no copy).
    """

    dims: tuple[tuple[str, int, int], ...]
    data_offset: int
    data: np.ndarray


_ONE_DIMENSION_HEAD = struct.Struct("<II")  # dimension count, label length (with its NUL)
_ONE_DIMENSION_TAIL = struct.Struct("<IIII")  # size, stride, data_offset, sample count


def decode_float32_multi_array(payload: bytes) -> Float32MultiArrayView:
    """Decode CDR bytes of a ``std_msgs/msg/Float32MultiArray`` without copying the samples.

    Raises
    ------
    ValueError
        If the bytes are not a little-endian CDR Float32MultiArray.
    """
    view = memoryview(payload)
    if len(view) < 16 or bytes(view[:2]) != b"\x00\x01":
        raise ValueError(f"payload must be little-endian CDR (starts 00 01), got {bytes(view[:4])!r}")
    body = view[4:]  # alignment is relative to the body
    # One dimension with a short label (what drivers and `frictiondamper simulate` publish): one unpack.
    if len(body) >= 40:
        dim_count, label_length = _ONE_DIMENSION_HEAD.unpack_from(body)
        if dim_count == 1 and 0 < label_length <= 16:
            label_end = 8 + label_length
            position = label_end + (-label_end % 4)
            size, stride, data_offset, count = _ONE_DIMENSION_TAIL.unpack_from(body, position)
            position += 16
            if body[label_end - 1] == 0 and position + 4 * count <= len(body):
                label = bytes(body[8:label_end - 1]).decode("utf-8")
                data = np.frombuffer(body, dtype="<f4", count=count, offset=position)
                return Float32MultiArrayView(((label, size, stride),), data_offset, data)
    position = 0

    def uint32() -> int:
        nonlocal position
        position += -position % 4
        if position + 4 > len(body):
            raise ValueError("Float32MultiArray payload is truncated")
        (value,) = struct.unpack_from("<I", body, position)
        position += 4
        return value

    dims = []
    for _ in range(uint32()):
        length = uint32()
        if length == 0 or position + length > len(body):
            raise ValueError("Float32MultiArray payload has a bad dimension label")
        label = bytes(body[position:position + length - 1]).decode("utf-8")
        position += length
        dims.append((label, uint32(), uint32()))
    data_offset = uint32()
    count = uint32()
    if position + 4 * count > len(body):
        raise ValueError(f"Float32MultiArray payload holds fewer than the {count} samples it announces")
    data = np.frombuffer(body, dtype="<f4", count=count, offset=position)
    return Float32MultiArrayView(tuple(dims), data_offset, data)


class _Cursor:
    """Reads CDR primitives off a message body, aligning each to its size (offsets relative to the body)."""

    def __init__(self, payload: bytes, type_name: str) -> None:
        view = memoryview(payload)
        if len(view) < 4 or bytes(view[:2]) != b"\x00\x01":
            raise ValueError(f"{type_name} payload must be little-endian CDR (starts 00 01), got {bytes(view[:4])!r}")
        self.body = view[4:]
        self.position = 0
        self.type_name = type_name

    def unpack(self, layout: struct.Struct, align: int) -> tuple:
        self.position += -self.position % align
        end = self.position + layout.size
        if end > len(self.body):
            raise ValueError(f"{self.type_name} payload is truncated")
        values = layout.unpack_from(self.body, self.position)
        self.position = end
        return values

    def string(self) -> str:
        (length,) = self.unpack(_UINT32_STRUCT, 4)
        end = self.position + length
        if length == 0 or end > len(self.body) or self.body[end - 1] != 0:
            raise ValueError(f"{self.type_name} payload has a bad string")
        text = bytes(self.body[self.position:end - 1]).decode("utf-8")
        self.position = end
        return text


_UINT32_STRUCT = struct.Struct("<I")
_BYTE = struct.Struct("<B")
_DOUBLE = struct.Struct("<d")
_TIME = struct.Struct("<iI")


def decode_float64(payload: bytes) -> float:
    """The ``data`` of a CDR ``std_msgs/msg/Float64``."""
    return _Cursor(payload, "Float64").unpack(_DOUBLE, 8)[0]


def decode_boolean(payload: bytes) -> bool:
    """The ``data`` of a CDR ``std_msgs/msg/Bool``."""
    return _Cursor(payload, "Bool").unpack(_BYTE, 1)[0] != 0


def decode_string(payload: bytes) -> str:
    """The ``data`` of a CDR ``std_msgs/msg/String``."""
    return _Cursor(payload, "String").string()


@dataclass(frozen=True)
class DiagnosticArrayFields:
    """A decoded ``diagnostic_msgs/msg/DiagnosticArray``: ``header.stamp`` in ns, ``header.frame_id``, statuses."""

    stamp_ns: int
    frame_id: str
    statuses: tuple[DiagnosticStatusFields, ...]


def decode_diagnostic_array(payload: bytes) -> DiagnosticArrayFields:
    """Decode CDR bytes of a ``diagnostic_msgs/msg/DiagnosticArray`` (the inverse of :func:`diagnostic_array`).

    Raises
    ------
    ValueError
        If the bytes are not a little-endian CDR DiagnosticArray.
    """
    cursor = _Cursor(payload, "DiagnosticArray")
    sec, nanosec = cursor.unpack(_TIME, 4)
    frame_id = cursor.string()
    statuses = []
    for _ in range(cursor.unpack(_UINT32_STRUCT, 4)[0]):
        (level,) = cursor.unpack(_BYTE, 1)
        name, message, hardware_id = cursor.string(), cursor.string(), cursor.string()
        values = tuple((cursor.string(), cursor.string()) for _ in range(cursor.unpack(_UINT32_STRUCT, 4)[0]))
        statuses.append(DiagnosticStatusFields(level, name, message, hardware_id, values))
    return DiagnosticArrayFields(sec * 1_000_000_000 + nanosec, frame_id, tuple(statuses))


@dataclass(frozen=True)
class ParameterEventFields:
    """A decoded ``rcl_interfaces/msg/ParameterEvent``: ``stamp`` in ns, the node's fully qualified name, the new
    and changed parameters as (name, value) with Python values (None: not set), the deleted parameters' names."""

    stamp_ns: int
    node: str
    new_parameters: tuple[tuple[str, object], ...]
    changed_parameters: tuple[tuple[str, object], ...]
    deleted_parameters: tuple[str, ...]


_INT64 = struct.Struct("<q")
_BOOL_AND_TYPE = struct.Struct("<BB")


def _parameter_value(cursor: _Cursor) -> object:
    """One ``rcl_interfaces/msg/ParameterValue``: the field its ``type`` names (1 bool … 9 string[])."""
    kind, boolean_value = cursor.unpack(_BOOL_AND_TYPE, 1)
    (integer_value,) = cursor.unpack(_INT64, 8)
    (double_value,) = cursor.unpack(_DOUBLE, 8)
    string_value = cursor.string()

    def sequence(read) -> list:
        return [read() for _ in range(cursor.unpack(_UINT32_STRUCT, 4)[0])]

    arrays = [sequence(lambda: cursor.unpack(_BYTE, 1)[0]), sequence(lambda: cursor.unpack(_BYTE, 1)[0] != 0),
              sequence(lambda: cursor.unpack(_INT64, 8)[0]), sequence(lambda: cursor.unpack(_DOUBLE, 8)[0]),
              sequence(cursor.string)]
    values = [None, boolean_value != 0, integer_value, double_value, string_value, bytes(arrays[0]), *arrays[1:]]
    if kind >= len(values):
        raise ValueError(f"ParameterEvent payload has a parameter of unknown type {kind}")
    return values[kind]


def decode_parameter_event(payload: bytes) -> ParameterEventFields:
    """Decode CDR bytes of an ``rcl_interfaces/msg/ParameterEvent`` (what a node publishes on ``/parameter_events``).

    Raises
    ------
    ValueError
        If the bytes are not a little-endian CDR ParameterEvent.
    """
    cursor = _Cursor(payload, "ParameterEvent")
    sec, nanosec = cursor.unpack(_TIME, 4)
    node = cursor.string()

    def parameters() -> tuple[tuple[str, object], ...]:
        return tuple((cursor.string(), _parameter_value(cursor)) for _ in range(cursor.unpack(_UINT32_STRUCT, 4)[0]))

    new, changed, deleted = parameters(), parameters(), parameters()
    return ParameterEventFields(sec * 1_000_000_000 + nanosec, node, new, changed, tuple(name for name, _ in deleted))
