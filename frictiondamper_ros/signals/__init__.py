"""Signal processing: squeal tone estimation, detection and streaming windows. No ROS import."""
