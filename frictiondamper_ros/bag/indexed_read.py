"""The seeking read of one ``.mcap`` file through its chunk indexes (:func:`indexed_messages`).

Only chunks that hold a wanted channel in the time window are read, each decompressed and CRC-checked once; the
wanted messages are found through the chunk's message indexes and only they are parsed (the library's record
readers, every record checked against its index entry), or the whole chunk is broken up by the library when it has
no message indexes or they disagree with it. Chunks that follow each other in time are read one at a time; only
chunks overlapping in time are merged.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from io import BytesIO
from operator import attrgetter
from typing import IO

from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import Chunk, ChunkIndex, Message, MessageIndex
from mcap.stream_reader import breakup_chunk, get_chunk_data_stream

from frictiondamper_ros.bag.errors import RECORD_ERRORS
from frictiondamper_ros.bag.mcap_file import pread

__all__ = ["OrderedMessage", "indexed_messages"]

#: One message as the chunk-index reading orders it: (log time, chunk offset, position in the chunk, message); the
#: first three are unique, so sorting these tuples gives log-time order with ties in file order.
OrderedMessage = tuple[int, int, int, Message]


def _in_window(log_time: int, start: int | None, end: int | None) -> bool:
    """``start <= log_time < end`` [ns], either bound None for none."""
    return (start is None or log_time >= start) and (end is None or log_time < end)


def _chunks_to_read(chunk_indexes: Iterable[ChunkIndex], wanted_ids: set[int] | None, start: int | None,
                    end: int | None) -> list[ChunkIndex]:
    """The chunks that can hold a wanted message in ``[start, end)``, by start time (then file order). A chunk
    whose index lists its channels is skipped when none is wanted; one without message indexes cannot be."""
    chunks = [
        chunk for chunk in chunk_indexes
        if (start is None or chunk.message_end_time >= start) and (end is None or chunk.message_start_time < end)
        and (wanted_ids is None or not chunk.message_index_offsets
             or not wanted_ids.isdisjoint(chunk.message_index_offsets))
    ]
    return sorted(chunks, key=attrgetter("message_start_time", "chunk_start_offset"))


def _time_ordered_groups(chunks: list[ChunkIndex]) -> Iterator[list[ChunkIndex]]:
    """``chunks`` (by start time) in groups whose messages all come after those of the groups before in log-time
    order, ties in file order: a chunk starts a new group when it starts after the group ends, or at its end and
    after it in the file. What recorders write (chunks following each other) is a group per chunk."""
    group: list[ChunkIndex] = []
    group_end = group_last_offset = -1  # the group's latest log time and its last chunk in the file
    for chunk in chunks:
        if group and (chunk.message_start_time > group_end or (
                chunk.message_start_time == group_end and chunk.chunk_start_offset > group_last_offset)):
            yield group
            group, group_end, group_last_offset = [], -1, -1
        group.append(chunk)
        group_end = max(group_end, chunk.message_end_time)
        group_last_offset = max(group_last_offset, chunk.chunk_start_offset)
    if group:
        yield group


def _read_chunk_record(stream: IO[bytes], chunk_index: ChunkIndex) -> Chunk:
    """The Chunk record a chunk index points at (compressed as stored)."""
    stream.seek(chunk_index.chunk_start_offset)
    records = ReadDataStream(stream)
    opcode, _length = records.read1(), records.read8()
    if opcode != Opcode.CHUNK:
        raise McapError(f"no chunk record at byte {chunk_index.chunk_start_offset} (opcode {opcode:#04x})")
    return Chunk.read(records)


def _decompressed(chunk: Chunk) -> bytes:
    """A chunk's records, decompressed and CRC-checked by the mcap library."""
    records, size = get_chunk_data_stream(chunk, validate_crc=True)
    return records.read(size)


def _index_entries(stream: IO[bytes], chunk_index: ChunkIndex, channel_ids: set[int]
                   ) -> list[tuple[int, int]] | None:
    """(log time, offset in the chunk) of the messages of ``channel_ids``, from the chunk's message index records,
    sorted (log-time order, ties in chunk order); None when a record is not the message index of its channel,
    exactly as long as it says (the chunk is then read whole). No entry is left out before its message is checked
    against it (:func:`_messages_at`): a damaged time must not drop a message from a time window unseen."""
    block_start = chunk_index.chunk_start_offset + chunk_index.chunk_length
    buffer = BytesIO(pread(stream, block_start, chunk_index.message_index_length))
    records = ReadDataStream(buffer)
    entries: list[tuple[int, int]] = []
    for channel_id in channel_ids:
        try:
            buffer.seek(chunk_index.message_index_offsets[channel_id] - block_start)
            opcode, length = records.read1(), records.read8()
            if opcode != Opcode.MESSAGE_INDEX:
                return None
            before = records.count
            index = MessageIndex.read(records)
        except RECORD_ERRORS:
            return None
        if index.channel_id != channel_id or records.count - before != length:
            return None
        entries += index.records
    entries.sort()
    return entries


def _messages_at(data: bytes, entries: list[tuple[int, int]], channel_ids: set[int]) -> list[Message] | None:
    """The Message records of a chunk's ``data`` at the index ``entries``, parsed by the mcap library; None when
    one is not a message of those channels at the entry's log time (a damaged index: the chunk is read whole)."""
    buffer = BytesIO(data)
    records = ReadDataStream(buffer)
    messages = []
    for log_time, offset in entries:
        try:
            buffer.seek(offset)
            opcode, length = records.read1(), records.read8()
            if opcode != Opcode.MESSAGE or offset + 9 + length > len(data):
                return None
            message = Message.read(records, length)
        except RECORD_ERRORS:
            return None
        if message.log_time != log_time or message.channel_id not in channel_ids:
            return None
        messages.append(message)
    return messages


def _chunk_messages(stream: IO[bytes], chunk_index: ChunkIndex, wanted_ids: set[int] | None, start: int | None,
                    end: int | None) -> list[OrderedMessage]:
    """The wanted messages of one chunk in ``[start, end)``, in log-time order (ties in chunk order): through its
    message indexes when only some of its channels are wanted, else (or when they disagree with the chunk) by
    breaking the whole chunk up."""
    chunk = _read_chunk_record(stream, chunk_index)
    offset = chunk_index.chunk_start_offset
    indexed = chunk_index.message_index_offsets.keys()
    if wanted_ids is not None and indexed and not indexed <= wanted_ids:
        channel_ids = wanted_ids & indexed
        entries = _index_entries(stream, chunk_index, channel_ids)
        messages = _messages_at(_decompressed(chunk), entries, channel_ids) if entries is not None else None
        if messages is not None:
            return [(message.log_time, offset, position, message)
                    for (_, position), message in zip(entries, messages, strict=True)
                    if _in_window(message.log_time, start, end)]
    found = [
        (record.log_time, offset, position, record)
        for position, record in enumerate(breakup_chunk(chunk, validate_crc=True))
        if isinstance(record, Message) and (wanted_ids is None or record.channel_id in wanted_ids)
        and _in_window(record.log_time, start, end)
    ]
    found.sort(key=lambda item: item[:3])
    return found


def indexed_messages(stream: IO[bytes], chunk_indexes: Iterable[ChunkIndex], wanted_ids: set[int] | None,
                      start: int | None, end: int | None) -> Iterator[OrderedMessage]:
    """The wanted messages in ``[start, end)`` of a file with chunk indexes, in log-time order (ties in file order):
    a group of chunks at a time (:func:`_time_ordered_groups`), merged only when they overlap in time."""
    for group in _time_ordered_groups(_chunks_to_read(chunk_indexes, wanted_ids, start, end)):
        if len(group) == 1:
            yield from _chunk_messages(stream, group[0], wanted_ids, start, end)
            continue
        merged = [item for chunk_index in group for item in _chunk_messages(stream, chunk_index, wanted_ids, start,
                                                                            end)]
        merged.sort(key=lambda item: item[:3])
        yield from merged

