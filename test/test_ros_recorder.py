"""`frictiondamper record` as a subprocess over loopback DDS: clean stop on SIGINT/SIGTERM, recoverable after kill."""

from __future__ import annotations

import array
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.ros  # every test here needs rclpy or DDS
pytest.importorskip("rclpy", reason="needs ROS 2 Jazzy (the ros extra)")

import rclpy  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue  # noqa: E402
from mcap.reader import make_reader  # noqa: E402
from rclpy.duration import Duration  # noqa: E402
from rclpy.qos import QoSProfile  # noqa: E402
from rosbags.highlevel import AnyReader  # noqa: E402
from std_msgs.msg import Float32MultiArray, Float64, MultiArrayDimension, String  # noqa: E402

from frictiondamper_ros.bag.reader import BagError, BagReader  # noqa: E402
from frictiondamper_ros.bag.writer import DEFAULT_CHUNK_SIZE  # noqa: E402

TOPICS = {"/rec/vibration": Float32MultiArray, "/rec/value": Float64, "/rec/text": String,
          "/rec/diagnostics": DiagnosticArray}


def make_message(topic: str, i: int):
    if topic == "/rec/vibration":
        message = Float32MultiArray()
        message.layout.dim = [MultiArrayDimension(label="samples", size=1024, stride=1024)]
        message.data = array.array("f", np.random.default_rng(i).standard_normal(1024).astype(np.float32).tobytes())
        return message
    if topic == "/rec/value":
        return Float64(data=i * 0.5)
    if topic == "/rec/text":
        return String(data=f"text {i}")
    status = DiagnosticStatus(level=DiagnosticStatus.OK, name="rec", message=f"m{i}",
                              values=[KeyValue(key="i", value=str(i))])
    return DiagnosticArray(status=[status])


def same(a, b) -> bool:
    """Field-by-field equality of an rclpy message and a rosbags or rclpy one."""
    for name in b.get_fields_and_field_types():
        x, y = getattr(a, name), getattr(b, name)
        if hasattr(y, "get_fields_and_field_types"):
            if not same(x, y):
                return False
        elif isinstance(y, list) and y and hasattr(y[0], "get_fields_and_field_types"):
            if len(x) != len(y) or not all(same(p, q) for p, q in zip(x, y, strict=True)):
                return False
        elif isinstance(y, array.array | np.ndarray):
            if list(x) != list(y):
                return False
        elif isinstance(y, bytes) and len(y) == 1:
            if (x[0] if isinstance(x, bytes) else int(x)) != y[0]:
                return False
        elif x != y:
            return False
    return True


@pytest.fixture
def publisher():
    """A node in this process with one reliable publisher per topic."""
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("rec_source", context=context)
    publishers = {topic: node.create_publisher(kind, topic, QoSProfile(depth=200)) for topic, kind in TOPICS.items()}
    yield node, publishers
    node.destroy_node()
    rclpy.try_shutdown(context=context)


def start_recorder(bag: Path, *args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "frictiondamper_ros.cli.main", "record", "-o", str(bag), *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


@pytest.mark.parametrize("name", ["a_file", "a_file/bag"], ids=["a file", "under a file"])
def test_cli_output_that_cannot_be_written_exits_2(tmp_path, name):
    (tmp_path / "a_file").write_text("")
    output = tmp_path / name
    done = subprocess.run([sys.executable, "-m", "frictiondamper_ros.cli.main", "record", "-o", str(output),
                           "/rec/value"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2, done.stderr
    (error,) = done.stderr.splitlines()  # one line, no traceback
    assert error.startswith("frictiondamper record: ") and str(output) in error


def wait_for_subscriptions(publishers, process: subprocess.Popen, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while not all(p.get_subscription_count() > 0 for p in publishers.values()):
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline, "the recorder never subscribed"
        time.sleep(0.05)


def publish_all(publishers, count: int) -> list[tuple[str, object]]:
    sent = []
    for i in range(count):
        for topic, pub in publishers.items():
            message = make_message(topic, i)
            pub.publish(message)
            sent.append((topic, message))
        time.sleep(0.002)
    for pub in publishers.values():
        # Reliable: returns once the recorder's reader has acknowledged every sample (they sit in its DDS cache).
        assert pub.wait_for_all_acked(Duration(seconds=30))
    return sent


def stop(process: subprocess.Popen, sig: int) -> tuple[int, str]:
    process.send_signal(sig)
    try:
        _, err = process.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        process.kill()
        raise
    return process.returncode, err


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_leaves_a_complete_indexed_bag_rosbags_reads_back(tmp_path, publisher, sig):
    _, publishers = publisher
    bag = tmp_path / "recorded"
    extra = ["--all"] if sig == signal.SIGTERM else list(TOPICS)
    process = start_recorder(bag, *extra, "--chunk-size", "65536")
    wait_for_subscriptions(publishers, process)
    sent = publish_all(publishers, 30)
    code, err = stop(process, sig)
    assert code == 0, err
    assert "recorded" in err
    # Complete and indexed: opens without recover, summary with statistics and chunk indexes, metadata.yaml.
    reader = BagReader(bag)
    with open(bag / "recorded_0.mcap", "rb") as stream:
        summary = make_reader(stream).get_summary()
    assert summary.statistics.message_count == reader.message_count >= len(sent)
    assert summary.chunk_indexes and all(c.message_index_length > 0 for c in summary.chunk_indexes)
    assert (bag / "metadata.yaml").is_file()
    ours = [m for m in reader.messages() if m.topic in TOPICS]
    # A third-party reader agrees message for message, timestamps included.
    with AnyReader([bag]) as third:
        connections = [c for c in third.connections if c.topic in TOPICS]
        theirs = [(c.topic, t, third.deserialize(raw, c.msgtype)) for c, t, raw in third.messages(connections)]
    assert [(m.topic, m.log_time_ns) for m in ours] == [(topic, t) for topic, t, _ in theirs]
    for topic in TOPICS:
        expected = [message for name, message in sent if name == topic]
        recorded = [m for m in ours if m.topic == topic]
        rosbags_side = [message for name, _, message in theirs if name == topic]
        assert len(recorded) == len(expected) == len(rosbags_side)
        assert all(same(m.message, e) for m, e in zip(recorded, expected, strict=True))
        assert all(same(r, e) for r, e in zip(rosbags_side, expected, strict=True))
        # Source (publish) time precedes receive (log) time, and both come in order.
        assert all(m.publish_time_ns <= m.log_time_ns for m in recorded)
        assert [m.publish_time_ns for m in recorded] == sorted(m.publish_time_ns for m in recorded)
    info = reader.topics["/rec/vibration"]
    assert info.type_name == "std_msgs/msg/Float32MultiArray"
    assert info.offered_qos_profiles and info.offered_qos_profiles[0].reliability == "reliable"
    assert info.type_description_hash.startswith("RIHS01_")


def test_kill_9_leaves_a_recoverable_file(tmp_path, publisher):
    _, publishers = publisher
    bag = tmp_path / "killed"
    vibration = {"/rec/vibration": publishers["/rec/vibration"]}
    process = start_recorder(bag, "/rec/vibration", "--chunk-size", "8192")  # ~2 chunks per message
    wait_for_subscriptions(vibration, process)
    sent = publish_all(vibration, 40)
    time.sleep(1.0)  # the callbacks write what DDS delivered (not asserted: whatever is on disk must read back)
    os.kill(process.pid, signal.SIGKILL)
    process.communicate(timeout=30)
    files = list(bag.glob("*.mcap"))
    assert len(files) == 1 and not (bag / "metadata.yaml").exists()
    with pytest.raises(BagError, match=r"killed_0\.mcap: truncated .*recover=True"):
        BagReader(bag)
    recovered = list(BagReader(bag, recover=True).messages())
    assert recovered, "nothing recovered"
    expected = [message for _, message in sent]
    assert all(same(m.message, e) for m, e in zip(recovered, expected, strict=False))
    assert len(recovered) <= len(expected)


def recovered_messages(bag: Path) -> list:
    """What ``recover`` reads back from a bag being written (nothing while its first chunk is not on disk)."""
    try:
        return list(BagReader(bag, recover=True).messages())
    except (BagError, FileNotFoundError):
        return []


def test_kill_9_with_default_chunks_loses_only_the_open_chunk(tmp_path, publisher):
    # A sensor stream (1024 float32 samples at 50 Hz, ~200 kB/s) far below the 1 MiB chunk size: by size alone a
    # SIGKILL lost everything. Chunks also end by log time (DEFAULT_RECORD_CHUNK_DURATION), so a chunk is on disk
    # before one chunk's worth of bytes was sent, and a kill then leaves an intact prefix. The condition is on the
    # data sent, not on a wall-clock bound; how many seconds of tail a kill loses is benchmarks/bench_recorder.py's.
    _, publishers = publisher
    bag = tmp_path / "killed"
    vibration = {"/rec/vibration": publishers["/rec/vibration"]}
    process = start_recorder(bag, "/rec/vibration")
    wait_for_subscriptions(vibration, process)
    chunk_by_size = DEFAULT_CHUNK_SIZE // (4 * 1024)  # messages of 4 KiB that fill a chunk by size alone
    sent = 0
    while sent < chunk_by_size - 1 and not (sent % 10 == 0 and recovered_messages(bag)):
        vibration["/rec/vibration"].publish(make_message("/rec/vibration", sent))
        sent += 1
        time.sleep(0.02)
    os.kill(process.pid, signal.SIGKILL)
    process.communicate(timeout=30)
    recovered = recovered_messages(bag)
    assert recovered, f"no chunk on disk after {sent} messages ({sent * 4} KiB)"
    expected = [make_message("/rec/vibration", i) for i in range(sent)]
    assert len(recovered) <= sent and all(same(m.message, e) for m, e in zip(recovered, expected, strict=False))
