"""The messages of one indexed ``.mcap`` file (:func:`file_messages`), read the way its index says:

- **seeking**, through the chunk indexes (:func:`~frictiondamper_ros.bag.indexed_read.indexed_messages`), or
  through :class:`mcap.reader.SeekingReader` for an unchunked file;
- **non-seeking**, through :class:`mcap.reader.NonSeekingReader` (sorted in memory when the file is not in
  log-time order);
- **recovered**, the intact messages of a damaged file through the record scan
  (:func:`~frictiondamper_ros.bag.record_scan.scan_records`), sorted when not in order.

A damaged chunk met on a seeking or non-seeking reading is handed to ``record_damage`` and raised as
:class:`BagError`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO

from mcap.reader import NonSeekingReader, SeekingReader
from mcap.records import Channel, Message, Schema

from frictiondamper_ros.bag.damage import Damage, first_damaged_chunk, indexed_message_count
from frictiondamper_ros.bag.errors import RECORD_ERRORS, BagError, error_message
from frictiondamper_ros.bag.file_index import FileIndex
from frictiondamper_ros.bag.indexed_read import indexed_messages
from frictiondamper_ros.bag.mcap_file import open_mcap
from frictiondamper_ros.bag.record_scan import scan_records

__all__ = ["StoredMessage", "file_messages"]

#: One message as a file gives it: (schema, channel, log time [ns], publish time [ns], CDR data, file).
StoredMessage = tuple[Schema | None, Channel, int, int, bytes, Path]


def file_messages(index: FileIndex, wanted: set[str] | None, start: int | None, end: int | None,
                  record_damage: Callable[[Damage], None]) -> Iterator[StoredMessage]:
    """The messages of the ``wanted`` topics (None: all) in ``[start, end)`` [ns] of one file, in log-time order
    (ties in file order). The file is opened when the iteration starts."""
    if index.reading == "recovered":
        return _salvaged(index, wanted, start, end)
    if index.reading == "seeking" and index.chunk_indexes:
        return _through_chunk_indexes(index, wanted, start, end, record_damage)
    return _through_library_reader(index, wanted, start, end, record_damage)


def _through_library_reader(index: FileIndex, wanted: set[str] | None, start: int | None, end: int | None,
                            record_damage: Callable[[Damage], None]) -> Iterator[StoredMessage]:
    """The wanted messages of an unchunked seeking file or of a non-seeking one, through the mcap library."""
    stream, _ = open_mcap(index.path)
    with stream:
        stream.seek(0)
        if index.reading == "seeking":
            reader: SeekingReader | NonSeekingReader = SeekingReader(
                stream, validate_crcs=True, record_size_limit=max(index.size, 1))
            order = True
        else:
            reader = NonSeekingReader(stream, validate_crcs=True, record_size_limit=max(index.size, 1))
            order = not index.in_order  # sorting in memory only what is not in order already
        iterator = reader.iter_messages(topics=wanted, log_time_order=order, starting_at=start, ending_before=end)
        path = index.path
        while True:
            try:
                schema, channel, record = next(iterator)
            except StopIteration:
                return
            except RECORD_ERRORS as error:
                raise _damaged_on_reading(stream, index, error, record_damage) from error
            yield schema, channel, record.log_time, record.publish_time, record.data, path


def _through_chunk_indexes(index: FileIndex, wanted: set[str] | None, start: int | None, end: int | None,
                           record_damage: Callable[[Damage], None]) -> Iterator[StoredMessage]:
    """The wanted messages of a seeking file, through its chunk indexes."""
    channels, schemas, path = index.channels, index.schemas, index.path
    wanted_ids = None if wanted is None else {cid for cid, ch in channels.items() if ch.topic in wanted}
    stream, _ = open_mcap(path)
    with stream:
        messages = indexed_messages(stream, index.chunk_indexes, wanted_ids, start, end)
        while True:
            try:
                log_time, _, _, message = next(messages)
            except StopIteration:
                return
            except RECORD_ERRORS as error:
                raise _damaged_on_reading(stream, index, error, record_damage) from error
            channel = channels[message.channel_id]
            yield schemas.get(channel.schema_id), channel, log_time, message.publish_time, message.data, path


def _damaged_on_reading(stream: IO[bytes], index: FileIndex, error: BaseException,
                        record_damage: Callable[[Damage], None]) -> BagError:
    """Record the damaged chunk a reading through the library or the summary met; the BagError to raise."""
    stream.seek(0)
    summary = SeekingReader(stream, record_size_limit=max(index.size, 1)).get_summary() \
        if index.reading == "seeking" else None
    found = first_damaged_chunk(stream, summary.chunk_indexes) if summary is not None else None
    if found is None:
        damage = Damage(index.path, 0, "corrupted record", f"unreadable ({error_message(error)})")
    else:
        chunk_index, text = found
        offset = chunk_index.chunk_start_offset
        damage = Damage(index.path, offset, "corrupted chunk", f"corrupted chunk at byte {offset} ({text})",
                        chunk_index.message_start_time, chunk_index.message_end_time,
                        indexed_message_count(stream, chunk_index))
    record_damage(damage)
    return BagError(f"{damage}; the intact part is readable with recover=True")


def _salvaged(index: FileIndex, wanted: set[str] | None, start: int | None, end: int | None
              ) -> Iterator[StoredMessage]:
    """The intact messages of a damaged file (its damage was reported on open), sorted when not in order."""
    stream, _ = open_mcap(index.path)
    with stream:
        records = _salvaged_in_file_order(stream, index, wanted, start, end)
        if not index.in_order:
            records = iter(sorted(records, key=lambda item: item[2]))
        yield from records


def _salvaged_in_file_order(stream: IO[bytes], index: FileIndex, wanted: set[str] | None, start: int | None,
                            end: int | None) -> Iterator[StoredMessage]:
    """The intact messages of a damaged file, in file order."""
    schemas, channels = dict(index.schemas), dict(index.channels)
    for item in scan_records(stream, index.size, index.path, index.chunk_starts):
        if isinstance(item, Message):
            channel = channels.get(item.channel_id)
            if channel is None or (wanted is not None and channel.topic not in wanted):
                continue
            if (start is not None and item.log_time < start) or (end is not None and item.log_time >= end):
                continue
            yield schemas.get(channel.schema_id), channel, item.log_time, item.publish_time, item.data, index.path
        elif isinstance(item, Channel):
            channels[item.id] = item
        elif isinstance(item, Schema):
            schemas[item.id] = item
