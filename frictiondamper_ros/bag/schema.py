"""Message-definition text and type hashes exactly as rosbag2 stores them in MCAP schemas.

rosbag2 (``rosbag2_cpp/src/rosbag2_cpp/message_definitions/local_message_definition_source.cpp``, Jazzy) builds
the schema data of a topic type like this, and :func:`message_definition` follows it step by step:

1. Read the root type's ``share/<pkg>/msg/<Type>.msg`` verbatim (comments, blank lines and final newline kept).
2. Find its dependencies with the regular expression ``(?:^|\\n)\\s*([a-zA-Z0-9_/]+)(?:\\[[^\\]]*\\])?\\s+``
   applied to the raw text; drop the primitive types (``bool byte char float32 float64 int8 uint8 int16 uint16
   int32 uint32 int64 uint64 string``); a name without ``/`` gets the enclosing package prepended
   (``MultiArrayLayout`` in std_msgs becomes ``std_msgs/MultiArrayLayout``). The names go into a ``std::set``, so
   they come out sorted by byte value.
3. Depth first, for each dependency not seen before anywhere in the tree (one set for the whole definition; the
   root itself is not in it): append ``"\\n"``, a line of 80 ``=``, ``"MSG: " + name + "\\n"`` and the dependency's
   own text with its dependencies expanded the same way.
4. If some ``.msg`` file is missing, start again with ``.idl`` files: the text then opens with the delimiter
   ``IDL: <root type>`` and dependencies come from ``#include`` lines; the encoding is ``ros2idl``.

The delimiter names dependencies as they were found (``std_msgs/MultiArrayLayout``, without ``/msg/``).
"""

from __future__ import annotations

import json
import os
import re
import sys
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from frictiondamper_ros.bag.typesupport import normalize_type_name, split_type_name
from frictiondamper_ros.errors import RecordingError

__all__ = [
    "DefinitionNotFoundError",
    "MessageDefinition",
    "message_definition",
    "package_share_directory",
    "type_description_hash",
]

#: rosbag2's ROSBAG2_CPP_LOCAL_MESSAGE_DEFINITION_SOURCE_MAX_RECURSION_DEPTH.
MAX_RECURSION_DEPTH = 50
DELIMITER_RULE = "=" * 80 + "\n"

_MSG_FIELD_TYPE = re.compile(r"(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+")
_IDL_INCLUDE = re.compile(r"""(?:^|\n)#include\s+(?:"|<)([a-zA-Z0-9_/]+)\.idl(?:"|>)""")
_PRIMITIVE_TYPES = frozenset(
    ["bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64",
     "uint64", "string"]
)


class DefinitionNotFoundError(RecordingError, LookupError):
    """No ``.msg`` (or ``.idl``) file for a type in any share directory."""


@dataclass(frozen=True)
class MessageDefinition:
    """Schema of one topic type as rosbag2 writes it.

    Attributes
    ----------
    type_name : str
        ``pkg/msg/Type`` (the MCAP schema name).
    encoding : str
        ``ros2msg`` or ``ros2idl`` (the MCAP schema encoding).
    text : str
        The full definition (the MCAP schema data, UTF-8).
    """

    type_name: str
    encoding: str
    text: str


#: The definitions of the types this package writes (std_msgs, diagnostic_msgs, builtin_interfaces; Apache-2.0,
#: see ``interfaces/README.md``), for installs without the ROS message packages.
SHIPPED_INTERFACES = Path(__file__).resolve().parent / "interfaces"


def package_share_directory(package: str) -> Path:
    """Return ``share/<package>`` from the ament index, else from ``sys.prefix/share``, else the shipped copy.

    The installed ROS package wins, so a bag written on a ROS machine carries that machine's definitions; the copy
    under :data:`SHIPPED_INTERFACES` is the same text as Jazzy's and serves the pure (``pip install``) installs.

    Raises
    ------
    DefinitionNotFoundError
        If no location has the package.
    """
    if os.environ.get("AMENT_PREFIX_PATH"):
        try:
            from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

            try:
                return Path(get_package_share_directory(package))
            except (PackageNotFoundError, OSError, ValueError):
                pass
        except ImportError:
            pass
    candidate = Path(sys.prefix, "share", package)
    if candidate.is_dir():
        return candidate
    if (SHIPPED_INTERFACES / package).is_dir():
        return SHIPPED_INTERFACES / package
    raise DefinitionNotFoundError(
        f"package {package} not found (no ament index entry, no {candidate}, not among the shipped definitions)")


@lru_cache(maxsize=256)
def _read_interface_file(package: str, interface: str, name: str, extension: str) -> str:
    path = package_share_directory(package) / interface / f"{name}{extension}"
    try:
        # newline="" keeps the bytes as they are (rosbag2 reads the file in binary).
        with open(path, encoding="utf-8", newline="") as stream:
            return stream.read()
    except FileNotFoundError as error:
        raise DefinitionNotFoundError(f"no {path}") from error


def _dependencies(text: str, package: str, extension: str) -> list[str]:
    if extension == ".idl":
        return sorted(set(_IDL_INCLUDE.findall(text)))
    names = set()
    for field_type in _MSG_FIELD_TYPE.findall(text):
        if field_type in _PRIMITIVE_TYPES:
            continue
        names.add(field_type if "/" in field_type else f"{package}/{field_type}")
    return sorted(names)


def _full_text(root: str, extension: str) -> str:
    seen: set[str] = set()
    label = "IDL: " if extension == ".idl" else "MSG: "

    def append_recursive(type_name: str, depth: int) -> str:
        if depth <= 0:
            raise RecursionError(f"reached max recursion depth resolving definition of {root}")
        package, interface, name = split_type_name(type_name)
        text = _read_interface_file(package, interface, name, extension)
        for dependency in _dependencies(text, package, extension):
            if dependency not in seen:
                seen.add(dependency)
                text += "\n" + DELIMITER_RULE + label + dependency + "\n" + append_recursive(dependency, depth - 1)
        return text

    if extension == ".idl":
        return DELIMITER_RULE + label + root + "\n" + append_recursive(root, MAX_RECURSION_DEPTH)
    return append_recursive(root, MAX_RECURSION_DEPTH)


@lru_cache(maxsize=128)
def message_definition(type_name: str) -> MessageDefinition:
    """Build the schema text rosbag2 would store for ``type_name`` (see the module docstring).

    Parameters
    ----------
    type_name : str
        ``pkg/msg/Type`` or ``pkg/Type``.

    Raises
    ------
    DefinitionNotFoundError
        If neither ``.msg`` nor ``.idl`` definitions are installed for the type or one of its dependencies.
    """
    root = normalize_type_name(type_name)
    try:
        return MessageDefinition(root, "ros2msg", _full_text(root, ".msg"))
    except DefinitionNotFoundError as msg_error:
        try:
            return MessageDefinition(root, "ros2idl", _full_text(root, ".idl"))
        except DefinitionNotFoundError:
            raise DefinitionNotFoundError(f"no message definition for {root}: {msg_error}") from None


@lru_cache(maxsize=128)
def type_description_hash(type_name: str) -> str:
    """Return the ``RIHS01_...`` type hash from ``share/<pkg>/msg/<Type>.json``, or ``""`` if not installed.

    rosbag2 Jazzy stores it as channel metadata ``topic_type_hash`` and in metadata.yaml as
    ``type_description_hash``.
    """
    root = normalize_type_name(type_name)
    package, interface, name = split_type_name(root)
    try:
        text = _read_interface_file(package, interface, name, ".json")
        for entry in json.loads(text).get("type_hashes", []):
            if entry.get("type_name") == root:
                return str(entry.get("hash_string", ""))
    except (DefinitionNotFoundError, ValueError, AttributeError):
        pass
    return ""
