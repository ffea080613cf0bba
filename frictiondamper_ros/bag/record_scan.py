"""Every record of one ``.mcap`` file in file order, through the mcap library's
:class:`~mcap.stream_reader.StreamReader`, with a :class:`~frictiondamper_ros.bag.damage.Damage` for each damaged
place: what indexes a file without a usable summary, what ``recover=True`` reads, and what ``verify`` checks."""

from __future__ import annotations

from collections.abc import Generator, Iterator
from dataclasses import replace
from pathlib import Path
from typing import IO

from mcap.exceptions import EndOfFile
from mcap.records import Channel, Chunk, DataEnd, Footer, Header, Message, MessageIndex, Schema
from mcap.stream_reader import StreamReader, breakup_chunk

from frictiondamper_ros.bag.damage import Damage, damage_where_reading_stopped
from frictiondamper_ros.bag.errors import RECORD_ERRORS, error_message
from frictiondamper_ros.bag.mcap_file import MAGIC_SIZE, RECORD_HEADER, has_closing_magic, pread

__all__ = ["ScannedRecord", "scan_records"]

#: What :func:`scan_records` yields.
ScannedRecord = Header | Schema | Channel | Message | Chunk | Damage


def _stream_records(stream: IO[bytes], size: int) -> Iterator[object]:
    """The records from the stream's position on, chunks emitted whole."""
    return StreamReader(stream, skip_magic=True, emit_chunks=True, record_size_limit=max(size, 1)).records


def _next_record(records: Iterator[object], stream: IO[bytes], offset: int, limit: int) -> object:
    """The record at ``offset``; EndOfFile when it runs past ``limit`` (the file ends inside it)."""
    record = next(records)
    if stream.tell() >= limit and not isinstance(record, Footer):
        length = RECORD_HEADER.unpack(pread(stream, offset, RECORD_HEADER.size))[1]
        if offset + RECORD_HEADER.size + length > limit:  # read short: the file ends inside it
            raise EndOfFile()
    return record


def _chunk_contents(chunk: Chunk, path: Path, offset: int
                    ) -> Generator[Chunk | Schema | Channel | Message, None, Damage | None]:
    """The chunk, then its schemas, channels and messages; nothing when it does not decompress or check, and
    returns its Damage then (None when it reads)."""
    try:
        inner = breakup_chunk(chunk, validate_crc=True)
    except RECORD_ERRORS as error:
        return Damage(path, offset, "corrupted chunk", f"corrupted chunk at byte {offset} ({error_message(error)})",
                      chunk.message_start_time, chunk.message_end_time)
    yield chunk
    yield from (item for item in inner if isinstance(item, Schema | Channel | Message))
    return None


def scan_records(stream: IO[bytes], size: int, path: Path, chunk_starts: tuple[int, ...] = ()
                 ) -> Iterator[ScannedRecord]:
    """Every record of a file in file order, with a :class:`Damage` for each damaged place: a chunk that does not
    decompress or check (skipped; its messages lost counted from the message indexes that follow it), and where a
    record cannot be read (the end of the reading, unless ``chunk_starts`` holds a later chunk to go on from). A
    Chunk is yielded before its records."""
    complete = has_closing_magic(stream, size)
    limit = size - MAGIC_SIZE if complete else size  # where the data of records must end
    stream.seek(MAGIC_SIZE)
    records = _stream_records(stream, size)
    damaged_chunk: Damage | None = None  # its message indexes follow it
    data_end = False
    while True:
        offset = stream.tell()
        try:
            record = _next_record(records, stream, offset, limit)
        except StopIteration:
            break
        except RECORD_ERRORS as error:
            if damaged_chunk is not None:
                yield damaged_chunk
                damaged_chunk = None
            damage = damage_where_reading_stopped(path, stream, offset, size, complete, error, data_end)
            following = [start for start in chunk_starts if start > offset]
            if not following:
                yield damage
                return
            yield replace(damage, description=f"{damage.description}; read on from the next indexed chunk")
            stream.seek(following[0])
            records = _stream_records(stream, size)
            continue
        if isinstance(record, MessageIndex):
            if damaged_chunk is not None:
                damaged_chunk = replace(damaged_chunk,
                                        messages_lost=(damaged_chunk.messages_lost or 0) + len(record.records))
            continue
        if damaged_chunk is not None:
            yield damaged_chunk
            damaged_chunk = None
        if isinstance(record, Chunk):
            damaged_chunk = yield from _chunk_contents(record, path, offset)
        elif isinstance(record, DataEnd):
            data_end = True
        elif isinstance(record, Header | Schema | Channel | Message):
            yield record
    if damaged_chunk is not None:
        yield damaged_chunk
