"""The recorder writes the QoS each topic's publishers offered, also for a topic that appeared on the graph through a
subscriber first (a monitor waiting for /vibration): it waits for a publisher instead of recording an empty QoS."""

from __future__ import annotations

import pytest

rclpy = pytest.importorskip("rclpy")

from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402

from frictiondamper_ros.bag.reader import BagReader  # noqa: E402
from frictiondamper_ros.ros.recorder import Recorder  # noqa: E402

from ros_harness import spin_until  # noqa: E402

pytestmark = pytest.mark.ros
TOPIC = "/qos_check/late"


def test_a_topic_seen_first_through_its_subscriber_is_recorded_with_its_publishers_qos(tmp_path):
    context = rclpy.Context()
    rclpy.init(context=context)
    executor = SingleThreadedExecutor(context=context)
    listener = rclpy.create_node("qos_listener", context=context)
    source = rclpy.create_node("qos_source", context=context)
    recording = rclpy.create_node("qos_recorder", context=context)
    try:
        for node in (listener, source, recording):
            executor.add_node(node)
        best_effort = QoSProfile(depth=7, reliability=ReliabilityPolicy.BEST_EFFORT)
        listener.create_subscription(Float64, TOPIC, lambda message: None, best_effort)
        assert spin_until(executor, lambda: TOPIC in dict(recording.get_topic_names_and_types()))
        recorder = Recorder(recording, tmp_path / "bag", [TOPIC])
        spin_until(executor, lambda: bool(recorder.subscribed), timeout=1.0)
        assert recorder.subscribed == ()  # only a subscriber so far: nothing offered, nothing to record
        publisher = source.create_publisher(Float64, TOPIC, best_effort)
        assert spin_until(executor, lambda: bool(recorder.subscribed))
        assert spin_until(executor, lambda: publisher.get_subscription_count() >= 2)
        for value in range(20):
            publisher.publish(Float64(data=float(value)))
            executor.spin_once(timeout_sec=0.01)
        spin_until(executor, lambda: recorder.message_count >= 10, timeout=5.0)
        recorder.close()
    finally:
        executor.shutdown()
        for node in (listener, source, recording):
            node.destroy_node()
        rclpy.try_shutdown(context=context)
    (profile,) = BagReader(tmp_path / "bag").topics[TOPIC].offered_qos_profiles
    assert profile.to_dict()["reliability"] == "best_effort"
