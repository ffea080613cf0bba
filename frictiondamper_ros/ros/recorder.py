"""Record ROS 2 topics into a rosbag2 MCAP bag, for users without rosbag2.

Subscriptions are raw (the CDR bytes arrive without being deserialized) and the bytes go straight into a
:class:`~frictiondamper_ros.bag.writer.BagWriter`: log time = the node clock when the callback runs, publish
time = the DDS source timestamp. Topics are subscribed as soon as a publisher of theirs is on the graph (their type
and the publishers' QoS are discovered there), so the recorder can start before the publishers; a topic on the
graph through its subscribers only (a monitor waiting for ``/vibration``) waits, so that every recorded topic
carries the QoS its publishers offered. The QoS requested
follows rosbag2 (reliable only if every publisher is, transient-local only if every one is), with a deep
history (:data:`QOS_DEPTH`, 1000 messages per topic).

**Why so deep.** A reliable reader acknowledges a sample once it is in the reader's history, not once a callback
took it; a keep-last history then drops its oldest sample for every new one beyond its depth. A Python callback
that falls behind for a moment (a loaded machine, a collection, a chunk being compressed) therefore lost messages
that DDS reported delivered: with a depth of 100, a 500-message burst the recorder did not spin through came out
as its last 100 (``test_ros_recorder_backlog.py``); the first 60-minute soak, with the test suite and CPU
burners beside it, lost 30 chunks that DDS had acknowledged, most likely so (where they went was not recorded). At
1000 the recorder may fall 10 s behind a 100 message/s topic before it loses anything; what that costs is memory,
at most 1000 messages per topic in the history (4 MB of 4 kB chunks), which the transport may keep allocated once
a backlog has used it.

:meth:`Recorder.close` finishes the file (indexes, statistics, metadata.yaml); the CLI calls it on SIGINT and
SIGTERM. A recorder killed outright leaves every finished chunk on disk, readable with ``recover=True``.

**Splitting.** With ``max_bag_size`` or ``max_bag_duration`` (``ros2 bag record -b`` / ``-d``) the bag is split
into ``NAME_0.mcap``, ``NAME_1.mcap``, ... as rosbag2 does (:mod:`frictiondamper_ros.bag.writer`, "Splitting"):
each closed file is complete and indexed, and the writer's chunk indexes, which grow with the recording
(docs/soak.md), are those of one file. A kill can damage only the file being written.

**What a SIGKILL can lose.** A chunk ends when it reaches ``chunk_size`` bytes, when a message arrives
``chunk_duration`` (default 1 s) of log time after the chunk's first one, or when a timer (every
``chunk_duration / 4``) finds the open chunk's first message ``chunk_duration`` old; each ended chunk is written to
the file at once. So a killed recorder loses at most the messages it received in the last ``1.25 chunk_duration``
(1.25 s by default; less when ``chunk_size`` bytes arrive sooner), plus what DDS had delivered but the callbacks
had not taken yet; callback and timer latency of a loaded process add to that.
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

from frictiondamper_ros.bag.qos import adapt_request_to_offers
from frictiondamper_ros.bag.typesupport import UnknownMessageTypeError, message_class, normalize_type_name
from frictiondamper_ros.bag.writer import (
    DEFAULT_CHUNK_SIZE,
    DEFAULT_RECORD_CHUNK_DURATION,
    BagWriter,
    check_split_limits,
    normalize_topic_name,
)
from frictiondamper_ros.errors import InputError
from frictiondamper_ros.ros.qos import from_rclpy, to_rclpy

__all__ = ["RecordSummary", "Recorder", "record_until_stopped"]

_LOG = logging.getLogger(__name__)
#: Reader history depth [messages per topic] (see the module docstring).
QOS_DEPTH = 1000


@dataclass(frozen=True)
class RecordSummary:
    """What a recording holds: bag directory, messages per topic, and the requested topics never seen."""

    path: str
    per_topic: dict[str, int]
    never_seen: tuple[str, ...]
    files: tuple[str, ...] = ()

    @property
    def message_count(self) -> int:
        return sum(self.per_topic.values())


class Recorder:
    """Subscribe to topics on ``node`` and write what arrives to a bag.

    Parameters
    ----------
    node : rclpy.node.Node
        Node that owns the subscriptions; spin it (any executor) to record.
    output : str or Path
        Bag directory to create.
    topics : iterable of str
        Topics to record (``vibration`` and ``/vibration`` are the same).
    all_topics : bool
        Also record every other topic that appears on the graph.
    overwrite : bool
        Replace an existing bag in ``output``.
    chunk_size : int
        MCAP chunk size [bytes]; a killed recording loses at most the chunk being filled.
    chunk_duration : float
        A chunk also ends once it holds this much log time [s], so that a kill loses at most
        ``1.25 chunk_duration`` of messages (see the module docstring).
    discovery_period : float
        How often the graph is polled for new topics [s].
    max_bag_size : int
        Split to a new file once the file holds this many bytes [bytes]; 0: no split by size (see the module
        docstring).
    max_bag_duration : float
        Split to a new file when a message is more than this much log time after the file's first [s]; 0: no
        split by duration.
    """

    def __init__(
        self,
        node: Any,
        output: str | os.PathLike[str],
        topics: Iterable[str] = (),
        *,
        all_topics: bool = False,
        overwrite: bool = False,
        chunk_size: int = DEFAULT_CHUNK_SIZE,
        chunk_duration: float = DEFAULT_RECORD_CHUNK_DURATION,
        discovery_period: float = 0.1,
        max_bag_size: int = 0,
        max_bag_duration: float = 0.0,
    ) -> None:
        self.node = node
        self.requested = tuple(dict.fromkeys(normalize_topic_name(t) for t in topics))
        if not self.requested and not all_topics:
            raise InputError("topics must name at least one topic (or set all_topics)")
        if not discovery_period > 0:
            raise InputError(f"discovery_period must be > 0 s, got {discovery_period}")
        if not chunk_duration > 0:
            raise InputError(f"chunk_duration must be > 0 s, got {chunk_duration}")
        check_split_limits(max_bag_size, max_bag_duration, size_name="max_bag_size",
                           duration_name="max_bag_duration", duration_unit="s")
        self.all_topics = all_topics
        self._chunk_duration_ns = max(round(chunk_duration * 1e9), 1)
        self.writer = BagWriter(output, overwrite=overwrite, chunk_size=chunk_size,
                                chunk_duration_ns=self._chunk_duration_ns,
                                ros_distro=os.environ.get("ROS_DISTRO", "jazzy"), max_bagfile_size=max_bag_size,
                                max_bagfile_duration_ns=max(round(max_bag_duration * 1e9), 1) if max_bag_duration
                                else 0)
        self._subscriptions: dict[str, Any] = {}
        self._unrecordable: set[str] = set()
        self._counts: dict[str, int] = {}
        self._clock = node.get_clock()
        self._closed = False
        self._waiting_logged: set[str] = set()
        self.discover()
        self._timer = node.create_timer(discovery_period, self.discover)
        self._chunk_timer = node.create_timer(chunk_duration / 4, self._end_old_chunk)

    @property
    def message_count(self) -> int:
        """Messages recorded so far."""
        return sum(self._counts.values())

    @property
    def subscribed(self) -> tuple[str, ...]:
        """Topics subscribed so far."""
        return tuple(self._subscriptions)

    def discover(self) -> None:
        """Subscribe to requested (or, with ``all_topics``, any) topics that have appeared on the graph."""
        if self._closed:
            return
        graph = dict(self.node.get_topic_names_and_types())
        candidates = list(self.requested)
        if self.all_topics:
            candidates += [name for name in graph if name not in candidates]
        for name in candidates:
            if name in self._subscriptions or name in self._unrecordable:
                continue
            types = graph.get(name)
            endpoints = self._publishers(name) if types else []
            if not endpoints:  # not on the graph, or only through subscribers: no QoS offered to record yet
                if name not in self._waiting_logged:
                    self._waiting_logged.add(name)
                    _LOG.info("waiting for a publisher of %s", name)
                continue
            self._subscribe(name, types, endpoints)

    def _end_old_chunk(self) -> None:
        """Write out the open chunk once its first message is ``chunk_duration`` old (a quiet or slow stream)."""
        if not self._closed:
            self.writer.end_chunk(older_than_ns=self._clock.now().nanoseconds - self._chunk_duration_ns)

    def _publishers(self, name: str) -> list[Any]:
        """The publishers of ``name`` on the graph, but for this node's own."""
        return [e for e in self.node.get_publishers_info_by_topic(name) if e.node_name != self.node.get_name()
                or e.node_namespace != self.node.get_namespace()]

    def _subscribe(self, name: str, types: list[str], endpoints: list[Any]) -> None:
        if len(types) > 1:
            _LOG.warning("topic %s has several types (%s); recording %s", name, ", ".join(types), types[0])
        type_name = normalize_type_name(types[0])
        try:
            cls = message_class(type_name)
        except (UnknownMessageTypeError, ValueError) as error:
            _LOG.warning("not recording %s: %s", name, error)
            self._unrecordable.add(name)
            return
        offered = tuple(from_rclpy(e.qos_profile) for e in endpoints)
        type_hash = ""
        for endpoint in endpoints:
            digest = getattr(endpoint, "topic_type_hash", None)
            if digest is not None and getattr(digest, "version", -1) == 1:
                type_hash = f"RIHS01_{bytes(digest.value).hex()}"
                break
        self.writer.add_topic(name, type_name, offered, type_hash=type_hash or None)
        request = to_rclpy(adapt_request_to_offers(offered, depth=QOS_DEPTH))
        self._counts[name] = 0

        def on_message(data: bytes, info: dict[str, Any], topic: str = name) -> None:
            if self._closed:
                return
            self.writer.write(topic, data, self._clock.now().nanoseconds, int(info["source_timestamp"]))
            self._counts[topic] += 1

        self._subscriptions[name] = self.node.create_subscription(cls, name, on_message, request, raw=True)
        _LOG.info("recording %s (%s)", name, type_name)

    def close(self) -> RecordSummary:
        """Stop recording, finish the bag and return what it holds. Idempotent."""
        if not self._closed:
            self._closed = True
            self.node.destroy_timer(self._timer)
            self.node.destroy_timer(self._chunk_timer)
            for subscription in self._subscriptions.values():
                self.node.destroy_subscription(subscription)
            self.writer.close()
        never = tuple(name for name in self.requested if name not in self._subscriptions)
        return RecordSummary(str(self.writer.path), dict(self._counts), never,
                             tuple(str(path) for path in self.writer.file_paths))


def record_until_stopped(recorder: Recorder, stop: Any, duration: float | None = None,
                         before_close: Callable[[], object] | None = None) -> RecordSummary:
    """Spin the recorder's node until ``stop`` is set (a :class:`~frictiondamper_ros.ros.stop_flag.StopFlag`) or
    ``duration`` seconds passed, take what DDS already delivered, call ``before_close`` (it may still add
    ``custom_data``) and close the bag (``frictiondamper record``)."""
    from rclpy.executors import SingleThreadedExecutor

    executor = SingleThreadedExecutor(context=recorder.node.context)
    executor.add_node(recorder.node)
    deadline = None if duration is None else time.monotonic() + duration
    try:
        while not stop.is_set() and (deadline is None or time.monotonic() < deadline):
            executor.spin_once(timeout_sec=0.05)
    finally:
        _drain(executor, recorder)
        if before_close is not None:
            before_close()
        summary = recorder.close()
        executor.shutdown(timeout_sec=0)
    return summary


def _drain(executor: Any, recorder: Recorder, quiet_period: float = 0.2, limit: float = 2.0) -> None:
    """Take what DDS already delivered: spin until no message arrived for ``quiet_period`` s (at most ``limit``)."""
    end = time.monotonic() + limit
    count, still_since = recorder.message_count, time.monotonic()
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.02)
        now = time.monotonic()
        if recorder.message_count != count:
            count, still_since = recorder.message_count, now
        elif now - still_since > quiet_period:
            return
