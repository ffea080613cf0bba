"""The wheel_rig node's parameters and command as a ROS user meets them: integers for doubles are taken, as the
monitor takes them, and a clamped command after one that was taken is always said."""

from __future__ import annotations

import pytest

rclpy = pytest.importorskip("rclpy")

from rclpy.parameter import Parameter  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402

from frictiondamper_ros.ros.wheel_rig import WheelRigNode  # noqa: E402

pytestmark = pytest.mark.ros


@pytest.fixture
def context():
    context = rclpy.Context()
    rclpy.init(context=context)
    yield context
    rclpy.shutdown(context=context)


def test_integers_for_doubles_are_taken_at_start_and_when_set(context):
    node = WheelRigNode(context=context, parameter_overrides=[Parameter("ring.mass", value=3),
                                                               Parameter("sample_rate", value=25600)])
    try:
        assert node.get_parameter("ring.mass").value == 3.0
        assert node.get_parameter("ring.mass").type_ == Parameter.Type.DOUBLE
        assert node.get_parameter("sample_rate").value == 25600.0  # read-only, still a double
        assert node.describe_parameter("sample_rate").read_only
        (result,) = node.set_parameters([Parameter("actuator.max_force", value=6000)])
        assert result.successful, result.reason
        assert node.get_parameter("actuator.max_force").value == 6000.0
        # A wrong type is still refused, and the range still holds.
        (result,) = node.set_parameters([Parameter("actuator.max_force", value="a lot")])
        assert not result.successful
        (result,) = node.set_parameters([Parameter("ring.mass", value=10**9)])
        assert not result.successful
    finally:
        node.destroy_node()


def test_a_clamped_command_after_a_taken_one_is_always_logged(context, monkeypatch):
    node = WheelRigNode(context=context)
    warnings: list[tuple[str, dict]] = []

    class Logger:
        def warn(self, message, **kwargs):
            warnings.append((message, kwargs))

    monkeypatch.setattr(node, "get_logger", lambda: Logger())
    try:
        for value in (99999.0, 99998.0, 3000.0, 99997.0):
            node._on_command(Float64(data=value))
        # The first of each run of clamped commands is logged unthrottled; a repeat within a run may be throttled.
        assert [(message.split(" N ")[0], kwargs) for message, kwargs in warnings] == [
            ("normal-force command 99999", {}),
            ("normal-force command 99998", {"throttle_duration_sec": pytest.approx(5.0)}),
            ("normal-force command 99997", {}),
        ]
        assert "clamped to 5000 N" in warnings[0][0]
    finally:
        node.destroy_node()
