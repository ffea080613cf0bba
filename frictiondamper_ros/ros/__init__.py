"""Everything that imports rclpy: the package's executables and their adapters to ROS 2.

``squeal_monitor`` (the node), ``player`` and ``recorder`` (bags over DDS), ``live_replay`` (a recording played
into a running node), ``qos`` (bag QoS <-> rclpy), ``executable`` (signals, spin, shutdown) and ``environment``
(loopback DDS defaults, set before rclpy starts). The layers below (physics, signals, monitor, bag, scenario,
analysis, charts) never import rclpy; ``.importlinter`` holds them to it.
"""
