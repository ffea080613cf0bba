"""Monitor results as serialized ROS messages, shared by the live node and offline analysis (no rclpy).

A window with squeal becomes the six ``std_msgs/Float64`` outputs and ``damper/regime``; every result becomes one
record on ``~/windows`` (a ``diagnostic_msgs/DiagnosticArray`` stamped with the window's end, holding all its numbers
and their uncertainties), published right after the window's numbers; each period's summary
(:mod:`frictiondamper_ros.monitor.status`) becomes one ``/diagnostics`` array. The messages are encoded straight to CDR
(:mod:`frictiondamper_ros.bag.cdr`): the node publishes these bytes and offline analysis writes them to a bag, so an
offline output bag holds byte for byte what the node publishes.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

from frictiondamper_ros.bag import cdr
from frictiondamper_ros.monitor import topics
from frictiondamper_ros.monitor.control import ControlDecision
from frictiondamper_ros.monitor.growth import GrowthRate
from frictiondamper_ros.monitor.pipeline import MonitorResult
from frictiondamper_ros.monitor.status import PeriodStatus
from frictiondamper_ros.monitor.topics import (
    GROWTH_RATE_TOPIC,
    NODE_NAME,
    NORMAL_FORCE_COMMAND_TOPIC,
    REGIME_TOPIC,
    WINDOWS_TOPIC,
)

#: Numeric output topics (std_msgs/Float64, SI units) and how each is read off a publishable result.
NUMERIC_TOPICS: dict[str, Callable[[MonitorResult], float]] = {
    topics.SQUEAL_FREQUENCY_TOPIC: lambda r: r.tone.frequency,
    topics.SQUEAL_AMPLITUDE_TOPIC: lambda r: r.tone.displacement_amplitude,
    topics.ENERGY_PER_CYCLE_TOPIC: lambda r: r.prediction.energy_per_cycle,
    topics.POWER_TOPIC: lambda r: r.prediction.power,
    topics.OPTIMAL_NORMAL_FORCE_TOPIC: lambda r: r.prediction.optimal_normal_force,
    topics.MAX_POWER_TOPIC: lambda r: r.prediction.max_power,
}


class StatusIdentity(NamedTuple):
    """How a monitor's statuses are named: the status ``name`` and the ``hardware_id`` (sensor or wheel id)."""

    name: str
    hardware_id: str


def status_identity(node_name: str = f"/{NODE_NAME}", hardware_id: str = "") -> StatusIdentity:
    """The identity of a monitor: the status is named after the node's fully qualified name.

    ``/bogie1/front_left/squeal_monitor`` -> ``bogie1/front_left/squeal_monitor: squeal``.
    """
    return StatusIdentity(f"{node_name.lstrip('/')}: squeal", hardware_id)


def window_record_payload(result: MonitorResult, identity: StatusIdentity,
                          key_values: list[tuple[str, str]] | None = None) -> bytes:
    """One DiagnosticArray with one status: OK (no squeal), WARN (squeal) or ERROR (bad input / model state).

    ``key_values`` are ``result.key_values()`` when the caller has them already.
    """
    status = cdr.DiagnosticStatusFields(int(result.level), identity.name, result.message, identity.hardware_id,
                                        result.key_values() if key_values is None else key_values)
    return cdr.diagnostic_array(result.stamp_ns, [status])


def period_status_payload(status: PeriodStatus, identity: StatusIdentity) -> bytes:
    """The ``/diagnostics`` array of one period's summary status."""
    fields = cdr.DiagnosticStatusFields(int(status.level), identity.name, status.message, identity.hardware_id,
                                        list(status.values))
    return cdr.diagnostic_array(status.stamp_ns, [fields])


def output_payloads(result: MonitorResult, identity: StatusIdentity,
                    key_values: list[tuple[str, str]] | None = None, *, growth: GrowthRate | None = None,
                    control: ControlDecision | None = None) -> list[tuple[str, bytes]]:
    """(topic, CDR bytes) for one result: the numbers only when publishable (with ``squeal/growth_rate`` when a
    growth rate is given), the normal-force command when a control decision is given, and the window record
    always, in that order (so a subscriber matches the numbers to the record that follows them, which carries the
    stamp, the growth rate's σ and the control action). ``key_values``: the whole record's, when the caller has
    them (:class:`~frictiondamper_ros.monitor.session.MonitorSession` does); default the result's, the growth
    rate's and the control decision's."""
    payloads: list[tuple[str, bytes]] = []
    if result.publishable:
        payloads += [(name, cdr.float64(float(read(result)))) for name, read in NUMERIC_TOPICS.items()]
        payloads.append((REGIME_TOPIC, cdr.string(result.prediction.regime)))
        if growth is not None:
            payloads.append((GROWTH_RATE_TOPIC, cdr.float64(growth.rate)))
    if control is not None:
        payloads.append((NORMAL_FORCE_COMMAND_TOPIC, cdr.float64(control.command)))
    if key_values is None:
        key_values = [*result.key_values(), *(growth.key_values() if growth is not None else ()),
                      *(control.key_values() if control is not None else ())]
    payloads.append((WINDOWS_TOPIC, window_record_payload(result, identity, key_values)))
    return payloads
