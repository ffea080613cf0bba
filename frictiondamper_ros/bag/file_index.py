"""Indexing one ``.mcap`` file on open: its schemas, channels, per-channel counts and time range, and how it is to
be read: ``seeking`` (from a usable summary, nothing else read), ``non-seeking`` (a complete file whose summary is
missing or partial: scanned once) or ``recovered`` (damaged, with ``recover=True``: scanned, its damage listed)."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import IO

from mcap.reader import SeekingReader
from mcap.records import Channel, Chunk, ChunkIndex, Header, Message, Schema
from mcap.summary import Summary

from frictiondamper_ros.bag.damage import Damage, lost_channels, truncated_at
from frictiondamper_ros.bag.errors import RECORD_ERRORS, BagError
from frictiondamper_ros.bag.mcap_file import has_closing_magic, open_mcap
from frictiondamper_ros.bag.record_scan import scan_records

__all__ = ["FileIndex", "FileInfo", "index_file", "read_summary"]


@dataclass(frozen=True)
class FileInfo:
    """One ``.mcap`` file of a bag, as ``frictiondamper info`` shows it.

    Attributes
    ----------
    path : Path
    size : int
        [bytes].
    profile, library : str
        From the MCAP header (``ros2``, the writing library).
    compression : tuple of str
        Chunk compressions found (``zstd``, ``lz4``, ``""`` for none); empty for an unchunked file.
    chunk_count, message_count : int
    start_time_ns, end_time_ns : int or None
        Log-time range [ns]; None without messages.
    reading : str
        ``seeking`` (through the summary), ``non-seeking`` (sequentially) or ``recovered`` (damaged, stream).
    """

    path: Path
    size: int
    profile: str
    library: str
    compression: tuple[str, ...]
    chunk_count: int
    message_count: int
    start_time_ns: int | None
    end_time_ns: int | None
    reading: str


@dataclass
class FileIndex:
    """What the reader knows of one file after opening it (:func:`index_file`)."""

    path: Path
    size: int
    header: Header
    schemas: dict[int, Schema]
    channels: dict[int, Channel]
    counts: dict[int, int]
    start_ns: int | None
    end_ns: int | None
    reading: str  # "seeking", "non-seeking" or "recovered"
    in_order: bool  # the messages are in log-time order in the file
    compression: tuple[str, ...]
    chunk_count: int
    chunk_starts: tuple[int, ...] = ()  # chunk offsets from a readable summary: where a salvage can go on
    expected_count: int | None = None  # the statistics' message count, when readable
    chunk_indexes: tuple[ChunkIndex, ...] = ()  # a seeking file's, from its summary

    @property
    def message_count(self) -> int:
        return sum(self.counts.values())

    def info(self) -> FileInfo:
        return FileInfo(self.path, self.size, self.header.profile, self.header.library, self.compression,
                        self.chunk_count, self.message_count, self.start_ns, self.end_ns, self.reading)

    def messages_lost(self, damage: list[Damage]) -> int | None:
        """Messages lost to the file's ``damage``: from the statistics when readable, else from the damage."""
        if self.expected_count is not None:
            return max(self.expected_count - self.message_count, 0)
        counts = [item.messages_lost for item in damage]
        return None if any(count is None for count in counts) else sum(c for c in counts if c is not None)


def read_summary(stream: IO[bytes], size: int) -> tuple[Summary | None, Header | None, str]:
    """(summary, header, why the summary cannot be used to read the file through it: "" when it can)."""
    try:
        stream.seek(0)
        reader = SeekingReader(stream, validate_crcs=True, record_size_limit=max(size, 1))
        header = reader.get_header()
        if not has_closing_magic(stream, size):
            return None, header, "no footer"
        summary = reader.get_summary()
    except RECORD_ERRORS:
        return None, None, "no readable footer and summary"
    if summary is None:
        return None, header, "no summary section"
    stats = summary.statistics
    if stats is None:
        return summary, header, "no statistics"
    if sum(stats.channel_message_counts.values()) != stats.message_count:
        return summary, header, "no per-channel message counts"
    referred = {cid for cid, count in stats.channel_message_counts.items() if count}
    referred.update(cid for index in summary.chunk_indexes for cid in index.message_index_offsets)
    if not referred <= summary.channels.keys():
        return summary, header, "channels not repeated in the summary"
    if any(ch.schema_id and ch.schema_id not in summary.schemas for ch in summary.channels.values()):
        return summary, header, "schemas not repeated in the summary"
    if stats.message_count and not summary.chunk_indexes and stats.chunk_count:
        return summary, header, "no chunk indexes"
    return summary, header, ""


def _chunk_starts(summary: Summary | None) -> tuple[int, ...]:
    return tuple(sorted(ci.chunk_start_offset for ci in summary.chunk_indexes)) if summary else ()


def _expected_count(summary: Summary | None) -> int | None:
    return summary.statistics.message_count if summary and summary.statistics else None


def _index_from_summary(path: Path, size: int, header: Header, summary: Summary) -> FileIndex:
    """The index of a file whose summary is usable (:func:`read_summary`)."""
    stats = summary.statistics
    assert stats is not None
    return FileIndex(
        path, size, header, dict(summary.schemas), dict(summary.channels),
        {cid: stats.channel_message_counts.get(cid, 0) for cid in summary.channels},
        stats.message_start_time if stats.message_count else None,
        stats.message_end_time if stats.message_count else None, "seeking", False,
        tuple(sorted({ci.compression for ci in summary.chunk_indexes})), stats.chunk_count,
        _chunk_starts(summary), _expected_count(summary), tuple(summary.chunk_indexes),
    )


def _index_by_scan(stream: IO[bytes], size: int, path: Path, summary: Summary | None, header: Header | None
                   ) -> tuple[FileIndex, list[Damage]]:
    """The index of a file from a scan of all its records (``reading`` left "recovered"), and its damage. A
    summary's channels and schemas serve for messages whose own records are in a damaged chunk."""
    schemas: dict[int, Schema] = dict(summary.schemas) if summary is not None else {}
    channels: dict[int, Channel] = dict(summary.channels) if summary is not None else {}
    counts: dict[int, int] = dict.fromkeys(channels, 0)
    compression: set[str] = set()
    chunk_count = 0
    start = end = last = None
    in_order = True
    damage: list[Damage] = []
    orphans: dict[int, int] = {}  # messages whose channel record is lost (in a damaged chunk)
    chunk_starts = _chunk_starts(summary)
    for item in scan_records(stream, size, path, chunk_starts):
        if isinstance(item, Message):
            if item.channel_id not in channels:
                orphans[item.channel_id] = orphans.get(item.channel_id, 0) + 1
                continue
            counts[item.channel_id] = counts.get(item.channel_id, 0) + 1
            time = item.log_time
            in_order = in_order and (last is None or time >= last)
            last = time
            start = time if start is None or time < start else start
            end = time if end is None or time > end else end
        elif isinstance(item, Channel):
            channels[item.id] = item
            counts.setdefault(item.id, 0)
        elif isinstance(item, Schema):
            schemas[item.id] = item
        elif isinstance(item, Chunk):
            chunk_count += 1
            compression.add(item.compression)
        elif isinstance(item, Header):
            header = item
        else:
            damage.append(item)
            chunk_count += item.kind == "corrupted chunk"
    if orphans:
        damage.append(lost_channels(path, orphans))
    index = FileIndex(path, size, header or Header("", ""), schemas, channels, counts, start, end, "recovered",
                      in_order, tuple(sorted(compression)), chunk_count, chunk_starts, _expected_count(summary))
    return index, damage


def index_file(path: Path, recover: bool) -> tuple[FileIndex, list[Damage]]:
    """Index one file (from its summary when usable and not recovering, else by a scan) and list its damage.

    Raises BagError for damage found on the way when not ``recover``."""
    stream, size = open_mcap(path)
    with stream:
        summary, header, problem = read_summary(stream, size)
        if summary is not None and not problem and not recover:
            assert header is not None
            return _index_from_summary(path, size, header, summary), []
        index, damage = _index_by_scan(stream, size, path, summary, header)
    if damage and not recover:
        raise BagError(f"{path}: {damage[0].description}; {index.message_count} messages readable with recover=True")
    if not damage and problem == "no footer":  # cannot be: the scan found no footer either
        damage.append(truncated_at(path, size, size))
    if damage:
        return index, damage
    if not problem:  # recover=True on an undamaged file: read through the summary after all
        return index_file(path, False)[0], []
    return replace(index, reading="non-seeking"), damage
