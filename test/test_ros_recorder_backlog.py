"""A recorder that falls behind a reliable stream for a moment (a loaded machine, a slow callback) loses nothing:
its readers keep a backlog deeper than a burst of a few seconds. With a reader history of 100 (before), the DDS
acknowledged every sample of a 500-message burst and then dropped the oldest 400 from the reader's history
before the recorder's callbacks could take them: acknowledged, then lost, as the first 60-minute soak's 30 chunks
most likely were (that run did not record which ones went missing)."""

from __future__ import annotations

import pytest

rclpy = pytest.importorskip("rclpy")

from rclpy.duration import Duration  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import QoSProfile  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402

from frictiondamper_ros.bag import cdr  # noqa: E402
from frictiondamper_ros.bag.reader import BagReader  # noqa: E402
from frictiondamper_ros.ros.recorder import Recorder  # noqa: E402

from ros_harness import spin_until  # noqa: E402

pytestmark = pytest.mark.ros
TOPIC = "/backlog_check/value"
BURST = 500  # messages published while the recorder does not spin: 5 s of the soak's 100 messages/s


def test_a_burst_the_recorder_did_not_spin_through_is_recorded_whole(tmp_path):
    context = rclpy.Context()
    rclpy.init(context=context)
    executor = SingleThreadedExecutor(context=context)
    source = rclpy.create_node("backlog_source", context=context)
    recording = rclpy.create_node("backlog_recorder", context=context)
    try:
        executor.add_node(recording)
        publisher = source.create_publisher(Float64, TOPIC, QoSProfile(depth=2 * BURST))  # reliable
        recorder = Recorder(recording, tmp_path / "bag", [TOPIC])
        assert spin_until(executor, lambda: bool(recorder.subscribed))
        assert spin_until(executor, lambda: publisher.get_subscription_count() >= 1)
        for value in range(BURST):  # the recorder's executor does not spin: its callbacks fall behind
            publisher.publish(Float64(data=float(value)))
        # Acknowledged = in the recorder's reader history; what a shallow history dropped is acknowledged too.
        assert publisher.wait_for_all_acked(Duration(seconds=30))
        spin_until(executor, lambda: recorder.message_count >= BURST)
        executor.spin_once(timeout_sec=0.2)  # nothing more than the burst may arrive either
        recorder.close()
    finally:
        executor.shutdown()
        for node in (source, recording):
            node.destroy_node()
        rclpy.try_shutdown(context=context)
    values = [cdr.decode_float64(m.data) for m in BagReader(tmp_path / "bag").messages(deserialize=False)]
    assert values == [float(k) for k in range(BURST)]
