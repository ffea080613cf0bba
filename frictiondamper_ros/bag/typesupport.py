"""ROS 2 message type names and classes, without ``rosidl_runtime_py``.

Type names follow rosbag2: ``pkg/msg/Type`` (the short ``pkg/Type`` is accepted and normalised). Message classes
are imported lazily from the generated Python packages (``std_msgs.msg`` ...), and so are the functions that turn
them into CDR bytes and back (:func:`message_serialization`, the ROS installation's). Reading and writing bags as
bytes never needs ROS: the bag layer imports no ROS module of its own accord, only on a caller's request for
message objects.
"""

from __future__ import annotations

import functools
import importlib
import re
from collections.abc import Callable
from typing import Any, NamedTuple

from frictiondamper_ros.errors import RecordingError

_NAME = r"[A-Za-z][A-Za-z0-9_]*"
_TYPE_NAME = re.compile(rf"^({_NAME})/(?:({_NAME})/)?({_NAME})$")


class UnknownMessageTypeError(RecordingError, LookupError):
    """The message type's Python package is not installed (or the name is not a message type)."""


def split_type_name(type_name: str) -> tuple[str, str, str]:
    """Split ``pkg/msg/Type`` (or ``pkg/Type``) into ``(package, interface, type)``.

    Raises
    ------
    ValueError
        If the name is not of the form ``pkg/msg/Type`` or ``pkg/Type``.
    """
    match = _TYPE_NAME.match(type_name) if isinstance(type_name, str) else None
    if match is None:
        raise ValueError(f"type_name must look like 'pkg/msg/Type', got {type_name!r}")
    package, interface, name = match.groups()
    return package, interface or "msg", name


def normalize_type_name(type_name: str) -> str:
    """Return the rosbag2 spelling ``pkg/msg/Type`` of a message type name."""
    package, interface, name = split_type_name(type_name)
    return f"{package}/{interface}/{name}"


def message_class(type_name: str) -> type:
    """Import and return the generated Python class of a message type.

    Raises
    ------
    UnknownMessageTypeError
        If the package or the type is not installed.
    """
    package, interface, name = split_type_name(type_name)
    try:
        module = importlib.import_module(f"{package}.{interface}")
    except ImportError as error:
        raise UnknownMessageTypeError(
            f"unknown message type {type_name}: Python package {package}.{interface} is not installed"
        ) from error
    cls = getattr(module, name, None)
    if not isinstance(cls, type):
        raise UnknownMessageTypeError(f"unknown message type {type_name}: {package}.{interface} has no {name}")
    return cls


def type_name_of(message: Any) -> str:
    """Return ``pkg/msg/Type`` of a generated message instance or class."""
    cls = message if isinstance(message, type) else type(message)
    module = getattr(cls, "__module__", "")
    parts = module.split(".")
    if len(parts) < 2 or parts[1] not in ("msg", "srv", "action"):
        raise TypeError(f"not a generated ROS 2 message: {cls!r}")
    return f"{parts[0]}/{parts[1]}/{cls.__name__}"


class MessageSerialization(NamedTuple):
    """The ROS installation's CDR (de)serialization of generated message objects."""

    serialize: Callable[[Any], bytes]  # message -> CDR bytes
    deserialize: Callable[[bytes, type], Any]  # (CDR bytes, message class) -> message


@functools.cache
def message_serialization() -> MessageSerialization:
    """``serialize_message`` and ``deserialize_message`` of the ROS client library, imported on first use.

    Generated message classes are bound to the client library's C type support, so only it can (de)serialize
    them; like the message packages themselves it is looked up by name (:func:`message_class`), not imported by
    this package, which reads and writes bags without ROS.

    Raises
    ------
    UnknownMessageTypeError
        If the ROS client library is not installed.
    """
    try:
        module = importlib.import_module("rclpy.serialization")
    except ImportError as error:
        raise UnknownMessageTypeError(f"message objects need the ROS 2 client library ({error})") from error
    return MessageSerialization(module.serialize_message, module.deserialize_message)
