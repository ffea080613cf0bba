"""rosbag2-compatible MCAP reading and writing."""
