"""The ROS-free squeal-monitor pipeline and its configuration, shared by the live node and offline replay."""

from frictiondamper_ros.monitor.config import PARAMETERS, MonitorConfig, ParameterSpec, load_parameter_file
from frictiondamper_ros.monitor.pipeline import Level, MonitorPipeline, MonitorResult, PredictionUncertainty

__all__ = [
    "PARAMETERS",
    "Level",
    "MonitorConfig",
    "MonitorPipeline",
    "MonitorResult",
    "ParameterSpec",
    "PredictionUncertainty",
    "load_parameter_file",
]
