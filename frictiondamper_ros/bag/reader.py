"""Read rosbag2 MCAP bags (a bag directory or a single ``.mcap`` file) right, and say every damage found.

Reading is built on the ``mcap`` library's readers, chosen per file:

- **seeking** (the summary through :class:`mcap.reader.SeekingReader`) when the summary is usable: statistics with
  per-channel counts, and every channel and schema the data refers to repeated in it. Nothing but the summary is
  read on open. Messages come chunk by chunk through the chunk indexes
  (:func:`~frictiondamper_ros.bag.indexed_read.indexed_messages`): only chunks that hold a wanted channel in the
  time window are read, each decompressed and CRC-checked once; the wanted messages are found through the chunk's
  message indexes and only they are parsed (the library's record readers, every record checked against its index
  entry), or the whole chunk is broken up by the library when it has no message indexes or they disagree with it.
  Chunks that follow each other in time are read one at a time; only chunks overlapping in time are merged.
- **non-seeking** (:class:`mcap.reader.NonSeekingReader`) for a complete file whose summary is missing or
  partial (no statistics, no repeated channels): the file is scanned once on open for its topics, counts and
  times, then read sequentially; in log-time order as well (sorted in memory when the file is not in order).
- **stream** (:class:`mcap.stream_reader.StreamReader`) for ``recover=True``: every record in file order. Each
  chunk that does not decompress or fails its CRC is skipped and reported; reading stops where the file is
  truncated or a record is corrupted, or goes on at the next chunk when a readable summary indexes one.

Messages always come out in log-time order per bag (ties in file order), recovered ones included.

Damage is never silent. Without ``recover``, a file that is truncated or damaged where the open scan reads raises
:class:`BagError` on open; a damaged chunk of a file with an intact summary raises when reading meets it. With
``recover=True`` every file is scanned on open: :attr:`BagReader.damage` lists each damaged place
(:class:`Damage`: file, byte offset, kind, the log-time range it covered and the messages lost, when known), each
is logged as a warning, and :attr:`BagReader.salvage` sums up what was read and lost (also logged once reading
ends). Topic names are exactly as stored (rosbag2 bags can hold relative names).
"""

from __future__ import annotations

import heapq
import logging
import os
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import yaml

from frictiondamper_ros.bag.damage import Damage, Salvage
from frictiondamper_ros.bag.errors import BagError, MissingBagError
from frictiondamper_ros.bag.file_index import FileIndex, FileInfo, index_file
from frictiondamper_ros.bag.file_messages import StoredMessage, file_messages
from frictiondamper_ros.bag.mcap_file import open_mcap
from frictiondamper_ros.bag.metadata import bag_files, mcap_custom_data
from frictiondamper_ros.bag.qos import QosProfile, parse_qos_profiles
from frictiondamper_ros.bag.record_scan import scan_records
from frictiondamper_ros.bag.typesupport import UnknownMessageTypeError, message_class, message_serialization

__all__ = ["BagError", "BagMessage", "BagReader", "Damage", "FileInfo", "MissingBagError", "Salvage", "TopicInfo"]

_LOG = logging.getLogger(__name__)


@dataclass(frozen=True)
class TopicInfo:
    """One topic of a bag.

    Attributes
    ----------
    name : str
        Topic name exactly as stored (``/vibration``; rosbag2 bags can also hold relative names).
    type_name : str
        ``pkg/msg/Type`` (the schema name; ``""`` for a channel without schema).
    message_count : int
        Messages in the (readable part of the) bag.
    serialization_format : str
        The channel's message encoding: ``cdr`` for ROS 2.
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


def _wanted_topics(requested: Iterable[str] | str | None, stored: Iterable[str]) -> set[str] | None:
    """The stored topic names a filter selects: each name as written when stored, else the same name with or
    without its leading slash when that one is stored (never both spellings: that would be ambiguous)."""
    if requested is None:
        return None
    names = set(stored)
    wanted = set()
    for name in [requested] if isinstance(requested, str) else requested:
        other = name[1:] if name.startswith("/") else "/" + name
        wanted.update([name] if name in names else [other] if other in names else [])
    return wanted


class BagReader:
    """Read a rosbag2 MCAP bag.

    Parameters
    ----------
    path : str or Path
        A bag directory (``metadata.yaml`` + ``.mcap`` files) or one ``.mcap`` file.
    recover : bool
        Scan every file on open and read the intact part of damaged ones instead of raising :class:`BagError`;
        the damage is in :attr:`damage` and :attr:`salvage` (and logged).

    Raises
    ------
    BagError
        If a file is missing, not MCAP, truncated or corrupted (and ``recover`` is false).
    """

    def __init__(self, path: str | os.PathLike[str], *, recover: bool = False) -> None:
        self.path = Path(path)
        self.recover = recover
        files, self._metadata = bag_files(self.path)
        self._damage: list[Damage] = []
        self._files: list[FileIndex] = []
        self._lost: list[int | None] = []
        for file in files:
            index, damage = index_file(file, recover)
            self._files.append(index)
            if damage:
                for item in damage:
                    _LOG.warning("%s; reading the intact part (%d messages)", item, index.message_count)
                self._damage.extend(damage)
                self._lost.append(index.messages_lost(damage))
        self._classes: dict[str, type | None] = {}
        self._topics: dict[str, TopicInfo] | None = None

    @property
    def metadata(self) -> dict[str, Any] | None:
        """The bag directory's ``metadata.yaml`` (its ``rosbag2_bagfile_information`` mapping), read on first use;
        None for a single ``.mcap`` file or without a readable metadata.yaml."""
        return self._metadata

    @property
    def custom_data(self) -> dict[str, str]:
        """The bag's ``custom_data`` (metadata.yaml's; for a single ``.mcap`` file, that of its ``rosbag2``
        metadata record, when the file is read through its summary); empty when there is none."""
        found = self._metadata.get("custom_data") if self._metadata is not None else self._mcap_custom_data()
        return {str(key): str(value) for key, value in found.items()} if isinstance(found, dict) else {}

    def _mcap_custom_data(self) -> Any:
        index = self._files[0]
        if len(self._files) != 1 or index.reading != "seeking":
            return None
        return mcap_custom_data(index.path, index.size)

    # -- summary ------------------------------------------------------------------------------------------------
    @property
    def files(self) -> tuple[Path, ...]:
        """The ``.mcap`` files, in reading order."""
        return tuple(index.path for index in self._files)

    @property
    def file_info(self) -> tuple[FileInfo, ...]:
        """Per ``.mcap`` file: size, profile, compression, counts, time range and how it is read."""
        return tuple(index.info() for index in self._files)

    @property
    def damage(self) -> tuple[Damage, ...]:
        """Every damaged place found so far: all of them on open with ``recover=True``; otherwise the damaged
        chunk a reading met (which raised)."""
        return tuple(self._damage)

    @property
    def damaged(self) -> tuple[str, ...]:
        """:attr:`damage` as text, one line each."""
        return tuple(str(item) for item in self._damage)

    @property
    def salvage(self) -> Salvage | None:
        """What a ``recover=True`` reading gives: messages read and lost, and the damage; None for an undamaged
        bag."""
        if not self._damage:
            return None
        lost = None if any(count is None for count in self._lost) else sum(c for c in self._lost if c is not None)
        return Salvage(self.message_count, lost, tuple(self._damage))

    @property
    def topics(self) -> dict[str, TopicInfo]:
        """Topic name (as stored) -> :class:`TopicInfo`, in channel order."""
        if self._topics is None:
            self._topics = self._collect_topics()
        return dict(self._topics)

    def _collect_topics(self) -> dict[str, TopicInfo]:
        topics: dict[str, TopicInfo] = {}
        # Offered QoS by its YAML text, parsed once: the channels of a recording mostly offer the same, and parsing
        # is most of what this costs.
        offers: dict[str | None, tuple[QosProfile, ...] | ValueError | yaml.YAMLError] = {}
        for index in self._files:
            for channel_id, channel in index.channels.items():
                schema = index.schemas.get(channel.schema_id)
                count = index.counts.get(channel_id, 0)
                known = topics.get(channel.topic)
                if known is not None:
                    topics[channel.topic] = replace(known, message_count=known.message_count + count)
                    continue
                text = channel.metadata.get("offered_qos_profiles")
                if text not in offers:
                    try:
                        offers[text] = parse_qos_profiles(text)
                    except (ValueError, yaml.YAMLError) as error:
                        offers[text] = error
                qos = offers[text]
                if not isinstance(qos, tuple):
                    _LOG.warning("%s: topic %s: unreadable offered_qos_profiles (%s)", index.path, channel.topic,
                                 qos)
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
    ) -> Iterator[BagMessage]:
        """Iterate over messages, in log-time order (ties in file order).

        Parameters
        ----------
        topics : str or iterable of str, optional
            Only these topics, by name as stored; ``vibration`` also selects a stored ``/vibration`` (and
            ``/AAA`` a stored ``AAA``) when only that spelling is stored. All by default.
        start, end : int, optional
            Log-time window ``[start, end)`` [ns since the epoch].
        deserialize : bool
            Also deserialize each message into its generated class (needs a ROS installation: see
            :func:`~frictiondamper_ros.bag.typesupport.message_serialization`). Topics whose type cannot be
            imported are skipped with one warning each; with ``deserialize=False`` every topic is yielded. A
            message's ``data`` is its own ``bytes``, which the zero-copy decoders read without a further copy.

        Yields
        ------
        BagMessage
            In log-time order, over all files of the bag; with ``recover=True``, those of the intact part.

        Raises
        ------
        BagError
            When a damaged chunk is met (and ``recover`` is false).
        """
        merged = self._stored_messages(topics, start, end)
        if merged is None:
            return  # no stored topic by those names: nothing to read
        deserialize_message = message_serialization().deserialize if deserialize else None
        for schema, channel, log_time, publish_time, data, path in merged:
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
                        f"{path}: message on {channel.topic} at log time {log_time} does not "
                        f"deserialize as {type_name} ({error})"
                    ) from error
            yield BagMessage(channel.topic, type_name, log_time, publish_time, data, message)
        if self._damage:
            _LOG.warning("%s: %s", self.path, self.salvage)

    def _stored_messages(self, topics: Iterable[str] | str | None, start: int | None, end: int | None
                         ) -> Iterator[StoredMessage] | None:
        """The messages of the selected ``topics`` in ``[start, end)`` of every file, merged in log-time order (ties
        in file order); None when no stored topic is selected."""
        wanted = _wanted_topics(topics, (ch.topic for index in self._files for ch in index.channels.values()))
        if wanted is not None and not wanted:
            return None
        streams = [file_messages(index, wanted, start, end, self._record_damage) for index in self._files]
        return streams[0] if len(streams) == 1 else heapq.merge(*streams, key=lambda item: item[2])

    def _record_damage(self, damage: Damage) -> None:
        """Keep the damage a reading met (once per place)."""
        if all((known.file, known.offset) != (damage.file, damage.offset) for known in self._damage):
            self._damage.append(damage)
            self._lost.append(damage.messages_lost)

    def verify(self) -> None:
        """Read every record and check every chunk's CRC; raise :class:`BagError` on the first damage found."""
        for index in self._files:
            stream, _ = open_mcap(index.path)
            with stream:
                for item in scan_records(stream, index.size, index.path):
                    if isinstance(item, Damage):
                        raise BagError(str(item))

    def __enter__(self) -> BagReader:
        return self

    def __exit__(self, *exc_info: object) -> None:
        pass
