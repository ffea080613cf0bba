"""The ROS-free squeal-monitor pipeline and its configuration, shared by the live node and offline replay.

The names below load on first use (PEP 562): importing one light submodule, as the recorder's parameter probe does
with :mod:`.parameter_table`, :mod:`.recorded_parameters` and :mod:`.topics`, does not bring in the pipeline and
the physics and signal processing it runs on.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from frictiondamper_ros.lazy_api import lazy_api

#: Each name of the API -> the module that defines it.
_API = {
    "PARAMETERS": "parameter_table",
    "Level": "pipeline",
    "MonitorConfig": "config",
    "MonitorPipeline": "pipeline",
    "MonitorResult": "pipeline",
    "ParameterSpec": "parameter_table",
    "PredictionUncertainty": "pipeline",
    "load_parameter_file": "config",
}

if TYPE_CHECKING:
    from frictiondamper_ros.monitor.config import MonitorConfig, load_parameter_file
    from frictiondamper_ros.monitor.parameter_table import PARAMETERS, ParameterSpec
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


__getattr__, __dir__ = lazy_api(__name__, _API)
