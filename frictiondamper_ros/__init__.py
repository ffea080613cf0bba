"""frictiondamper_ros: railway-wheel squeal monitoring and ring-damper friction dissipation.

Layers (arrows point one way, ``.importlinter`` keeps them so): ``physics``, ``signals`` and ``bag`` (rosbag2
files) are plain Python; ``monitor`` joins physics and signals into one pipeline; ``scenario`` and ``analysis``
write and analyse recordings offline; ``ros`` (everything that imports rclpy) and ``charts`` adapt them to ROS 2
and to figures; ``cli`` is the command line over all of them.
"""

#: The release: package.xml and setup.py carry the same, and test_packaging checks that they, the installed metadata
#: and ``frictiondamper --version`` agree. A literal, not importlib.metadata, which costs more than the rest of
#: ``--version``.
__version__ = "0.1.0"

__all__ = ["__version__"]
