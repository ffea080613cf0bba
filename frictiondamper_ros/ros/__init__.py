"""Everything that imports rclpy: the package's executables and their adapters to ROS 2.

The layers below (physics, signals, monitor, bag, scenario, charts) never import rclpy.
"""
