"""Play a bag over DDS at its recorded pace, like ``ros2 bag play``.

Each message is published, as the serialized bytes stored in the bag (``Publisher.publish(bytes)`` publishes
them raw, without deserializing), at ``t0 + (log_time - first_log_time) / rate`` on the monotonic clock, where
``t0`` is the moment playback starts and ``first_log_time`` the first log time played (after
``start_offset``). Publishers use the QoS rosbag2 would offer for the recorded ``offered_qos_profiles``
(:func:`~frictiondamper_ros.bag.qos.adapt_offer_to_recorded_offers`). With ``loop`` the bag starts over right
after its last message, as ``ros2 bag play --loop`` does. A thread reads ahead so that decompressing a chunk
never delays a publication.

The DDS source timestamp of a replayed message is the time it is published, not the recorded publish time
(rosbag2 behaves the same). Unlike ``ros2 bag play`` there is no ``/clock`` and no pause/resume service.
"""

from __future__ import annotations

import logging
import os
import queue
import sys
import threading
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rclpy.exceptions import InvalidTopicNameException
from rclpy.validate_full_topic_name import validate_full_topic_name

from frictiondamper_ros.bag.qos import adapt_offer_to_recorded_offers
from frictiondamper_ros.bag.reader import BagMessage, BagReader
from frictiondamper_ros.bag.typesupport import UnknownMessageTypeError, message_class
from frictiondamper_ros.bag.writer import normalize_topic_name
from frictiondamper_ros.errors import InputError
from frictiondamper_ros.ros.qos import to_rclpy
from frictiondamper_ros.ros.stop_flag import StopFlag

__all__ = ["BagPlayer", "PlaybackProgress", "PlaybackResult", "PublishTiming"]

_LOG = logging.getLogger(__name__)
_SPIN_NS = 300_000  # the last 0.3 ms before a publication are waited for by spinning, not sleeping
_END = object()


@dataclass(frozen=True)
class PublishTiming:
    """When one message was due and when it was published, both on the wall clock [ns since the epoch]."""

    topic: str
    log_time_ns: int
    scheduled_ns: int
    published_ns: int


@dataclass(frozen=True)
class PlaybackProgress:
    """Where playback is: bag time [ns], bag time elapsed and total [s] (of the played window), loop count."""

    bag_time_ns: int
    elapsed_s: float
    duration_s: float
    loop: int


@dataclass(frozen=True)
class PlaybackResult:
    """What a playback did.

    Attributes
    ----------
    messages_published : int
        Messages published (all loops).
    per_topic : dict of str to int
        Messages published per topic.
    loops : int
        Passes through the bag that finished.
    skipped_topics : tuple of str
        Topics not played because their type is not installed.
    timings : tuple of PublishTiming
        Per-message schedule and publication times, when ``record_timing`` was set.
    interrupted : bool
        Stopped through ``stop()`` before the end.
    """

    messages_published: int
    per_topic: dict[str, int]
    loops: int
    skipped_topics: tuple[str, ...] = ()
    timings: tuple[PublishTiming, ...] = field(default=(), repr=False)
    interrupted: bool = False


class BagPlayer:
    """Publish a bag's messages over DDS at their recorded times.

    Parameters
    ----------
    bag : str, Path or BagReader
        The bag to play.
    node : rclpy.node.Node
        Node that owns the publishers (rclpy must be initialised).
    rate : float
        Playback speed factor (> 0; 2 plays twice as fast).
    loop : bool
        Start over after the end, until :meth:`stop`.
    start_offset : float
        Skip the first ``start_offset`` seconds of the bag [s, >= 0].
    topics : iterable of str, optional
        Only these topics.
    record_timing : bool
        Keep a :class:`PublishTiming` per message in the result (for benchmarks and tests).
    remap : mapping of str to str, optional
        Publish a bag topic under another name (``{"/vibration": "/bogie1/front_left/vibration"}``), as
        ``ros2 bag play --remap`` does; every name it remaps must be a played topic.
    """

    def __init__(
        self,
        bag: str | os.PathLike[str] | BagReader,
        node: Any,
        *,
        rate: float = 1.0,
        loop: bool = False,
        start_offset: float = 0.0,
        topics: Iterable[str] | None = None,
        record_timing: bool = False,
        remap: Mapping[str, str] | None = None,
    ) -> None:
        if not rate > 0 or rate == float("inf"):
            raise InputError(f"rate must be in (0, inf), got {rate}")
        if not start_offset >= 0 or start_offset == float("inf"):
            raise InputError(f"start_offset must be in [0, inf) s, got {start_offset}")
        self.reader = bag if isinstance(bag, BagReader) else BagReader(Path(bag))
        self.node = node
        self.rate = float(rate)
        self.loop = loop
        self.start_offset_ns = round(start_offset * 1e9)
        self.record_timing = record_timing
        self._stop = StopFlag()  # set by stop(), which a signal handler calls
        available = self.reader.topics
        selected = list(available) if topics is None else [normalize_topic_name(t) for t in topics]
        missing = [t for t in selected if t not in available]
        if missing:
            raise InputError(f"topics not in the bag: {', '.join(missing)} (the bag has {', '.join(available)})")
        self.remap = {normalize_topic_name(old): normalize_topic_name(new) for old, new in (remap or {}).items()}
        for new in self.remap.values():
            try:
                validate_full_topic_name(new)
            except InvalidTopicNameException as error:
                raise InputError(f"--remap: {new} is not a valid topic name ({' '.join(str(error).split())})") \
                    from None
        unplayed = [old for old in self.remap if old not in selected]
        if unplayed:
            raise InputError(f"--remap of topics not played: {', '.join(unplayed)} (played: {', '.join(selected)})")
        self.publishers: dict[str, Any] = {}
        skipped = []
        for name in selected:
            info = available[name]
            try:
                cls = message_class(info.type_name)
            except (UnknownMessageTypeError, ValueError) as error:
                _LOG.warning("not playing %s: %s", name, error)
                skipped.append(name)
                continue
            qos = to_rclpy(adapt_offer_to_recorded_offers(info.offered_qos_profiles))
            self.publishers[name] = node.create_publisher(cls, self.remap.get(name, name), qos)
        self.skipped_topics = tuple(skipped)
        start = self.reader.start_time_ns
        self.window_start_ns = None if start is None else start + self.start_offset_ns
        end = self.reader.end_time_ns
        self.window_duration_ns = 0 if start is None or end is None else max(0, end - self.window_start_ns)

    def stop(self) -> None:
        """Ask :meth:`play` to return after the current message (thread- and signal-safe)."""
        self._stop.set()

    def wait_for_subscribers(self, timeout: float, topics: Iterable[str] | None = None,
                             settle: float = 0.3) -> bool:
        """Wait until the publisher of each of ``topics`` (default: every played topic) has a subscriber.

        Then wait ``settle`` seconds more: a publisher may see a subscriber a moment before the subscriber has
        matched the publisher, and messages sent meanwhile can be lost. Returns False after ``timeout`` seconds
        without all of them (or when stopped).
        """
        names = list(self.publishers) if topics is None else [normalize_topic_name(t) for t in topics]
        deadline = time.monotonic() + timeout
        while not self._stop.is_set():
            if all(name in self.publishers and self.publishers[name].get_subscription_count() > 0
                   for name in names):
                return not self._stop.wait(settle)
            if time.monotonic() >= deadline:
                return False
            time.sleep(0.01)
        return False

    def _read_ahead(self, out: queue.Queue[Any], done: threading.Event) -> None:
        """Fill ``out`` with the messages of every pass, an ``_END`` after each; exceptions are handed over."""
        try:
            while not done.is_set():
                for message in self.reader.messages(topics=list(self.publishers), start=self.window_start_ns,
                                                    deserialize=False):
                    if not self._put(out, message, done):
                        return
                if not self._put(out, _END, done) or not self.loop:
                    return
        except BaseException as error:  # handed to the playing thread
            self._put(out, error, done)

    @staticmethod
    def _put(out: queue.Queue[Any], item: Any, done: threading.Event) -> bool:
        while not done.is_set():
            try:
                out.put(item, timeout=0.1)
                return True
            except queue.Full:
                continue
        return False

    def play(self, progress: Callable[[PlaybackProgress], None] | None = None) -> PlaybackResult:
        """Publish the messages at their recorded times; return when done (or stopped).

        Parameters
        ----------
        progress : callable, optional
            Called with a :class:`PlaybackProgress` after publications, at most ten times a second.
        """
        per_topic = dict.fromkeys(self.publishers, 0)
        timings: list[PublishTiming] = []
        loops = 0
        published = 0
        if self.window_start_ns is None or not self.publishers:
            return PlaybackResult(0, per_topic, 1, self.skipped_topics)
        buffer: queue.Queue[Any] = queue.Queue(maxsize=4096)
        done = threading.Event()
        thread = threading.Thread(target=self._read_ahead, args=(buffer, done), daemon=True, name="bag-read-ahead")
        switch_interval = sys.getswitchinterval()
        # The read-ahead thread must not hold the GIL for long when a publication is due.
        sys.setswitchinterval(min(switch_interval, 0.0002))
        thread.start()
        try:
            item = self._next(buffer)  # the clock starts once the first message is at hand
            wall_offset = time.time_ns() - time.monotonic_ns()
            t0 = last_scheduled = time.monotonic_ns()
            last_progress = 0
            while item is not None:
                if item is _END:
                    loops += 1
                    t0 = last_scheduled  # the next pass starts right after the last message, as ros2 bag play
                    item = self._next(buffer) if self.loop else None
                    continue
                message: BagMessage = item
                scheduled = t0 + round((message.log_time_ns - self.window_start_ns) / self.rate)
                if not self._sleep_until(scheduled):
                    break
                self.publishers[message.topic].publish(message.data)
                now = time.monotonic_ns()
                last_scheduled = scheduled
                published += 1
                per_topic[message.topic] += 1
                if self.record_timing:
                    timings.append(PublishTiming(message.topic, message.log_time_ns, scheduled + wall_offset,
                                                 now + wall_offset))
                if progress is not None and now - last_progress > 100_000_000:
                    last_progress = now
                    progress(PlaybackProgress(message.log_time_ns, (message.log_time_ns - self.window_start_ns) / 1e9,
                                              self.window_duration_ns / 1e9, loops))
                item = self._next(buffer)
        finally:
            done.set()
            thread.join()
            sys.setswitchinterval(switch_interval)
        if not self._stop.is_set():
            self._wait_for_acknowledgements()
        return PlaybackResult(published, per_topic, loops, self.skipped_topics, tuple(timings),
                              interrupted=self._stop.is_set())

    def _wait_for_acknowledgements(self, timeout: float = 5.0) -> None:
        """Let reliable subscribers acknowledge the last messages: a process that exits right after publishing
        would otherwise take messages still in flight (or awaiting a resend) with it."""
        from rclpy.duration import Duration

        deadline = time.monotonic() + timeout
        for publisher in self.publishers.values():
            remaining = max(0.0, deadline - time.monotonic())
            publisher.wait_for_all_acked(Duration(nanoseconds=int(remaining * 1e9)))

    def _next(self, buffer: queue.Queue[Any]) -> Any:
        """The next message or ``_END`` from the read-ahead thread; None when stopped."""
        while not self._stop.is_set():
            try:
                item = buffer.get(timeout=0.1)
            except queue.Empty:
                continue
            if isinstance(item, BaseException):
                raise item
            return item
        return None

    def _sleep_until(self, deadline_ns: int) -> bool:
        """Sleep, then spin, until the monotonic clock reaches ``deadline_ns``; False if stopped meanwhile."""
        while True:
            remaining = deadline_ns - time.monotonic_ns()
            if remaining <= 0:
                return not self._stop.is_set()
            if self._stop.is_set():
                return False
            if remaining > _SPIN_NS:
                # StopFlag.wait wakes early on stop(); sleep in slices of at most 0.1 s to stay responsive.
                self._stop.wait(min(remaining - _SPIN_NS, 100_000_000) / 1e9)
