"""One ``.mcap`` file as bytes: its magic, the framing of its records, opening it, and positional reads."""

from __future__ import annotations

import os
import struct
from pathlib import Path
from typing import IO

from mcap.stream_reader import MAGIC_SIZE

from frictiondamper_ros.bag.errors import BagError

__all__ = ["CHUNK_OPCODE", "CHUNK_TIMES", "MAGIC", "MAGIC_SIZE", "RECORD_HEADER", "has_closing_magic", "open_mcap",
           "pread"]

MAGIC = b"\x89MCAP0\r\n"
RECORD_HEADER = struct.Struct("<BQ")  # opcode, length
CHUNK_OPCODE = 0x06
CHUNK_TIMES = struct.Struct("<QQ")  # a chunk record's first fields: message start and end time


def open_mcap(path: Path) -> tuple[IO[bytes], int]:
    """The file open for reading, just past its opening magic, and its size [bytes].

    Raises BagError when it cannot be opened, is empty or does not start with the MCAP magic."""
    try:
        size = path.stat().st_size
        stream = open(path, "rb")  # noqa: SIM115 - the caller closes it
    except OSError as error:
        raise BagError(f"{path}: cannot open ({error.strerror or error})") from error
    head = stream.read(MAGIC_SIZE)
    if head != MAGIC:
        stream.close()
        what = "empty file" if not head else f"not an MCAP file (starts with {head[:8]!r})"
        raise BagError(f"{path}: {what}")
    return stream, size


def has_closing_magic(stream: IO[bytes], size: int) -> bool:
    """Whether the file of ``size`` bytes ends with the MCAP magic (after its opening one); moves the stream."""
    stream.seek(size - MAGIC_SIZE if size >= 2 * MAGIC_SIZE else 0)
    return size >= 2 * MAGIC_SIZE and stream.read(MAGIC_SIZE) == MAGIC


def pread(stream: IO[bytes], offset: int, size: int) -> bytes:
    """``size`` bytes at ``offset`` (fewer at the end of the file), leaving the stream's position alone."""
    return os.pread(stream.fileno(), size, offset)
