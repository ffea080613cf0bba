"""frictiondamper_ros: railway-wheel squeal monitoring and ring-damper friction dissipation.

Layers (arrows point one way): ``physics`` and ``signals`` are plain Python (no ROS); ``monitor`` joins them
into one pipeline; ``bag``, ``node`` and ``cli`` adapt it to rosbag2 files, ROS 2 and the command line.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("frictiondamper_ros")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0+unknown"

__all__ = ["__version__"]
