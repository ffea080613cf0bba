"""Conversion of monitor results to ROS messages, shared by the live node and offline replay.

A window with squeal becomes the six ``std_msgs/Float64`` outputs and ``damper/regime``; every result becomes one
``diagnostic_msgs/DiagnosticArray`` stamped with the window's end.
"""

from __future__ import annotations

from collections.abc import Callable

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from std_msgs.msg import Float64, String

from frictiondamper_ros.monitor import MonitorResult

NODE_NAME = "squeal_monitor"
DIAGNOSTICS_TOPIC = "/diagnostics"
REGIME_TOPIC = "damper/regime"

#: Numeric output topics (std_msgs/Float64, SI units) and how each is read off a publishable result.
NUMERIC_TOPICS: dict[str, Callable[[MonitorResult], float]] = {
    "squeal/frequency": lambda r: r.tone.frequency,  # Hz
    "squeal/amplitude": lambda r: r.tone.displacement_amplitude,  # m, base displacement amplitude X0
    "damper/energy_per_cycle": lambda r: r.prediction.energy_per_cycle,  # J
    "damper/power": lambda r: r.prediction.power,  # W
    "damper/optimal_normal_force": lambda r: r.prediction.optimal_normal_force,  # N
    "damper/max_power": lambda r: r.prediction.max_power,  # W
}

#: Every output topic with its message type name, as recorded in bags.
OUTPUT_TYPES: dict[str, str] = {
    **{name: "std_msgs/msg/Float64" for name in NUMERIC_TOPICS},
    REGIME_TOPIC: "std_msgs/msg/String",
    DIAGNOSTICS_TOPIC: "diagnostic_msgs/msg/DiagnosticArray",
}


def diagnostics_message(result: MonitorResult, hardware_id: str) -> DiagnosticArray:
    """One DiagnosticArray with one status: OK (no squeal), WARN (squeal) or ERROR (bad input / model state)."""
    status = DiagnosticStatus(level=bytes([int(result.level)]), name=f"{NODE_NAME}: squeal", message=result.message,
                              hardware_id=hardware_id,
                              values=[KeyValue(key=key, value=value) for key, value in result.key_values()])
    array = DiagnosticArray(status=[status])
    array.header.stamp.sec, array.header.stamp.nanosec = divmod(result.stamp_ns, 1_000_000_000)
    return array


def output_messages(result: MonitorResult, hardware_id: str) -> list[tuple[str, object]]:
    """(topic, message) pairs for one result: the numbers only when publishable, diagnostics always, in order."""
    messages: list[tuple[str, object]] = []
    if result.publishable:
        messages += [(name, Float64(data=float(read(result)))) for name, read in NUMERIC_TOPICS.items()]
        messages.append((REGIME_TOPIC, String(data=result.prediction.regime)))
    messages.append((DIAGNOSTICS_TOPIC, diagnostics_message(result, hardware_id)))
    return messages
