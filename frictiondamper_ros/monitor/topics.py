"""The squeal monitor's node name and topic names, defined once for the node, offline analysis, play and record.

Names are as the node declares them: ``vibration`` and the outputs are relative (a namespace or a remapping moves
them), ``~/windows`` is private (under the node's own name), ``/diagnostics`` is absolute like every ROS diagnostics
publisher's. Bags store the fully qualified names; :func:`qualified` gives them for a node in the root namespace.
"""

from __future__ import annotations

NODE_NAME = "squeal_monitor"

#: Input: consecutive samples of one sensor (std_msgs/Float32MultiArray).
VIBRATION_TOPIC = "vibration"

SQUEAL_FREQUENCY_TOPIC = "squeal/frequency"  # Hz
SQUEAL_AMPLITUDE_TOPIC = "squeal/amplitude"  # m, base displacement amplitude X0
ENERGY_PER_CYCLE_TOPIC = "damper/energy_per_cycle"  # J
POWER_TOPIC = "damper/power"  # W
OPTIMAL_NORMAL_FORCE_TOPIC = "damper/optimal_normal_force"  # N
MAX_POWER_TOPIC = "damper/max_power"  # W
REGIME_TOPIC = "damper/regime"
#: Slope of ln(squeal amplitude) over the last squeal windows [1/s] (frictiondamper_ros.monitor.growth).
GROWTH_RATE_TOPIC = "squeal/growth_rate"
#: The monitor's normal-force command when control is enabled [N] (frictiondamper_ros.monitor.control).
NORMAL_FORCE_COMMAND_TOPIC = "damper/normal_force_command"
#: The normal force the actuator applies [N]: the monitor's model uses it when it is published.
APPLIED_NORMAL_FORCE_TOPIC = "damper/applied_normal_force"
#: One record per analysed window and per rejected chunk (diagnostic_msgs/DiagnosticArray, stamp = window end).
WINDOWS_TOPIC = "~/windows"
#: One summary status per period (diagnostic_msgs/DiagnosticArray), by the diagnostic_updater convention.
DIAGNOSTICS_TOPIC = "/diagnostics"
#: Where every ROS node announces its parameter changes (rcl_interfaces/msg/ParameterEvent).
PARAMETER_EVENTS_TOPIC = "/parameter_events"
#: One record after each squeal event while ``calibration.enabled`` (diagnostic_msgs/DiagnosticArray, stamp = the
#: event's end): the event's identification and the tracked friction (frictiondamper_ros.monitor.calibration).
CALIBRATION_TOPIC = "~/calibration"

#: The numeric outputs (std_msgs/Float64, SI units), in the order they are published.
NUMERIC_TOPIC_NAMES: tuple[str, ...] = (SQUEAL_FREQUENCY_TOPIC, SQUEAL_AMPLITUDE_TOPIC, ENERGY_PER_CYCLE_TOPIC,
                                        POWER_TOPIC, OPTIMAL_NORMAL_FORCE_TOPIC, MAX_POWER_TOPIC)

#: Every output topic with its message type name, as recorded in bags.
OUTPUT_TYPES: dict[str, str] = {
    **{name: "std_msgs/msg/Float64" for name in NUMERIC_TOPIC_NAMES},
    REGIME_TOPIC: "std_msgs/msg/String",
    GROWTH_RATE_TOPIC: "std_msgs/msg/Float64",
    NORMAL_FORCE_COMMAND_TOPIC: "std_msgs/msg/Float64",
    WINDOWS_TOPIC: "diagnostic_msgs/msg/DiagnosticArray",
    DIAGNOSTICS_TOPIC: "diagnostic_msgs/msg/DiagnosticArray",
    CALIBRATION_TOPIC: "diagnostic_msgs/msg/DiagnosticArray",
}


def qualified(name: str, node_name: str = NODE_NAME) -> str:
    """The fully qualified spelling of a topic name for a node in the root namespace.

    ``vibration`` -> ``/vibration``, ``~/windows`` -> ``/squeal_monitor/windows``.
    """
    if name.startswith("~"):
        return f"/{node_name}{name[1:]}"
    return "/" + name.lstrip("/")
