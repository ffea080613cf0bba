"""Damage in a bag's files: :class:`Damage` (one damaged place), :class:`Salvage` (what a ``recover=True`` reading
gives), and how a damaged place is found and described: where a sequential read stops, the first chunk of an
indexed file that does not read, and how many messages a chunk's message indexes say it held."""

from __future__ import annotations

from dataclasses import dataclass
from operator import attrgetter
from pathlib import Path
from typing import IO

from mcap.exceptions import EndOfFile, McapError
from mcap.records import Chunk, ChunkIndex, MessageIndex
from mcap.stream_reader import StreamReader, breakup_chunk

from frictiondamper_ros.bag.errors import RECORD_ERRORS, error_message
from frictiondamper_ros.bag.mcap_file import CHUNK_OPCODE, CHUNK_TIMES, RECORD_HEADER, pread

__all__ = ["Damage", "Salvage", "damage_where_reading_stopped", "first_damaged_chunk", "indexed_message_count",
           "lost_channels", "truncated_at"]


@dataclass(frozen=True)
class Damage:
    """One damaged place of a file.

    Attributes
    ----------
    file : Path
        The ``.mcap`` file.
    offset : int
        Byte offset of the damaged record (of the record cut short, for ``truncated``).
    kind : str
        ``corrupted chunk`` (skipped, reading went on), ``corrupted record`` (reading stopped there, or went on at
        the next indexed chunk), ``truncated`` (the file ends there) or ``lost channel`` (messages skipped because
        their channel record was in a damaged part; offset 0).
    description : str
        What was found, for people.
    start_time_ns, end_time_ns : int or None
        Log-time range [ns] of the messages the damaged record held, when its header is readable.
    messages_lost : int or None
        Messages lost there, when an index tells (None: unknown).
    """

    file: Path
    offset: int
    kind: str
    description: str
    start_time_ns: int | None = None
    end_time_ns: int | None = None
    messages_lost: int | None = None

    def __str__(self) -> str:
        return f"{self.file}: {self.description}"


@dataclass(frozen=True)
class Salvage:
    """What a ``recover=True`` reading of a damaged bag gives.

    Attributes
    ----------
    messages_read : int
        Messages readable (and read by :meth:`BagReader.messages`).
    messages_lost : int or None
        Messages lost, from the statistics or indexes of the damaged files; None when they do not tell.
    damage : tuple of Damage
        Every damaged place, file by file, in file order.
    """

    messages_read: int
    messages_lost: int | None
    damage: tuple[Damage, ...]

    def __str__(self) -> str:
        lost = "an unknown number" if self.messages_lost is None else str(self.messages_lost)
        places = "; ".join(str(item) for item in self.damage)
        return f"salvaged {self.messages_read} messages, {lost} lost, in {len(self.damage)} damaged place(s): {places}"


def _size_text(size: int) -> str:
    if size >= 1_000_000:
        return f"{size / 1e6:.1f} MB"
    if size >= 1_000:
        return f"{size / 1e3:.1f} kB"
    return f"{size} bytes"


def truncated_at(path: Path, offset: int, size: int, start_time_ns: int | None = None,
                 end_time_ns: int | None = None, messages_lost: int | None = None) -> Damage:
    """The Damage of a file of ``size`` bytes without a footer, cut short in the record at ``offset``."""
    return Damage(path, offset, "truncated", f"truncated at {_size_text(size)} (no footer)", start_time_ns,
                  end_time_ns, messages_lost)


def lost_channels(path: Path, orphans: dict[int, int]) -> Damage:
    """The Damage of messages skipped because their channel record is lost: channel id -> messages skipped."""
    lost = sum(orphans.values())
    return Damage(path, 0, "lost channel", f"{lost} messages of channel(s) "
                  f"{', '.join(map(str, sorted(orphans)))} skipped: their channel record is lost", messages_lost=lost)


def damage_where_reading_stopped(path: Path, stream: IO[bytes], offset: int, size: int, complete: bool,
                                 error: BaseException | None, data_end: bool) -> Damage:
    """The Damage where a sequential read stops at the record at ``offset``: truncated (the record runs past the
    end of a file without closing magic) or corrupted."""
    head = pread(stream, offset, RECORD_HEADER.size + CHUNK_TIMES.size)
    runs_past_end = len(head) < RECORD_HEADER.size or isinstance(error, EndOfFile)
    start = end = None
    if len(head) >= RECORD_HEADER.size:
        opcode, length = RECORD_HEADER.unpack_from(head)
        runs_past_end = runs_past_end or offset + RECORD_HEADER.size + length > size
        if opcode == CHUNK_OPCODE and len(head) == RECORD_HEADER.size + CHUNK_TIMES.size:
            start, end = CHUNK_TIMES.unpack_from(head, RECORD_HEADER.size)
    if runs_past_end and not complete:
        return truncated_at(path, offset, size, start, end, 0 if data_end else None)
    what = f" ({error_message(error)})" if error is not None else " (runs past the end of the file)"
    return Damage(path, offset, "corrupted record", f"corrupted record at byte {offset}{what}")


def first_damaged_chunk(stream: IO[bytes], chunk_indexes: list[ChunkIndex]) -> tuple[ChunkIndex, str] | None:
    """The first chunk (in file order) that does not read, decompress or check, with the error."""
    for chunk_index in sorted(chunk_indexes, key=attrgetter("chunk_start_offset")):
        stream.seek(chunk_index.chunk_start_offset)
        try:
            chunk = next(StreamReader(stream, skip_magic=True, emit_chunks=True,
                                      record_size_limit=max(chunk_index.chunk_length, 1)).records)
            if not isinstance(chunk, Chunk):
                raise McapError(f"no chunk record at byte {chunk_index.chunk_start_offset}")
            breakup_chunk(chunk, validate_crc=True)
        except RECORD_ERRORS as error:
            return chunk_index, error_message(error)
    return None


def indexed_message_count(stream: IO[bytes], chunk_index: ChunkIndex) -> int | None:
    """Messages in a chunk according to its message index records (None without them or when unreadable)."""
    if not chunk_index.message_index_offsets:
        return None
    total = 0
    for offset in chunk_index.message_index_offsets.values():
        stream.seek(offset)
        try:
            record = next(StreamReader(stream, skip_magic=True,
                                       record_size_limit=max(chunk_index.message_index_length, 1)).records)
        except RECORD_ERRORS:
            return None
        if not isinstance(record, MessageIndex):
            return None
        total += len(record.records)
    return total
