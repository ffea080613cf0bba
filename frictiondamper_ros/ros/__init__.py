"""Everything that imports rclpy: the package's executables and their adapters to ROS 2.

``squeal_monitor`` (the node), ``player`` and ``recorder`` (bags over DDS), ``live_replay`` (a recording played
into a running node), ``raw_chunks`` (the node's vibration chunks as views of their CDR bytes), ``qos`` (bag QoS
<-> rclpy), ``executable`` (signals, spin, shutdown) and ``environment`` (loopback DDS defaults, set before rclpy
starts, and the one-line refusal of a command that needs ROS where it is not installed). The layers below
(physics, signals, monitor, bag, scenario, analysis, charts) never import rclpy; ``.importlinter`` holds them to it.
"""
