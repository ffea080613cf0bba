"""rosbag2-compatible MCAP reading and writing, without ROS.

:class:`BagWriter` (:mod:`.writer`) and :class:`BagReader` (:mod:`.reader`) need no ROS: message classes and
``rclpy.serialization`` are imported only to (de)serialize messages (:mod:`.typesupport`), and :mod:`.cdr` encodes
the package's own messages without them. Recording and playing over DDS, which need rclpy, live in
:mod:`frictiondamper_ros.ros.recorder` and :mod:`frictiondamper_ros.ros.player`.

The names below load on first use (PEP 562): ``import frictiondamper_ros.bag.writer``'s error classes, as the CLI
does, does not bring in the reader.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from frictiondamper_ros.lazy_api import lazy_api

#: Each name of the API -> the module that defines it.
_API = {
    "BagError": "reader",
    "BagMessage": "reader",
    "BagReader": "reader",
    "BagWriter": "writer",
    "BagWriterError": "writer",
    "QosProfile": "qos",
    "TopicInfo": "reader",
}

if TYPE_CHECKING:
    from frictiondamper_ros.bag.qos import QosProfile
    from frictiondamper_ros.bag.reader import BagError, BagMessage, BagReader, TopicInfo
    from frictiondamper_ros.bag.writer import BagWriter, BagWriterError

__all__ = ["BagError", "BagMessage", "BagReader", "BagWriter", "BagWriterError", "QosProfile", "TopicInfo"]


__getattr__, __dir__ = lazy_api(__name__, _API)
