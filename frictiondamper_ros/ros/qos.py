"""Conversion between the bag layer's :class:`~frictiondamper_ros.bag.qos.QosProfile` and rclpy's QoS profiles."""

from __future__ import annotations

from typing import Any

from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile, ReliabilityPolicy

from frictiondamper_ros.bag.qos import QosProfile


def from_rclpy(qos: Any) -> QosProfile:
    """Convert an ``rclpy.qos.QoSProfile`` (e.g. ``TopicEndpointInfo.qos_profile``)."""
    return QosProfile(
        history=qos.history.name.lower(),
        depth=int(qos.depth),
        reliability=qos.reliability.name.lower(),
        durability=qos.durability.name.lower(),
        deadline_ns=int(qos.deadline.nanoseconds),
        lifespan_ns=int(qos.lifespan.nanoseconds),
        liveliness=qos.liveliness.name.lower(),
        liveliness_lease_duration_ns=int(qos.liveliness_lease_duration.nanoseconds),
        avoid_ros_namespace_conventions=bool(qos.avoid_ros_namespace_conventions),
    )


def to_rclpy(profile: QosProfile) -> QoSProfile:
    """Return an ``rclpy.qos.QoSProfile``; ``unknown`` history becomes keep_last with depth >= 1."""

    def known(enum: Any, name: str, fallback: str) -> Any:
        return enum[(fallback if name == "unknown" else name).upper()]

    history = known(HistoryPolicy, profile.history, "keep_last")
    depth = profile.depth if history != HistoryPolicy.KEEP_LAST or profile.depth > 0 else 10
    return QoSProfile(
        history=history,
        depth=depth,
        reliability=known(ReliabilityPolicy, profile.reliability, "reliable"),
        durability=known(DurabilityPolicy, profile.durability, "volatile"),
        deadline=Duration(nanoseconds=profile.deadline_ns),
        lifespan=Duration(nanoseconds=profile.lifespan_ns),
        liveliness=known(LivelinessPolicy, profile.liveliness, "system_default"),
        liveliness_lease_duration=Duration(nanoseconds=profile.liveliness_lease_duration_ns),
        avoid_ros_namespace_conventions=profile.avoid_ros_namespace_conventions,
    )
