"""A tiny block-style YAML emitter that lays out text the way yaml-cpp does for rosbag2.

rosbag2 writes metadata.yaml and the ``offered_qos_profiles`` channel metadata with yaml-cpp: two-space indents,
sequences inside mappings indented under their key, ``""`` for empty strings, ``~`` for null, ``[]``/``{}`` for
empty collections, no trailing newline. Only the value types rosbag2 metadata uses are supported.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence

_PLAIN = re.compile(r"^[A-Za-z0-9_/.][A-Za-z0-9_/.\-]*$")
_RESERVED = frozenset({"~", "null", "Null", "NULL", "true", "True", "TRUE", "false", "False", "FALSE", "y", "n",
                       "yes", "no", "on", "off", "Yes", "No", "On", "Off"})


def _scalar(value: object) -> str:
    if value is None:
        return "~"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        if _PLAIN.match(value) and value not in _RESERVED and not _looks_numeric(value):
            return value
        escaped = value.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
        return f'"{escaped}"'
    raise TypeError(f"unsupported YAML scalar {value!r}")


def _looks_numeric(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


_SCALARS = (str, int, float, bool, bytes, type(None))


def _is_collection(value: object) -> bool:
    if type(value) in _SCALARS:  # most values: no abstract-base-class checks (metadata has hundreds of them)
        return False
    return isinstance(value, Mapping) or (isinstance(value, Sequence) and not isinstance(value, str | bytes))


def _lines(value: object, indent: int) -> list[str]:
    pad = " " * indent
    lines: list[str] = []
    if isinstance(value, Mapping):
        for key, item in value.items():
            if _is_collection(item) and len(item) > 0:  # type: ignore[arg-type]
                lines.append(f"{pad}{key}:")
                lines.extend(_lines(item, indent + 2))
            else:
                lines.append(f"{pad}{key}: {_inline(item)}")
    else:
        for item in value:  # type: ignore[attr-defined]
            if _is_collection(item) and len(item) > 0:
                nested = _lines(item, indent + 2)
                nested[0] = f"{pad}- {nested[0][indent + 2:]}"
                lines.extend(nested)
            else:
                lines.append(f"{pad}- {_inline(item)}")
    return lines


def _inline(value: object) -> str:
    if type(value) in _SCALARS:
        return _scalar(value)
    if isinstance(value, Mapping):
        return "{}"
    if _is_collection(value):
        return "[]"
    return _scalar(value)


def dump(value: object) -> str:
    """Return yaml-cpp-style block YAML for nested dicts, lists and scalars (no trailing newline)."""
    if not _is_collection(value) or len(value) == 0:  # type: ignore[arg-type]
        return _inline(value)
    return "\n".join(_lines(value, 0))
