"""Read rosbag2 MCAP bags (a bag directory or a single ``.mcap`` file), with clear errors for damaged files.

A complete file is read through its summary (indexes, statistics) in log-time order. A file without a usable
footer or summary (a recording that was killed, a truncated copy) or with a damaged chunk raises
:class:`BagError` naming the file and the damage. ``recover=True`` reads the intact part instead: the records are
scanned sequentially from the start of the file (file order), damaged chunks whose framing is intact are skipped
with a warning, and reading stops where the file stops making sense.
"""

from __future__ import annotations

import itertools
import logging
import os
import struct
import zlib
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from operator import itemgetter
from pathlib import Path
from typing import IO, Any

import yaml
from mcap.exceptions import EndOfFile, McapError
from mcap.reader import SeekingReader
from mcap.records import Channel, Chunk, ChunkIndex, DataEnd, Footer, Message, Schema
from mcap.stream_reader import MAGIC_SIZE, StreamReader, breakup_chunk

from frictiondamper_ros.bag import yaml_text
from frictiondamper_ros.bag.qos import QosProfile, parse_qos_profiles
from frictiondamper_ros.bag.typesupport import UnknownMessageTypeError, message_class, message_serialization
from frictiondamper_ros.bag.writer import normalize_topic_name

__all__ = ["BagError", "BagMessage", "BagReader", "TopicInfo"]

_LOG = logging.getLogger(__name__)
_MAGIC = b"\x89MCAP0\r\n"

try:  # the zstd errors the mcap library lets through when a compressed chunk is damaged
    from zstandard import ZstdError as _ZstdError
except ImportError:  # pragma: no cover - zstandard is a dependency
    _ZstdError = ValueError  # type: ignore[assignment,misc]
_RECORD_ERRORS = (McapError, struct.error, ValueError, UnicodeDecodeError, KeyError, IndexError, OverflowError,
                  MemoryError, OSError, _ZstdError,
                  zlib.error)


class BagError(RuntimeError):
    """A bag cannot be read as asked; the message names the file and what is wrong with it."""


@dataclass(frozen=True)
class TopicInfo:
    """One topic of a bag.

    Attributes
    ----------
    name : str
        Fully qualified topic name.
    type_name : str
        ``pkg/msg/Type``.
    message_count : int
        Messages in the (readable part of the) bag.
    serialization_format : str
        ``cdr`` for ROS 2.
    offered_qos_profiles : tuple of QosProfile
        What the publishers offered while recording.
    type_description_hash : str
        ``RIHS01_...`` or ``""``.
    """

    name: str
    type_name: str
    message_count: int
    serialization_format: str = "cdr"
    offered_qos_profiles: tuple[QosProfile, ...] = ()
    type_description_hash: str = ""


@dataclass(frozen=True, slots=True)
class BagMessage:
    """One recorded message.

    Attributes
    ----------
    topic, type_name : str
        Topic and ``pkg/msg/Type``.
    log_time_ns : int
        Receive time [ns since the epoch] (rosbag2's ``recv_timestamp``).
    publish_time_ns : int
        Source time [ns] (rosbag2's ``send_timestamp``).
    data : bytes
        The CDR-serialized message.
    message : object or None
        The deserialized message (``deserialize=True``), else None.
    """

    topic: str
    type_name: str
    log_time_ns: int
    publish_time_ns: int
    data: bytes = field(repr=False)
    message: Any = field(default=None, repr=False)


def _size_text(size: int) -> str:
    if size >= 1_000_000:
        return f"{size / 1e6:.1f} MB"
    if size >= 1_000:
        return f"{size / 1e3:.1f} kB"
    return f"{size} bytes"


@dataclass
class _Damage:
    offset: int
    description: str
    fatal: bool  # reading cannot go on past it


@dataclass
class _FileIndex:
    path: Path
    size: int
    schemas: dict[int, Schema]
    channels: dict[int, Channel]
    counts: dict[int, int]
    start_ns: int | None
    end_ns: int | None
    indexed: bool  # complete summary: read in log-time order through the indexes
    damage: list[_Damage]
    chunks: list[ChunkIndex] = field(default_factory=list)

    @property
    def message_count(self) -> int:
        return sum(self.counts.values())


def _scan(stream: IO[bytes], size: int, path: Path) -> Iterator[Schema | Channel | Message | _Damage]:
    """Yield the schemas, channels and messages of a file in file order, then a _Damage if it is damaged."""
    stream.seek(0)
    reader = StreamReader(stream, skip_magic=False, emit_chunks=True, record_size_limit=max(size, 1))
    records = reader.records
    while True:
        offset = stream.tell()
        try:
            record = next(records)
        except StopIteration:
            return
        except _RECORD_ERRORS as error:
            if offset >= size or isinstance(error, EndOfFile) or stream.tell() >= size:  # ran out of file
                yield _Damage(offset, f"truncated at {_size_text(size)} (no footer)", True)
            else:
                yield _Damage(offset, f"corrupted record at byte {offset} ({error or type(error).__name__})", True)
            return
        if isinstance(record, Chunk):
            try:
                inner = breakup_chunk(record, validate_crc=True)
            except _RECORD_ERRORS as error:
                yield _Damage(offset, f"corrupted chunk at byte {offset} ({error or type(error).__name__})", False)
                continue
            yield from (item for item in inner if isinstance(item, Schema | Channel | Message))
        elif isinstance(record, Schema | Channel | Message):
            yield record
        elif isinstance(record, Footer | DataEnd):
            continue


_MESSAGE_OPCODE = 0x05
_CHUNK_OPCODE = 0x06
_MESSAGE_HEADER = struct.Struct("<HIQQ")  # channel id, sequence, log time, publish time
_RECORD_HEADER = struct.Struct("<BQ")  # opcode, length


def _read_chunk(stream: IO[bytes], chunk: ChunkIndex, scratch: bytearray) -> bytes:
    """Decompressed, CRC-checked records of the chunk at ``chunk`` (raises ValueError if damaged).

    The compressed bytes are read into ``scratch``, which is grown as needed and reused from chunk to chunk, and
    decompressed from a view of it: no buffer allocated and copied per chunk.
    """
    stream.seek(chunk.chunk_start_offset)
    size_needed = chunk.chunk_length
    if len(scratch) < size_needed:
        scratch.extend(bytes(size_needed - len(scratch)))
    raw = memoryview(scratch)[:size_needed]
    got = stream.readinto(raw)
    if got != size_needed or raw[0] != _CHUNK_OPCODE:
        raise ValueError(f"no chunk record at byte {chunk.chunk_start_offset}")
    size, crc, name_length = struct.unpack_from("<QII", raw, 25)
    start = 41 + name_length
    compression = bytes(raw[41:start]).decode("utf-8")
    (length,) = struct.unpack_from("<Q", raw, start)
    compressed = raw[start + 8:start + 8 + length]  # no copy
    if compression == "zstd":
        import zstandard

        data = zstandard.decompress(compressed, size)
    elif compression == "lz4":
        import lz4.frame  # type: ignore[import-not-found]

        data = lz4.frame.decompress(compressed)
    elif compression:
        raise ValueError(f"unsupported chunk compression {compression!r}")
    else:
        data = bytes(compressed)  # the records must outlive the scratch buffer
    if len(data) != size:
        raise ValueError(f"chunk of {len(data)} bytes, {size} announced")
    if crc and zlib.crc32(data) != crc:
        raise ValueError(f"CRC mismatch (expected {crc:#010x}, calculated {zlib.crc32(data):#010x})")
    return data


def _chunk_messages(data: bytes, wanted: set[int], start: int | None, end: int | None, views: bool = False
                    ) -> list[tuple[int, int, int, bytes]]:
    """(log time, channel id, publish time, payload) of the wanted messages of a chunk, in log-time order; the
    payloads are copies, or with ``views`` read-only memoryviews into ``data`` (which they keep alive)."""
    view = memoryview(data)
    copy = memoryview.tobytes if not views else None
    out = []
    position, total = 0, len(data)
    while position < total:
        opcode, length = _RECORD_HEADER.unpack_from(view, position)
        body = position + 9
        if opcode == _MESSAGE_OPCODE:
            channel_id, _sequence, log_time, publish_time = _MESSAGE_HEADER.unpack_from(view, body)
            if channel_id in wanted and (start is None or log_time >= start) and (end is None or log_time < end):
                payload = view[body + 22:body + length]
                out.append((log_time, channel_id, publish_time, payload if copy is None else copy(payload)))
        position = body + length
    if position != total:
        raise ValueError("records overrun the chunk")
    out.sort(key=itemgetter(0))  # stable: equal log times keep file order
    return out


def _index_file(path: Path, recover: bool) -> _FileIndex:
    try:
        size = path.stat().st_size
        stream = open(path, "rb")  # noqa: SIM115 - closed below
    except OSError as error:
        raise BagError(f"{path}: cannot open ({error.strerror or error})") from error
    with stream:
        head = stream.read(MAGIC_SIZE)
        if head != _MAGIC:
            what = "empty file" if not head else f"not an MCAP file (starts with {head[:8]!r})"
            raise BagError(f"{path}: {what}")
        summary = None
        problem = ""
        stream.seek(max(size - MAGIC_SIZE, 0))
        try:
            if size < 2 * MAGIC_SIZE or stream.read(MAGIC_SIZE) != _MAGIC:
                raise McapError("no closing magic")
            stream.seek(0)
            summary = SeekingReader(stream, validate_crcs=True, record_size_limit=max(size, 1)).get_summary()
            if summary is None:
                problem = "no summary section"
            elif summary.statistics is None or (summary.statistics.message_count and not summary.chunk_indexes):
                problem, summary = "summary without statistics or chunk indexes", None
        except _RECORD_ERRORS:
            summary, problem = None, "no footer"
        if summary is not None:
            stats = summary.statistics
            assert stats is not None
            return _FileIndex(
                path, size, dict(summary.schemas), dict(summary.channels), dict(stats.channel_message_counts),
                stats.message_start_time if stats.message_count else None,
                stats.message_end_time if stats.message_count else None, True, [], list(summary.chunk_indexes),
            )
        # No usable summary: index by scanning what is there.
        schemas: dict[int, Schema] = {}
        channels: dict[int, Channel] = {}
        counts: dict[int, int] = {}
        start = end = None
        damage: list[_Damage] = []
        for item in _scan(stream, size, path):
            if isinstance(item, _Damage):
                damage.append(item)
            elif isinstance(item, Schema):
                schemas[item.id] = item
            elif isinstance(item, Channel):
                channels[item.id] = item
                counts.setdefault(item.id, 0)
            else:
                counts[item.channel_id] = counts.get(item.channel_id, 0) + 1
                start = item.log_time if start is None else min(start, item.log_time)
                end = item.log_time if end is None else max(end, item.log_time)
        readable = sum(counts.values())
        if not damage and problem != "no footer":
            # A file written without a summary is not damaged; it just has to be read sequentially.
            return _FileIndex(path, size, schemas, channels, counts, start, end, False, [])
        if not damage:
            damage.append(_Damage(size, "footer or summary unreadable", False))
        if not recover:
            first = damage[0]
            raise BagError(f"{path}: {first.description}; {readable} messages readable with recover=True")
        for item in damage:
            _LOG.warning("%s: %s; reading the intact part (%d messages)", path, item.description, readable)
        return _FileIndex(path, size, schemas, channels, counts, start, end, False, damage)


def _sequential(chunks: list[ChunkIndex]) -> bool:
    """Whether the chunks' time ranges follow each other (touching allowed) once sorted by start time."""
    ordered = sorted(chunks, key=lambda c: (c.message_start_time, c.chunk_start_offset))
    return all(b.message_start_time >= a.message_end_time for a, b in itertools.pairwise(ordered))


def _read_metadata(metadata_path: Path) -> dict[str, Any] | None:
    """The ``rosbag2_bagfile_information`` mapping of a metadata.yaml (None, with a warning, when unreadable)."""
    try:
        loaded = yaml_text.load(metadata_path.read_text(encoding="utf-8"))
    except (yaml.YAMLError, OSError, UnicodeDecodeError) as error:
        _LOG.warning("%s: unreadable (%s); using the .mcap files in the directory", metadata_path, error)
        return None
    metadata = loaded.get("rosbag2_bagfile_information") if isinstance(loaded, dict) else None
    return metadata if isinstance(metadata, dict) else None


def _bag_files(path: Path) -> list[Path]:
    if path.is_file():
        return [path]
    if not path.is_dir():
        raise BagError(f"{path}: no such bag (neither a directory nor an .mcap file)")
    metadata_path = path / "metadata.yaml"
    listed = None
    if metadata_path.is_file():
        metadata = _read_metadata(metadata_path)
        if metadata is not None and metadata.get("relative_file_paths"):
            listed = (str(metadata.get("storage_identifier", "mcap")),
                      [str(name) for name in metadata["relative_file_paths"]])
    files: list[Path] = []
    if listed is not None:
        storage, names = listed
        if storage != "mcap":
            raise BagError(f"{path}: storage {storage!r} is not mcap")
        files = [path / name for name in names]
        missing = [str(file) for file in files if not file.is_file()]
        if missing:
            raise BagError(f"{path}: metadata.yaml lists missing file(s) {', '.join(missing)}")
    else:
        files = sorted(path.glob("*.mcap"))
    if not files:
        raise BagError(f"{path}: no .mcap file in the bag directory")
    return files


class BagReader:
    """Read a rosbag2 MCAP bag.

    Parameters
    ----------
    path : str or Path
        A bag directory (``metadata.yaml`` + ``.mcap`` files) or one ``.mcap`` file.
    recover : bool
        Read the intact part of damaged files instead of raising :class:`BagError`.

    Raises
    ------
    BagError
        If a file is missing, not MCAP, truncated or corrupted (and ``recover`` is false).
    """

    def __init__(self, path: str | os.PathLike[str], *, recover: bool = False) -> None:
        self.path = Path(path)
        self.recover = recover
        self._files = [_index_file(file, recover) for file in _bag_files(self.path)]
        self._classes: dict[str, type | None] = {}
        self._metadata: dict[str, Any] | bool | None = False  # not read yet

    @property
    def metadata(self) -> dict[str, Any] | None:
        """The bag directory's ``metadata.yaml`` (its ``rosbag2_bagfile_information`` mapping), read on first use;
        None for a single ``.mcap`` file or without a readable metadata.yaml."""
        if self._metadata is False:
            metadata_path = self.path / "metadata.yaml"
            self._metadata = _read_metadata(metadata_path) if self.path.is_dir() and metadata_path.is_file() else None
        return self._metadata  # type: ignore[return-value]

    # -- summary ------------------------------------------------------------------------------------------------
    @property
    def files(self) -> tuple[Path, ...]:
        """The ``.mcap`` files, in reading order."""
        return tuple(index.path for index in self._files)

    @property
    def damaged(self) -> tuple[str, ...]:
        """Descriptions of damage found (only with ``recover=True``; otherwise damage raises)."""
        return tuple(f"{index.path}: {item.description}" for index in self._files for item in index.damage)

    @property
    def topics(self) -> dict[str, TopicInfo]:
        """Topic name -> :class:`TopicInfo`, in channel order."""
        topics: dict[str, TopicInfo] = {}
        for index in self._files:
            for channel_id, channel in index.channels.items():
                schema = index.schemas.get(channel.schema_id)
                count = index.counts.get(channel_id, 0)
                known = topics.get(channel.topic)
                if known is not None:
                    topics[channel.topic] = TopicInfo(
                        known.name, known.type_name, known.message_count + count, known.serialization_format,
                        known.offered_qos_profiles, known.type_description_hash,
                    )
                    continue
                try:
                    qos = parse_qos_profiles(channel.metadata.get("offered_qos_profiles"))
                except (ValueError, yaml.YAMLError) as error:
                    _LOG.warning("%s: topic %s: unreadable offered_qos_profiles (%s)", index.path, channel.topic,
                                 error)
                    qos = ()
                topics[channel.topic] = TopicInfo(
                    name=channel.topic,
                    type_name=schema.name if schema is not None else "",
                    message_count=count,
                    serialization_format=channel.message_encoding,
                    offered_qos_profiles=qos,
                    type_description_hash=channel.metadata.get("topic_type_hash", ""),
                )
        return topics

    @property
    def message_count(self) -> int:
        """Messages in the (readable part of the) bag."""
        return sum(index.message_count for index in self._files)

    @property
    def start_time_ns(self) -> int | None:
        """Earliest log time [ns], None for a bag without messages."""
        times = [index.start_ns for index in self._files if index.start_ns is not None]
        return min(times) if times else None

    @property
    def end_time_ns(self) -> int | None:
        """Latest log time [ns], None for a bag without messages."""
        times = [index.end_ns for index in self._files if index.end_ns is not None]
        return max(times) if times else None

    @property
    def duration_ns(self) -> int:
        """Latest minus earliest log time [ns] (0 without messages)."""
        start, end = self.start_time_ns, self.end_time_ns
        return 0 if start is None or end is None else end - start

    # -- messages -----------------------------------------------------------------------------------------------
    def _class_for(self, topic: str, type_name: str, encoding: str) -> type | None:
        if topic not in self._classes:
            cls: type | None = None
            if encoding != "cdr":
                _LOG.warning("skipping topic %s: message encoding %r is not cdr", topic, encoding)
            else:
                try:
                    cls = message_class(type_name)
                except (UnknownMessageTypeError, ValueError) as error:
                    _LOG.warning("skipping topic %s: %s", topic, error)
            self._classes[topic] = cls
        return self._classes[topic]

    def messages(
        self,
        topics: Iterable[str] | str | None = None,
        start: int | None = None,
        end: int | None = None,
        deserialize: bool = True,
        views: bool = False,
    ) -> Iterator[BagMessage]:
        """Iterate over messages.

        Parameters
        ----------
        topics : str or iterable of str, optional
            Only these topics (``vibration`` and ``/vibration`` are the same); all by default.
        start, end : int, optional
            Log-time window ``[start, end)`` [ns since the epoch].
        deserialize : bool
            Also deserialize each message into its generated class (needs a ROS installation: see
            :func:`~frictiondamper_ros.bag.typesupport.message_serialization`). Topics whose type cannot be
            imported are skipped with one warning each; with ``deserialize=False`` every topic is yielded.
        views : bool
            ``data`` as a read-only memoryview into the decompressed chunk (which it keeps alive) instead of a
            copy, where the file is read chunk by chunk: for readers that only decode it.

        Yields
        ------
        BagMessage
            In log-time order for complete files, in file order with ``recover=True`` on a damaged file.

        Raises
        ------
        BagError
            When a damaged chunk is met (and ``recover`` is false).
        """
        wanted = None
        if topics is not None:
            wanted = {normalize_topic_name(topics)} if isinstance(topics, str) else {
                normalize_topic_name(t) for t in topics}
        deserialize_message = None
        if deserialize:
            deserialize_message = message_serialization().deserialize
        for index in self._files:
            for schema, channel, log_time, publish_time, data in self._iterate_file(index, wanted, start, end, views):
                type_name = schema.name if schema is not None else ""
                message = None
                if deserialize_message is not None:
                    cls = self._class_for(channel.topic, type_name, channel.message_encoding)
                    if cls is None:
                        continue
                    try:
                        message = deserialize_message(data, cls)
                    except Exception as error:  # the C extension raises plain exceptions on bad CDR
                        raise BagError(
                            f"{index.path}: message on {channel.topic} at log time {log_time} does not "
                            f"deserialize as {type_name} ({error})"
                        ) from error
                yield BagMessage(channel.topic, type_name, log_time, publish_time, data, message)

    def _iterate_file(
        self, index: _FileIndex, wanted: set[str] | None, start: int | None, end: int | None, views: bool = False
    ) -> Iterator[tuple[Schema | None, Channel, int, int, bytes]]:
        try:
            stream = open(index.path, "rb")  # noqa: SIM115 - closed below
        except OSError as error:
            raise BagError(f"{index.path}: cannot open ({error.strerror or error})") from error
        with stream:
            if index.indexed and not self.recover and _sequential(index.chunks):
                # Chunks that follow each other in time (what recorders write): chunk by chunk, no global merge.
                wanted_ids = {cid for cid, ch in index.channels.items() if wanted is None or ch.topic in wanted}
                scratch = bytearray()
                for chunk in sorted(index.chunks, key=lambda c: (c.message_start_time, c.chunk_start_offset)):
                    if (end is not None and chunk.message_start_time >= end) or (
                            start is not None and chunk.message_end_time < start):
                        continue
                    if chunk.message_index_offsets and not wanted_ids.intersection(chunk.message_index_offsets):
                        continue
                    try:
                        records = _chunk_messages(_read_chunk(stream, chunk, scratch), wanted_ids, start, end, views)
                    except _RECORD_ERRORS as error:
                        raise BagError(
                            f"{index.path}: corrupted chunk at byte {chunk.chunk_start_offset} ({error}); the intact "
                            f"part is readable with recover=True"
                        ) from error
                    for log_time, channel_id, publish_time, data in records:
                        channel = index.channels[channel_id]
                        yield index.schemas.get(channel.schema_id), channel, log_time, publish_time, data
                return
            if index.indexed and not self.recover:
                reader = SeekingReader(stream, validate_crcs=True, record_size_limit=max(index.size, 1))
                iterator = reader.iter_messages(topics=wanted, starting_at=start, ending_before=end)
                while True:
                    try:
                        item = next(iterator)
                    except StopIteration:
                        return
                    except _RECORD_ERRORS as error:
                        raise BagError(
                            f"{index.path}: corrupted chunk ({error or type(error).__name__}); the intact part is "
                            f"readable with recover=True"
                        ) from error
                    schema, channel, record = item
                    yield schema, channel, record.log_time, record.publish_time, record.data
            schemas = dict(index.schemas)
            channels = dict(index.channels)
            for item in _scan(stream, index.size, index.path):
                if isinstance(item, _Damage):
                    if not self.recover:
                        raise BagError(f"{index.path}: {item.description}; the intact part is readable with "
                                       f"recover=True")
                    continue  # already reported when indexing
                if isinstance(item, Schema):
                    schemas[item.id] = item
                elif isinstance(item, Channel):
                    channels[item.id] = item
                else:
                    channel = channels.get(item.channel_id)
                    if channel is None:
                        continue
                    if wanted is not None and channel.topic not in wanted:
                        continue
                    if (start is not None and item.log_time < start) or (end is not None and item.log_time >= end):
                        continue
                    yield schemas.get(channel.schema_id), channel, item.log_time, item.publish_time, item.data

    def verify(self) -> None:
        """Read every chunk and check its CRC; raise :class:`BagError` on the first damage found."""
        for index in self._files:
            with open(index.path, "rb") as stream:
                for item in _scan(stream, index.size, index.path):
                    if isinstance(item, _Damage):
                        raise BagError(f"{index.path}: {item.description}")

    def __enter__(self) -> BagReader:
        return self

    def __exit__(self, *exc_info: object) -> None:
        pass
