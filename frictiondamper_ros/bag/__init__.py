"""rosbag2-compatible MCAP reading and writing.

:class:`BagWriter` and :class:`BagReader` need no ROS (message classes and ``rclpy.serialization`` are imported
only to (de)serialize messages); :mod:`.record` and :mod:`.player` record and play over DDS with rclpy.
"""

from frictiondamper_ros.bag.qos import QosProfile
from frictiondamper_ros.bag.reader import BagError, BagMessage, BagReader, TopicInfo
from frictiondamper_ros.bag.writer import BagWriter, BagWriterError

__all__ = ["BagError", "BagMessage", "BagReader", "BagWriter", "BagWriterError", "QosProfile", "TopicInfo"]
