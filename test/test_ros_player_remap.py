"""`frictiondamper play --remap OLD:=NEW`, as `ros2 bag play --remap`: a bundled /vibration bag feeds a namespaced
monitor."""

from __future__ import annotations

from pathlib import Path

import pytest

rclpy = pytest.importorskip("rclpy")

from frictiondamper_ros.cli.play import remappings  # noqa: E402
from frictiondamper_ros.errors import InputError  # noqa: E402
from frictiondamper_ros.ros.player import BagPlayer  # noqa: E402

pytestmark = pytest.mark.ros
BAG = Path(__file__).resolve().parents[1] / "bags" / "curve_squeal"


def test_remap_arguments():
    assert remappings(["/vibration:=/bogie1/front_left/vibration", "a:=b"]) == {
        "/vibration": "/bogie1/front_left/vibration", "a": "b"}
    for bad in ("/vibration", ":=/x", "/vibration:="):
        with pytest.raises(InputError, match="--remap takes OLD:=NEW"):
            remappings([bad])


def test_a_remapped_topic_is_published_under_its_new_name():
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("remap_check", context=context)
    try:
        player = BagPlayer(BAG, node, topics=["/vibration"], remap={"vibration": "bogie1/front_left/vibration"})
        assert player.publishers["/vibration"].topic_name == "/bogie1/front_left/vibration"
        with pytest.raises(InputError, match="--remap of topics not played: /truth/squeal"):
            BagPlayer(BAG, node, topics=["/vibration"], remap={"/truth/squeal": "/x"})
        with pytest.raises(InputError, match="not a valid topic name"):
            BagPlayer(BAG, node, topics=["/vibration"], remap={"/vibration": "/a b"})
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)
