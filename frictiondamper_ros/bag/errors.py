"""What goes wrong reading a bag: :class:`BagError`, the one exception the reader raises, and the errors the
``mcap`` library lets through when a record is damaged (:data:`RECORD_ERRORS`)."""

from __future__ import annotations

import struct
import zlib

from mcap.exceptions import McapError

from frictiondamper_ros.errors import MissingPathError, RecordingError

__all__ = ["RECORD_ERRORS", "BagError", "MissingBagError", "error_message"]

try:  # the zstd errors the mcap library lets through when a compressed chunk is damaged
    from zstandard import ZstdError as _ZstdError
except ImportError:  # pragma: no cover - zstandard is a dependency
    _ZstdError = ValueError  # type: ignore[assignment,misc]

#: What reading a damaged record (or chunk) through the mcap library can raise.
RECORD_ERRORS = (McapError, struct.error, ValueError, UnicodeDecodeError, KeyError, IndexError, OverflowError,
                 MemoryError, OSError, RuntimeError, _ZstdError, zlib.error)


class BagError(RecordingError, RuntimeError):
    """A bag cannot be read as asked; the message names the file and what is wrong with it."""


class MissingBagError(BagError, MissingPathError):
    """The path names no bag at all (neither a directory nor an ``.mcap`` file): bad input, not a bad recording."""


def error_message(error: BaseException) -> str:
    """An error for people: its message, or its type's name when it has none."""
    return str(error) or type(error).__name__
