"""frictiondamper_ros: railway-wheel squeal monitoring and ring-damper friction dissipation.

Layers (arrows point one way, ``.importlinter`` keeps them so): ``physics``, ``signals`` and ``bag`` (rosbag2
files) are plain Python; ``monitor`` joins physics and signals into one pipeline; ``scenario`` and ``analysis``
write and analyse recordings offline; ``ros`` (everything that imports rclpy) and ``charts`` adapt them to ROS 2
and to figures; ``cli`` is the command line over all of them.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("frictiondamper_ros")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0+unknown"

__all__ = ["__version__"]
