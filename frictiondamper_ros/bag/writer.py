"""Write rosbag2-compatible MCAP bags (what ``ros2 bag record -s mcap`` writes, ``ros2 bag play`` reads).

A bag is a directory ``NAME/`` holding ``NAME_0.mcap`` (and, split, ``NAME_1.mcap``, ...) and ``metadata.yaml``.
Each MCAP file has profile ``ros2``;
one schema per type (name ``pkg/msg/Type``, encoding ``ros2msg``, the full definition text of
:mod:`frictiondamper_ros.bag.schema`); one channel per topic (message encoding ``cdr``, metadata
``offered_qos_profiles`` and ``topic_type_hash``); messages with log time = receive time and publish time =
source time; zstd-compressed chunks with message indexes, chunk indexes and statistics (the ``mcap`` library's
defaults); a ``rosbag2`` metadata record holding the serialized bag metadata, as rosbag2 Jazzy writes it.

**Splitting** (``max_bagfile_size``, ``max_bagfile_duration_ns``: ``ros2 bag record -b`` / ``-d``) follows rosbag2's
``SequentialWriter``: before a message is written, the file is closed and the next one opened when the file's bytes
written so far reach ``max_bagfile_size`` (finished chunks count, the open chunk does not: a file overshoots by up to
one chunk and its summary), or when the message's log time is more than ``max_bagfile_duration_ns`` after the
file's first (earliest) one; the message then opens the new file. Every file is a complete MCAP file on its own:
the schemas and channels of every topic registered so far, its own chunk indexes, statistics and ``rosbag2``
record (the bag's metadata up to that file, ``custom_data`` as known when it closed: :attr:`BagWriter.before_split`
may add to it first). metadata.yaml lists every file (``relative_file_paths``, ``files`` with each one's start,
duration and count); it is rewritten at each split, so that a killed recorder leaves it listing every file.

Differences from rosbag2, on purpose: chunks are zstd-compressed (rosbag2's default is uncompressed) and the
message ``sequence`` field is 0. Nothing here reads the wall clock: the same calls with the same message bytes
give the same file. (``rclpy.serialization.serialize_message`` leaves CDR alignment padding uninitialised, so a
message object serialized twice can give different bytes; the simulator encodes its messages itself for that
reason.)

Every finished chunk goes straight to the operating system (no user-space buffer), so a process killed in the
middle of a recording leaves a file whose finished chunks can be read with ``BagReader(path, recover=True)``.
A chunk is finished when it reaches ``chunk_size`` bytes or, with ``chunk_duration_ns``, when it spans that much
log time (or :meth:`BagWriter.end_chunk` finds it that old): what a kill can lose is bounded in time as well as
in bytes. A closed file of a split bag is complete: a kill can only damage the file being written.

**Memory.** What the writer keeps grows with the number of chunks, not of messages: the ``mcap`` library keeps one
chunk index per finished chunk for the summary it writes on :meth:`BagWriter.close` (rosbag2's C++ writer keeps
the same, for the same footer). In Python that is ~620 bytes per chunk (a dataclass, its dict of message-index
offsets and their integers), RSS and traced heap alike (``benchmarks/bench_writer_memory.py``: 615-621 B per chunk
at 100 and at 200 messages/s, 3 and 1.5 B per message). With 1 s chunks that is ~2.2 MB per hour of recording;
per-chunk message indexes and per-message state are freed as each chunk is written. A split frees the closed
file's chunk indexes: split, the memory is bounded by one file's chunks.

A *staged* writer (``staged=True``, for results derived from other files) writes a hidden
``.NAME_0.mcap.partial`` and gives it its name, with metadata.yaml, only when :meth:`BagWriter.close` finishes
it; :meth:`BagWriter.abort` (and leaving the ``with`` block on an exception) deletes it. A failed run leaves no
bag, and an existing bag it was to replace untouched. A staged bag is not split (one file takes its name at once).
"""

from __future__ import annotations

import contextlib
import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any

from mcap.writer import CompressionType, Writer

from frictiondamper_ros import __version__
from frictiondamper_ros.bag import yaml_text
from frictiondamper_ros.bag.qos import QosProfile, dump_qos_profiles
from frictiondamper_ros.bag.schema import message_definition, type_description_hash
from frictiondamper_ros.bag.storage_format import DEFAULT_CHUNK_SIZE, DEFAULT_RECORD_CHUNK_DURATION, METADATA_VERSION
from frictiondamper_ros.bag.typesupport import message_serialization, normalize_type_name, type_name_of
from frictiondamper_ros.errors import InputError

__all__ = [
    "DEFAULT_CHUNK_SIZE",
    "DEFAULT_RECORD_CHUNK_DURATION",
    "METADATA_VERSION",
    "MIN_SPLIT_SIZE",
    "BagExistsError",
    "BagWriter",
    "BagWriterError",
    "check_split_limits",
    "normalize_topic_name",
]

_TIME_LIMIT = 2**64  # MCAP times are uint64 [ns]
_NEVER = 2**63 - 1  # rosbag2's starting_time of a bag without messages (time_point::max())
#: rosbag2's smallest ``--max-bag-size`` for MCAP storage [bytes] (``MCAPStorage::get_minimum_split_file_size``).
MIN_SPLIT_SIZE = 1024
_COMPRESSIONS = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}


def check_split_limits(max_size: int, max_duration: float, *, size_name: str = "max_bagfile_size",
                       duration_name: str = "max_bagfile_duration_ns", duration_unit: str = "ns") -> None:
    """Refuse, in one line naming the caller's option, a split size that is neither 0 nor at least
    :data:`MIN_SPLIT_SIZE` [bytes] (rosbag2's MCAP minimum), or a split duration that is negative or not finite."""
    if isinstance(max_size, bool) or not isinstance(max_size, int) or (max_size != 0 and max_size < MIN_SPLIT_SIZE):
        raise InputError(f"{size_name} must be 0 (no split) or >= {MIN_SPLIT_SIZE} bytes, got {max_size}")
    if isinstance(max_duration, bool) or not (math.isfinite(max_duration) and max_duration >= 0):
        raise InputError(f"{duration_name} must be 0 (no split) or > 0 {duration_unit}, got {max_duration}")


class BagWriterError(InputError, RuntimeError):
    """The bag cannot be written as asked (existing bag, unknown topic, closed writer)."""


class BagExistsError(BagWriterError):
    """A bag is already there and ``overwrite`` was not given (a command line names its own flag for it)."""


def normalize_topic_name(topic: str) -> str:
    """Fully qualified topic name as rosbag2 stores it (``vibration`` -> ``/vibration``)."""
    if not isinstance(topic, str) or not topic.strip("/"):
        raise ValueError(f"topic must be a non-empty ROS topic name, got {topic!r}")
    return topic if topic.startswith("/") else "/" + topic


class _UnbufferedSink:
    """File sink passing every write straight to the OS (the mcap writer writes whole records/chunks)."""

    def __init__(self, path: Path, mode: str = "xb") -> None:
        self._file = open(path, mode, buffering=0)  # noqa: SIM115 - closed in close()
        self.bytes_written = 0

    def write(self, data: bytes | bytearray | memoryview) -> int:
        view = memoryview(data)
        while view:
            written = self._file.write(view)
            view = view[written:]
        self.bytes_written += len(data)
        return len(data)

    def tell(self) -> int:
        return self._file.tell()

    def flush(self) -> None:
        pass

    def close(self) -> None:
        self._file.close()


@dataclass
class _Topic:
    name: str
    type_name: str
    channel_id: int
    qos: tuple[QosProfile, ...]
    type_hash: str
    message_count: int = 0


@dataclass
class _File:
    """One ``.mcap`` file of the bag: its name, and the count and log-time range of its messages [ns]."""

    name: str
    message_count: int = 0
    start_ns: int = _NEVER
    end_ns: int = 0

    def entry(self) -> dict[str, Any]:
        """Its ``files`` entry in the bag's metadata."""
        return {
            "path": self.name,
            "starting_time": {"nanoseconds_since_epoch": self.start_ns},
            "duration": {"nanoseconds": self.end_ns - self.start_ns if self.message_count else 0},
            "message_count": self.message_count,
        }


class BagWriter:
    """Context manager writing one rosbag2 MCAP bag directory.

    Parameters
    ----------
    path : str or Path
        Bag directory to create; the data files are ``<path>/<dirname>_0.mcap``, ``_1.mcap``, ... (split).
    overwrite : bool
        Replace the ``.mcap`` files and ``metadata.yaml`` of an existing bag there (other files, such as a
        scenario description, are kept). Without it an existing bag is an error.
    chunk_size : int
        Uncompressed chunk size [bytes] (mcap default 1 MiB). A killed recording loses at most one chunk.
    chunk_duration_ns : int, optional
        Also finish a chunk once its messages span this much log time [ns] (checked as each message is
        written, and by :meth:`end_chunk`); None: by size only.
    staged : bool
        Write under a hidden temporary name and give the bag its name only on :meth:`close`; :meth:`abort`
        deletes it (see the module docstring). With ``overwrite``, an existing bag is replaced on close.
    compression : {"zstd", "lz4", "none"}
        Chunk compression.
    ros_distro : str
        Written to metadata (rosbag2 writes ``$ROS_DISTRO``); fixed by default so that output is reproducible.
    custom_data : dict of str to str, optional
        metadata.yaml ``custom_data``.
    max_bagfile_size : int
        Split to a new file once the file's bytes written reach this [bytes]; 0 (default): no split by size,
        else at least :data:`MIN_SPLIT_SIZE` (see "Splitting" in the module docstring).
    max_bagfile_duration_ns : int
        Split to a new file when a message is more than this much log time after the file's first [ns];
        0 (default): no split by duration.
    before_split : callable, optional
        Called (no argument) just before a file is closed for a split, so that it may add ``custom_data``
        for the closing file's record (:attr:`before_split` may also be set later).

    Examples
    --------
    >>> with BagWriter("bags/demo") as bag:                        # doctest: +SKIP
    ...     bag.add_topic("/value", "std_msgs/msg/Float64")
    ...     bag.write("/value", Float64(data=1.0), log_time_ns=1_700_000_000_000_000_000)
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        *,
        overwrite: bool = False,
        chunk_size: int = DEFAULT_CHUNK_SIZE,
        chunk_duration_ns: int | None = None,
        compression: str = "zstd",
        ros_distro: str = "jazzy",
        custom_data: dict[str, str] | None = None,
        staged: bool = False,
        max_bagfile_size: int = 0,
        max_bagfile_duration_ns: int = 0,
        before_split: Callable[[], object] | None = None,
    ) -> None:
        if chunk_size < 1:
            raise ValueError(f"chunk_size must be >= 1 byte, got {chunk_size}")
        if chunk_duration_ns is not None and not chunk_duration_ns > 0:
            raise ValueError(f"chunk_duration_ns must be > 0 ns, got {chunk_duration_ns}")
        if compression not in _COMPRESSIONS:
            raise ValueError(f"compression must be one of zstd, lz4, none, got {compression!r}")
        check_split_limits(max_bagfile_size, max_bagfile_duration_ns)
        if staged and (max_bagfile_size or max_bagfile_duration_ns):
            raise ValueError("a staged bag is not split: give max_bagfile_size and max_bagfile_duration_ns 0")
        self.path = Path(path)
        if not self.path.name or self.path.name in (".", ".."):
            raise ValueError(f"path must name a bag directory, got {str(path)!r}")
        self.staged = staged
        self.before_split = before_split
        self._created_directory = not self.path.exists()
        self._replaced = self._prepare_directory(overwrite)
        self._ros_distro = ros_distro
        self._custom_data = dict(custom_data) if custom_data else None
        self._chunk_size, self._compression = chunk_size, _COMPRESSIONS[compression]
        self._chunk_duration_ns = chunk_duration_ns
        self._max_size, self._max_duration_ns = max_bagfile_size, max_bagfile_duration_ns
        self._splits = bool(max_bagfile_size or max_bagfile_duration_ns)
        self._schemas: dict[str, int] = {}
        self._topics: dict[str, _Topic] = {}
        self._files: list[_File] = []
        self._open_file()
        self._start_ns = _NEVER
        self._end_ns = 0
        self._message_count = 0
        self._chunk_count = 0
        self._closed = False

    @property
    def file_name(self) -> str:
        """Name of the file being written (the last one, once closed)."""
        return self._files[-1].name

    @property
    def file_path(self) -> Path:
        """Path of the file being written (the last one, once closed), under its final name."""
        return self.path / self.file_name

    @property
    def file_paths(self) -> tuple[Path, ...]:
        """Every file of the bag so far, in order (the last one being written until :meth:`close`)."""
        return tuple(self.path / file.name for file in self._files)

    def _open_file(self) -> None:
        """Start the next ``.mcap`` file: header, then the schema and channel of every topic registered so far."""
        self._files.append(_File(f"{self.path.name}_{len(self._files)}.mcap"))
        self._writing_path = self.path / f".{self.file_name}.partial" if self.staged else self.file_path
        self._sink = _UnbufferedSink(self._writing_path, "wb" if self.staged else "xb")
        self._chunk_first_ns: int | None = None  # log time of the open chunk's first message
        self._writer = Writer(self._sink, chunk_size=self._chunk_size, compression=self._compression)  # type: ignore[arg-type]
        self._writer.start(profile="ros2", library=f"frictiondamper_ros {__version__}")
        self._schemas = {}
        for topic in self._topics.values():
            topic.channel_id = self._register_channel(topic.name, topic.type_name, topic.qos, topic.type_hash)

    def _register_channel(self, topic: str, type_name: str, qos: tuple[QosProfile, ...], type_hash: str) -> int:
        """The file's channel for ``topic`` (its schema registered first, once per file)."""
        if type_name not in self._schemas:
            definition = message_definition(type_name)
            self._schemas[type_name] = self._writer.register_schema(
                name=type_name, encoding=definition.encoding, data=definition.text.encode("utf-8")
            )
        return self._writer.register_channel(
            topic=topic,
            message_encoding="cdr",
            schema_id=self._schemas[type_name],
            metadata={"offered_qos_profiles": dump_qos_profiles(qos), "topic_type_hash": type_hash},
        )

    def _prepare_directory(self, overwrite: bool) -> list[Path]:
        """Check (and create) the directory; returns the files of the bag to replace (deleted now unless
        staged: then on close)."""
        if self.path.exists() and not self.path.is_dir():
            raise BagWriterError(f"{self.path}: exists and is not a directory")
        existing = sorted(self.path.glob("*.mcap")) + [p for p in [self.path / "metadata.yaml"] if p.exists()]
        if existing and not overwrite:
            raise BagExistsError(f"{self.path}: a bag already exists there")
        self.path.mkdir(parents=True, exist_ok=True)
        if self.staged:
            return existing
        for stale in existing:
            stale.unlink()
        return []

    # -- topics -------------------------------------------------------------------------------------------------
    def add_topic(
        self,
        name: str,
        type_name: str,
        qos: QosProfile | list[QosProfile] | tuple[QosProfile, ...] | None = None,
        *,
        type_hash: str | None = None,
    ) -> int:
        """Register a topic and return its MCAP channel id (the same id again for the same name and type).

        Parameters
        ----------
        name : str
            Topic name; stored fully qualified (``vibration`` -> ``/vibration``).
        type_name : str
            ``pkg/msg/Type``; its definition must be installed (``share/<pkg>/msg``).
        qos : QosProfile or sequence of QosProfile, optional
            The offered profiles to record; by default one :class:`QosProfile` (what rosbag2 records for a
            default publisher).
        type_hash : str, optional
            ``RIHS01_...``; by default read from the installed type description.
        """
        self._check_open()
        topic = normalize_topic_name(name)
        type_name = normalize_type_name(type_name)
        if topic in self._topics:
            known = self._topics[topic]
            if known.type_name != type_name:
                raise BagWriterError(f"topic {topic} already has type {known.type_name}, not {type_name}")
            return known.channel_id
        if qos is None:
            profiles: tuple[QosProfile, ...] = (QosProfile(),)
        elif isinstance(qos, QosProfile):
            profiles = (qos,)
        else:
            profiles = tuple(qos)
        digest = type_description_hash(type_name) if type_hash is None else type_hash
        channel_id = self._register_channel(topic, type_name, profiles, digest)
        self._topics[topic] = _Topic(topic, type_name, channel_id, profiles, digest)
        return channel_id

    @property
    def topics(self) -> dict[str, str]:
        """Registered topics: name -> type name."""
        return {name: topic.type_name for name, topic in self._topics.items()}

    # -- messages -----------------------------------------------------------------------------------------------
    def write(
        self,
        topic: str,
        message: Any,
        log_time_ns: int,
        publish_time_ns: int | None = None,
    ) -> None:
        """Append one message.

        Parameters
        ----------
        topic : str
            A registered topic.
        message : bytes or ROS message
            CDR bytes (as ``rclpy.serialization.serialize_message`` gives) or a message of the topic's type.
        log_time_ns : int
            Receive time [ns since the epoch].
        publish_time_ns : int, optional
            Source (publish) time [ns]; defaults to ``log_time_ns``.
        """
        self._check_open()
        entry = self._topics.get(topic)  # a name as registered (fully qualified) needs no normalising
        if entry is None:
            name = normalize_topic_name(topic)
            entry = self._topics.get(name)
            if entry is None:
                raise BagWriterError(f"unknown topic {name}: call add_topic first")
        name = entry.name
        if type(message) is bytes:
            data = message
        elif isinstance(message, bytes | bytearray | memoryview):
            data = bytes(message)
        else:
            actual = type_name_of(message)
            if actual != entry.type_name:
                raise TypeError(f"topic {name} has type {entry.type_name}, got a {actual}")
            data = message_serialization().serialize(message)
        publish = log_time_ns if publish_time_ns is None else publish_time_ns
        if not (type(log_time_ns) is int and type(publish) is int and 0 <= log_time_ns < _TIME_LIMIT
                and 0 <= publish < _TIME_LIMIT):  # the usual case in one test; the message names the culprit
            for label, value in (("log_time_ns", log_time_ns), ("publish_time_ns", publish)):
                if not isinstance(value, int) or isinstance(value, bool) or not 0 <= value < _TIME_LIMIT:
                    raise ValueError(f"{label} must be an integer in [0, 2**64), got {value!r}")
        if self._splits and self._split_due(log_time_ns):
            self._split()
        written = self._sink.bytes_written
        self._writer.add_message(entry.channel_id, log_time=log_time_ns, data=data, publish_time=publish)
        if self._sink.bytes_written != written:  # the message filled the chunk, which went out
            self._chunk_first_ns = None
            self._chunk_count += 1
        elif self._chunk_first_ns is None:
            self._chunk_first_ns = log_time_ns
        elif self._chunk_duration_ns is not None and log_time_ns - self._chunk_first_ns >= self._chunk_duration_ns:
            self.end_chunk()
        entry.message_count += 1
        self._message_count += 1
        self._start_ns = min(self._start_ns, log_time_ns)
        self._end_ns = max(self._end_ns, log_time_ns)
        file = self._files[-1]
        file.message_count += 1
        file.start_ns = min(file.start_ns, log_time_ns)
        file.end_ns = max(file.end_ns, log_time_ns)

    def _split_due(self, log_time_ns: int) -> bool:
        """Whether a message logged at ``log_time_ns`` opens a new file (rosbag2's rule: module docstring)."""
        file = self._files[-1]
        if not file.message_count:
            return False
        return bool(self._max_size and self._sink.bytes_written >= self._max_size) or bool(
            self._max_duration_ns and log_time_ns - file.start_ns > self._max_duration_ns)

    def _split(self) -> None:
        """Close the current file (summary, record; its chunk indexes freed), open the next, list both."""
        if self.before_split is not None:
            self.before_split()
        self._finish_file()
        self._open_file()
        self._write_metadata_yaml(yaml_text.dump(self.metadata()))

    def end_chunk(self, older_than_ns: int | None = None) -> bool:
        """Finish the open chunk now (write it, with its message indexes, to the file), if it holds a message;
        with ``older_than_ns``, only if its first message was logged before then [ns]. Returns whether one was
        written. A recorder calls this on a timer so that a quiet stream does not keep old messages unwritten."""
        self._check_open()
        if self._chunk_first_ns is None or (older_than_ns is not None and self._chunk_first_ns >= older_than_ns):
            return False
        self._writer.flush()
        self._chunk_first_ns = None
        self._chunk_count += 1
        return True

    # -- closing ------------------------------------------------------------------------------------------------
    @property
    def closed(self) -> bool:
        return self._closed

    @property
    def message_count(self) -> int:
        return self._message_count

    @property
    def chunk_count(self) -> int:
        """Chunks written to the bag's files so far (the open one not counted). The writer keeps one chunk index
        per chunk of the file being written until it is closed (the summary holds them): see "Memory" in the
        module docstring."""
        return self._chunk_count

    def _check_open(self) -> None:
        if self._closed:
            raise BagWriterError(f"{self.file_path}: writer is closed")

    def metadata(self) -> dict[str, Any]:
        """The ``rosbag2_bagfile_information`` mapping (as in metadata.yaml) for what was written so far."""
        duration = self._end_ns - self._start_ns if self._message_count else 0
        files = [file.entry() for file in self._files]
        return {
            "version": METADATA_VERSION,
            "storage_identifier": "mcap",
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": self._start_ns},
            "message_count": self._message_count,
            "topics_with_message_count": [
                {
                    "topic_metadata": {
                        "name": topic.name,
                        "type": topic.type_name,
                        "serialization_format": "cdr",
                        "offered_qos_profiles": [profile.to_dict() for profile in topic.qos],
                        "type_description_hash": topic.type_hash,
                    },
                    "message_count": topic.message_count,
                }
                for topic in self._topics.values()
            ],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [file["path"] for file in files],
            "files": files,
            "custom_data": self._custom_data,
            "ros_distro": self._ros_distro,
        }

    def add_custom_data(self, entries: dict[str, str]) -> None:
        """Add ``custom_data`` entries (metadata.yaml's and the file's ``rosbag2`` record), any time before
        :meth:`close`: what a recording learns while it runs (the monitor's parameter changes). A split bag's
        files closed earlier keep what they had when they closed."""
        if self._closed:
            raise BagWriterError(f"{self.path}: closed: custom_data can no longer change")
        self._custom_data = {**(self._custom_data or {}), **entries}

    def close(self) -> None:
        """Finish the MCAP file (summary, indexes, statistics, footer) and write ``metadata.yaml``. Idempotent."""
        if self._closed:
            return
        self._closed = True
        try:
            serialized = self._finish_file()
        except BaseException:
            if self.staged:
                self._discard()
            raise
        self._write_metadata_yaml(serialized)

    def _finish_file(self) -> str:
        """Write the file's ``rosbag2`` record and summary and close it; returns the serialized metadata."""
        serialized = yaml_text.dump(self.metadata())
        try:
            self._writer.add_metadata("rosbag2", {"serialized_metadata": serialized})
            self._writer.finish()
        finally:
            self._sink.close()
        return serialized

    def _write_metadata_yaml(self, serialized: str) -> None:
        """Replace metadata.yaml at once (a staged bag's file takes its name first, the replaced bag's go)."""
        # The same mapping one level down: block YAML only gains two spaces of indent (no second dump, ~1 ms).
        text = "rosbag2_bagfile_information:\n" + "".join("  " + line for line in serialized.splitlines(True))
        temporary = self.path / "metadata.yaml.tmp"
        temporary.write_text(text, encoding="utf-8")
        if self.staged:  # the finished file takes its name, stale files of the replaced bag go
            self._writing_path.replace(self.file_path)
            for stale in self._replaced:
                if stale.name not in (self.file_name, "metadata.yaml"):
                    stale.unlink(missing_ok=True)
        temporary.replace(self.path / "metadata.yaml")

    def abort(self) -> None:
        """Stop writing without finishing the bag: a staged writer deletes its file (and the directory it
        created, when empty), leaving no bag; an unstaged one leaves the file as written so far (its finished
        chunks readable with ``recover=True``). Idempotent; nothing after :meth:`close`."""
        if self._closed:
            return
        self._closed = True
        self._sink.close()
        if self.staged:
            self._discard()

    def _discard(self) -> None:
        self._writing_path.unlink(missing_ok=True)
        if self._created_directory:
            with contextlib.suppress(OSError):  # not empty: someone else's files stay
                self.path.rmdir()

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, traceback: TracebackType | None
    ) -> None:
        if exc_type is not None and self.staged:
            self.abort()
        else:
            self.close()
