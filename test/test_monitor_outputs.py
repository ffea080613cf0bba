"""The node's outputs as CDR bytes: what rclpy and a third-party decoder (rosbags) read back from them."""

from __future__ import annotations

import pytest
from rosbags.typesys import Stores, get_typestore

try:  # rclpy's reading of the bytes, in the tests marked ros (deselected, or skipped by conftest, without ROS)
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.serialization import deserialize_message, serialize_message
    from std_msgs.msg import Float64, String
except ImportError:
    pass

from frictiondamper_ros.bag import cdr
from frictiondamper_ros.monitor.outputs import NUMERIC_TOPICS, output_payloads, status_identity
from frictiondamper_ros.monitor.topics import REGIME_TOPIC, WINDOWS_TOPIC

from pipeline_samples import squeal_results

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


@pytest.mark.ros
@pytest.mark.parametrize("text", ["", "a", "abc", "abcd", "stick-slip", "µ ≥ 0"])
def test_string_decodes_in_rclpy_and_rosbags(text):
    payload = cdr.string(text)
    assert deserialize_message(payload, String).data == text
    assert TYPESTORE.deserialize_cdr(payload, "std_msgs/msg/String").data == text
    # A string has no padding inside: the bytes are serialize_message's except the final alignment.
    reference = serialize_message(String(data=text))
    assert payload == reference[:len(payload)]


@pytest.mark.ros
def test_float64_is_serialize_message_byte_for_byte():
    for value in (0.0, -1.5, 6.02e23, float("inf")):
        assert cdr.float64(value) == serialize_message(Float64(data=value))


@pytest.mark.ros
def test_window_records_decode_to_the_results_key_values():
    for result in squeal_results():
        payloads = output_payloads(result, status_identity(hardware_id="wheel_3"))
        topics = [topic for topic, _ in payloads]
        expected_topics = [*NUMERIC_TOPICS, REGIME_TOPIC, WINDOWS_TOPIC] if result.publishable else [
            WINDOWS_TOPIC]
        assert topics == expected_topics
        data = dict(payloads)
        for decoded in (deserialize_message(data[WINDOWS_TOPIC], DiagnosticArray),
                        TYPESTORE.deserialize_cdr(data[WINDOWS_TOPIC], "diagnostic_msgs/msg/DiagnosticArray")):
            assert decoded.header.stamp.sec * 1_000_000_000 + decoded.header.stamp.nanosec == result.stamp_ns
            assert decoded.header.frame_id == ""
            (status,) = decoded.status
            level = status.level[0] if isinstance(status.level, bytes) else int(status.level)
            assert level == int(result.level)
            assert (status.name, status.message, status.hardware_id) == (
                "squeal_monitor: squeal", result.message, "wheel_3")
            assert [(kv.key, kv.value) for kv in status.values] == result.key_values()
        # Same length as rclpy's serialization of the decoded message (same layout, padding included).
        assert len(serialize_message(deserialize_message(data[WINDOWS_TOPIC], DiagnosticArray))) == len(
            data[WINDOWS_TOPIC])
        if result.publishable:
            for topic, read in NUMERIC_TOPICS.items():
                assert deserialize_message(data[topic], Float64).data == read(result)
            assert deserialize_message(data[REGIME_TOPIC], String).data == result.prediction.regime


def test_diagnostic_array_rejects_values_it_cannot_encode():
    status = cdr.DiagnosticStatusFields(7, "n", "m", "h", [])
    with pytest.raises(ValueError, match="stamp_ns"):
        cdr.diagnostic_array(2**31 * 1_000_000_000, [status])
    with pytest.raises(ValueError, match="level"):
        cdr.diagnostic_array(0, [cdr.DiagnosticStatusFields(256, "n", "m", "h", [])])
    empty = TYPESTORE.deserialize_cdr(cdr.diagnostic_array(-1, []), "diagnostic_msgs/msg/DiagnosticArray")
    assert (empty.header.stamp.sec, empty.header.stamp.nanosec, empty.status) == (-1, 999_999_999, [])
