"""DDS playback (BagPlayer and `frictiondamper play`) into an rclpy subscriber over loopback.

Wall-clock timing is never asserted beyond what cannot fail on a slow machine: nothing is published, or
arrives, before its scheduled time, and the schedule is the recorded spacing divided by the rate. The measured
lateness is printed (``pytest -s``); benchmarks/bench_replay.py measures it properly.
"""

from __future__ import annotations

import logging
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.ros  # every test here needs rclpy or DDS
pytest.importorskip("rclpy", reason="needs ROS 2 Jazzy (the ros extra)")

import rclpy  # noqa: E402
from mcap.writer import Writer  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import QoSProfile  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402
from std_msgs.msg import Float64, String  # noqa: E402

from frictiondamper_ros.bag.writer import BagWriter  # noqa: E402
from frictiondamper_ros.ros.player import BagPlayer  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
T0 = 1_772_439_300_000_000_000
A_TOPIC, B_TOPIC = "/play/a", "/play/b"


@pytest.fixture
def bag(tmp_path) -> Path:
    """/play/a every 5 ms (120 messages, 0.6 s) and /play/b every 50 ms, with irregular extra gaps."""
    path = tmp_path / "source"
    with BagWriter(path) as writer:
        writer.add_topic(A_TOPIC, "std_msgs/msg/Float64")
        writer.add_topic(B_TOPIC, "std_msgs/msg/String")
        for i in range(120):
            t = T0 + i * 5_000_000 + (30_000_000 if i >= 60 else 0)
            writer.write(A_TOPIC, Float64(data=float(i)), t, t - 1000)
            if i % 10 == 0:
                writer.write(B_TOPIC, String(data=f"b{i}"), t + 1, t)
    return path


class Listener:
    """Subscribes raw to the play topics in a spinning thread; keeps (topic, bytes, arrival wall ns)."""

    def __init__(self, context) -> None:
        self.node = rclpy.create_node("play_listener", context=context)
        self.received: list[tuple[str, bytes, int]] = []
        self.lock = threading.Lock()
        for topic, kind in ((A_TOPIC, Float64), (B_TOPIC, String)):
            self.node.create_subscription(kind, topic, self._callback(topic), QoSProfile(depth=1000), raw=True)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.running = True
        self.thread.start()

    def _callback(self, topic):
        def receive(data: bytes) -> None:
            arrival = time.time_ns()
            with self.lock:
                self.received.append((topic, data, arrival))
        return receive

    def _spin(self) -> None:
        while self.running:
            self.executor.spin_once(timeout_sec=0.05)

    def wait_for(self, count: int, timeout: float = 30.0) -> list[tuple[str, bytes, int]]:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self.lock:
                if len(self.received) >= count:
                    break
            time.sleep(0.02)
        time.sleep(0.1)  # anything beyond `count` would show up now
        with self.lock:
            return list(self.received)

    def close(self) -> None:
        self.running = False
        self.thread.join()
        self.executor.shutdown(timeout_sec=0)
        self.node.destroy_node()


@pytest.fixture
def ros():
    context = rclpy.Context()
    rclpy.init(context=context)
    listener = Listener(context)
    node = rclpy.create_node("play_source", context=context)
    yield context, node, listener
    listener.close()
    node.destroy_node()
    rclpy.try_shutdown(context=context)


def assert_same_payloads(received, expected) -> None:
    """Per topic, the received payloads are the bag's, in order.

    The RTPS payload may be padded to a multiple of 4 bytes on the way (a String "b0" of 11 bytes can arrive as 12):
    the same bytes, then at most 3 zeros.
    """
    for topic in {m.topic for m in expected}:
        got = [d for t, d, _ in received if t == topic]
        sent = [m.data for m in expected if m.topic == topic]
        assert len(got) == len(sent), topic
        assert all(g[:len(s)] == s and g[len(s):] == bytes(len(g) - len(s)) and len(g) - len(s) < 4
                   for g, s in zip(got, sent, strict=True)), topic


def expected_messages(bag: Path, topics=None, start=None):
    from frictiondamper_ros.bag.reader import BagReader

    return list(BagReader(bag).messages(topics=topics, start=start, deserialize=False))


def test_replay_delivers_every_message_in_order_on_schedule(bag, ros):
    _, node, listener = ros
    rate = 2.0
    player = BagPlayer(bag, node, rate=rate, record_timing=True)
    assert player.wait_for_subscribers(30.0, topics=[A_TOPIC, B_TOPIC])
    result = player.play()
    expected = expected_messages(bag)
    received = listener.wait_for(len(expected))
    assert result.messages_published == len(expected) == 132
    assert result.per_topic == {A_TOPIC: 120, B_TOPIC: 12}
    # Reliable loopback: every message arrives, bytes unchanged, in publication order per topic.
    assert_same_payloads(received, expected)
    assert len(received) == len(expected)
    timings = result.timings
    assert [(t.topic, t.log_time_ns) for t in timings] == [(m.topic, m.log_time_ns) for m in expected]
    first = timings[0]
    for timing in timings:
        # The schedule is the recorded spacing / rate (to the nanosecond of rounding)...
        assert abs((timing.scheduled_ns - first.scheduled_ns) - (timing.log_time_ns - first.log_time_ns) / rate) <= 1
        # ...and nothing goes out early.
        assert timing.published_ns >= timing.scheduled_ns
    scheduled = {(t.topic, i): t.scheduled_ns for t, i in zip(timings, range(len(timings)), strict=True)}
    arrivals_a = [arrival for topic, _, arrival in received if topic == A_TOPIC]
    schedule_a = [s for (topic, _), s in scheduled.items() if topic == A_TOPIC]
    lateness = np.array(arrivals_a) - np.array(schedule_a)
    assert np.all(lateness >= 0)  # arrival (wall clock) after the scheduled (wall clock) time
    gaps = np.diff(arrivals_a) / 1e6
    print(f"\narrival lateness p50 {np.percentile(lateness, 50) / 1e6:.3f} ms, p99 "
          f"{np.percentile(lateness, 99) / 1e6:.3f} ms; inter-arrival {np.median(gaps):.3f} ms (recorded 2.5 ms at "
          f"rate 2), gap at the pause {gaps.max():.1f} ms (recorded 17.5 ms)")


def test_start_offset_and_topic_selection(bag, ros):
    _, node, listener = ros
    player = BagPlayer(bag, node, start_offset=0.2, topics=["play/b"], rate=4.0)
    assert list(player.publishers) == [B_TOPIC]
    assert player.wait_for_subscribers(30.0)
    result = player.play()
    expected = expected_messages(bag, topics=[B_TOPIC], start=T0 + 200_000_000)
    received = listener.wait_for(len(expected))
    assert result.messages_published == len(expected) == 8
    assert_same_payloads(received, expected)


def test_loop_plays_again_until_stopped(bag, ros):
    _, node, listener = ros
    player = BagPlayer(bag, node, rate=8.0, loop=True, topics=[B_TOPIC])
    assert player.wait_for_subscribers(30.0)
    outcome = {}
    thread = threading.Thread(target=lambda: outcome.setdefault("result", player.play()))
    thread.start()
    received = listener.wait_for(30, timeout=60.0)
    player.stop()
    thread.join(timeout=30)
    assert not thread.is_alive()
    result = outcome["result"]
    assert result.interrupted and result.loops >= 2
    one_pass = expected_messages(bag, topics=[B_TOPIC])
    assert_same_payloads(received[:24], one_pass * 2)


def test_unknown_type_is_not_played(tmp_path, ros, caplog):
    _, node, _ = ros
    path = tmp_path / "unknown.mcap"
    with open(path, "wb") as stream:
        writer = Writer(stream)
        writer.start(profile="ros2", library="test")
        unknown = writer.register_schema("no_such_msgs/msg/Thing", "ros2msg", b"int32 x\n")
        known = writer.register_schema("std_msgs/msg/Float64", "ros2msg", b"float64 data\n")
        thing = writer.register_channel("/thing", "cdr", unknown, {"offered_qos_profiles": "[]"})
        value = writer.register_channel(A_TOPIC, "cdr", known, {"offered_qos_profiles": "[]"})
        for i in range(3):
            writer.add_message(thing, T0 + i, b"\x00\x01\x00\x00\x01\x00\x00\x00", T0 + i)
            writer.add_message(value, T0 + i, serialize_message(Float64(data=float(i))), T0 + i)
        writer.finish()
    with caplog.at_level(logging.WARNING):
        player = BagPlayer(path, node)
    assert player.skipped_topics == ("/thing",)
    assert any("no_such_msgs" in r.message for r in caplog.records)
    assert player.play().per_topic == {A_TOPIC: 3}


def test_bad_arguments(bag, ros):
    _, node, _ = ros
    with pytest.raises(ValueError, match="rate must be in"):
        BagPlayer(bag, node, rate=0.0)
    with pytest.raises(ValueError, match="start_offset must be"):
        BagPlayer(bag, node, start_offset=-1.0)
    with pytest.raises(ValueError, match="topics not in the bag: /nope"):
        BagPlayer(bag, node, topics=["/nope"])


def run_cli(*args: str, timeout: float = 120.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "frictiondamper_ros.cli.main", "play", *args],
                          capture_output=True, text=True, timeout=timeout)


def test_cli_play_into_a_subscriber(bag, ros):
    _, _, listener = ros
    done = run_cli(str(bag), "--rate", "4", "--wait-for-subscribers", "60")
    assert done.returncode == 0, done.stderr
    assert "published 132 messages" in done.stderr
    expected = expected_messages(bag)
    received = listener.wait_for(len(expected))
    assert_same_payloads(received, expected)


def test_cli_damaged_bag_needs_recover(bag, tmp_path):
    data = (bag / "source_0.mcap").read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    refused = run_cli(str(cut), "--rate", "50")
    assert refused.returncode == 1
    assert "cut.mcap: truncated" in refused.stderr and "recover" in refused.stderr
    played = run_cli(str(cut), "--rate", "50", "--recover")
    assert played.returncode == 0, played.stderr
    assert "published" in played.stderr
    assert run_cli(str(bag), "--rate", "-1").returncode == 2
