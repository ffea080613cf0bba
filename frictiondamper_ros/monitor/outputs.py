"""Monitor results as serialized ROS messages, shared by the live node and offline analysis (no rclpy).

A window with squeal becomes the six ``std_msgs/Float64`` outputs and ``damper/regime``; every result becomes one
``diagnostic_msgs/DiagnosticArray`` stamped with the window's end. The messages are encoded straight to CDR
(:mod:`frictiondamper_ros.bag.cdr`): the node publishes these bytes and offline analysis writes them to a bag, so an
offline output bag holds byte for byte what the node publishes.
"""

from __future__ import annotations

from collections.abc import Callable

from frictiondamper_ros.bag import cdr
from frictiondamper_ros.monitor import topics
from frictiondamper_ros.monitor.pipeline import MonitorResult
from frictiondamper_ros.monitor.topics import DIAGNOSTICS_TOPIC, NODE_NAME, REGIME_TOPIC

#: Numeric output topics (std_msgs/Float64, SI units) and how each is read off a publishable result.
NUMERIC_TOPICS: dict[str, Callable[[MonitorResult], float]] = {
    topics.SQUEAL_FREQUENCY_TOPIC: lambda r: r.tone.frequency,
    topics.SQUEAL_AMPLITUDE_TOPIC: lambda r: r.tone.displacement_amplitude,
    topics.ENERGY_PER_CYCLE_TOPIC: lambda r: r.prediction.energy_per_cycle,
    topics.POWER_TOPIC: lambda r: r.prediction.power,
    topics.OPTIMAL_NORMAL_FORCE_TOPIC: lambda r: r.prediction.optimal_normal_force,
    topics.MAX_POWER_TOPIC: lambda r: r.prediction.max_power,
}


def diagnostics_payload(result: MonitorResult, hardware_id: str,
                        key_values: list[tuple[str, str]] | None = None) -> bytes:
    """One DiagnosticArray with one status: OK (no squeal), WARN (squeal) or ERROR (bad input / model state).

    ``key_values`` are ``result.key_values()`` when the caller has them already.
    """
    status = cdr.DiagnosticStatusFields(int(result.level), f"{NODE_NAME}: squeal", result.message, hardware_id,
                                        result.key_values() if key_values is None else key_values)
    return cdr.diagnostic_array(result.stamp_ns, [status])


def output_payloads(result: MonitorResult, hardware_id: str,
                    key_values: list[tuple[str, str]] | None = None) -> list[tuple[str, bytes]]:
    """(topic, CDR bytes) for one result: the numbers only when publishable, diagnostics always, in that order."""
    payloads: list[tuple[str, bytes]] = []
    if result.publishable:
        payloads += [(name, cdr.float64(float(read(result)))) for name, read in NUMERIC_TOPICS.items()]
        payloads.append((REGIME_TOPIC, cdr.string(result.prediction.regime)))
    payloads.append((DIAGNOSTICS_TOPIC, diagnostics_payload(result, hardware_id, key_values)))
    return payloads
