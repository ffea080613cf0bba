"""Physics core: the friction-damper paper in closed form and an exact simulator. No ROS import."""
