"""QoS profiles as rosbag2 records them (``offered_qos_profiles``), without needing ROS to read or write them.

rosbag2 Jazzy (metadata version 9, ``rosbag2_storage/src/rosbag2_storage/qos.cpp``) stores, per topic, the list
of QoS profiles the publishers offered when recording: policies as lower-case names (``keep_last``,
``reliable``, ``volatile``, ``automatic``, ``unknown`` ...), durations as ``{sec, nsec}``. In the MCAP channel
metadata the list is a YAML string; in metadata.yaml it is a nested YAML sequence. Publishers discovered
through the graph report ``history: unknown`` and ``depth: 0`` (DDS does not share them) and infinite
durations as ``{sec: 9223372036, nsec: 854775807}``.
"""

from __future__ import annotations

import functools
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

from frictiondamper_ros.bag import yaml_text

__all__ = [
    "DURATION_INFINITE_NS",
    "QosProfile",
    "adapt_offer_to_recorded_offers",
    "adapt_request_to_offers",
    "dump_qos_profiles",
    "parse_qos_profiles",
]

#: RMW_DURATION_INFINITE = {9223372036 s, 854775807 ns} = 2**63 - 1 ns.
DURATION_INFINITE_NS = 2**63 - 1

_HISTORY = ("system_default", "keep_last", "keep_all", "unknown")
_RELIABILITY = ("system_default", "reliable", "best_effort", "unknown", "best_available")
_DURABILITY = ("system_default", "transient_local", "volatile", "unknown", "best_available")
_LIVELINESS = ("system_default", "automatic", "manual_by_node", "manual_by_topic", "unknown", "best_available")
# Integer codes used by metadata versions <= 8 (the rmw enum values).
_LEGACY_CODES = {
    "history": dict(enumerate(_HISTORY)),
    "reliability": dict(enumerate(_RELIABILITY)),
    "durability": dict(enumerate(_DURABILITY)),
    "liveliness": dict(enumerate(_LIVELINESS)),
}


@dataclass(frozen=True)
class QosProfile:
    """One QoS profile with rosbag2's field names; durations in nanoseconds (2**63 - 1 = infinite).

    The defaults are what rosbag2 records for a default publisher found on the graph.
    """

    history: str = "unknown"
    depth: int = 0
    reliability: str = "reliable"
    durability: str = "volatile"
    deadline_ns: int = DURATION_INFINITE_NS
    lifespan_ns: int = DURATION_INFINITE_NS
    liveliness: str = "automatic"
    liveliness_lease_duration_ns: int = DURATION_INFINITE_NS
    avoid_ros_namespace_conventions: bool = False

    def __post_init__(self) -> None:
        for field, allowed in (("history", _HISTORY), ("reliability", _RELIABILITY), ("durability", _DURABILITY),
                               ("liveliness", _LIVELINESS)):
            if getattr(self, field) not in allowed:
                raise ValueError(f"{field} must be one of {', '.join(allowed)}, got {getattr(self, field)!r}")
        if not 0 <= self.depth < 2**32:
            raise ValueError(f"depth must be in [0, 2**32), got {self.depth}")
        for field in ("deadline_ns", "lifespan_ns", "liveliness_lease_duration_ns"):
            if not 0 <= getattr(self, field) <= DURATION_INFINITE_NS:
                raise ValueError(f"{field} must be in [0, 2**63 - 1], got {getattr(self, field)}")

    # -- rosbag2 YAML -------------------------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """The mapping rosbag2 writes for this profile (key order as in rosbag2)."""
        return {
            "history": self.history,
            "depth": self.depth,
            "reliability": self.reliability,
            "durability": self.durability,
            "deadline": _duration_dict(self.deadline_ns),
            "lifespan": _duration_dict(self.lifespan_ns),
            "liveliness": self.liveliness,
            "liveliness_lease_duration": _duration_dict(self.liveliness_lease_duration_ns),
            "avoid_ros_namespace_conventions": self.avoid_ros_namespace_conventions,
        }

    @classmethod
    def from_dict(cls, node: Mapping[str, Any]) -> QosProfile:
        """Parse one profile of metadata version 9 (names) or <= 8 (integer codes)."""

        def policy(field: str) -> str:
            value = node.get(field, "unknown")
            if isinstance(value, int) and not isinstance(value, bool):
                return _LEGACY_CODES[field].get(value, "unknown")
            return str(value)

        return cls(
            history=policy("history"),
            depth=int(node.get("depth", 0)),
            reliability=policy("reliability"),
            durability=policy("durability"),
            deadline_ns=_duration_ns(node.get("deadline")),
            lifespan_ns=_duration_ns(node.get("lifespan")),
            liveliness=policy("liveliness"),
            liveliness_lease_duration_ns=_duration_ns(node.get("liveliness_lease_duration")),
            avoid_ros_namespace_conventions=bool(node.get("avoid_ros_namespace_conventions", False)),
        )


#: rclcpp's default QoS as rosbag2 uses it when it cannot adapt (keep_last 10, reliable, volatile, unspecified
#: durations).
ROSBAG2_DEFAULT_QOS = QosProfile(history="keep_last", depth=10, reliability="reliable", durability="volatile",
                                 deadline_ns=0, lifespan_ns=0, liveliness="system_default",
                                 liveliness_lease_duration_ns=0)


def _duration_dict(nanoseconds: int) -> dict[str, int]:
    sec, nsec = divmod(int(nanoseconds), 1_000_000_000)
    return {"sec": sec, "nsec": nsec}


def _duration_ns(node: Any) -> int:
    if node is None:
        return 0
    total = int(node.get("sec", 0)) * 1_000_000_000 + int(node.get("nsec", 0))
    # Foxy-era "infinite" values (rosbag2 maps them to RMW_DURATION_INFINITE on reading).
    if total > DURATION_INFINITE_NS or (int(node.get("sec", 0)), int(node.get("nsec", 0))) in (
        (0x7FFFFFFF, 0xFFFFFFFF), (0x7FFFFFFF, 0x7FFFFFFF)):
        return DURATION_INFINITE_NS
    return total


def dump_qos_profiles(profiles: Iterable[QosProfile]) -> str:
    """The ``offered_qos_profiles`` channel-metadata string (block YAML, ``[]`` when empty)."""
    return _dump_profiles(tuple(profiles))


@functools.lru_cache(maxsize=64)
def _dump_profiles(profiles: tuple[QosProfile, ...]) -> str:  # topics of a bag mostly share their profiles
    return yaml_text.dump([profile.to_dict() for profile in profiles]) if profiles else "[]"


def parse_qos_profiles(data: str | Sequence[Any] | None) -> tuple[QosProfile, ...]:
    """Parse ``offered_qos_profiles`` from channel metadata (a YAML string) or metadata.yaml (a list).

    Raises
    ------
    ValueError
        If the text is not a YAML list of profiles.
    """
    if data is None or data == "":
        return ()
    node = yaml_text.load(data) if isinstance(data, str) else data
    if node is None:
        return ()
    if not isinstance(node, list) or not all(isinstance(item, Mapping) for item in node):
        raise ValueError(f"offered_qos_profiles must be a YAML list of mappings, got {data!r:.80}")
    return tuple(QosProfile.from_dict(item) for item in node)


def adapt_offer_to_recorded_offers(profiles: Sequence[QosProfile]) -> QosProfile:
    """The QoS a player offers, as rosbag2's ``Rosbag2QoS::adapt_offer_to_recorded_offers``.

    If all recorded profiles agree on the policies that affect compatibility (reliability, durability, deadline,
    liveliness, lease duration), the first one with the default history (keep_last 10); otherwise (or with no
    profile) rclcpp's default.
    """
    if not profiles:
        return ROSBAG2_DEFAULT_QOS
    first = profiles[0]
    def compatibility(p: QosProfile) -> tuple[Any, ...]:  # history and lifespan do not affect matching
        return p.reliability, p.durability, p.deadline_ns, p.liveliness, p.liveliness_lease_duration_ns

    same = all(compatibility(p) == compatibility(first) for p in profiles[1:])
    if not same:
        return ROSBAG2_DEFAULT_QOS
    return replace(first, history="keep_last", depth=10)


def adapt_request_to_offers(profiles: Sequence[QosProfile], depth: int = 10) -> QosProfile:
    """The QoS a recorder requests, as rosbag2's ``Rosbag2QoS::adapt_request_to_offers``.

    Reliable only if every publisher offers reliable, transient-local only if every one offers it; history
    keep_last ``depth``; deadline and liveliness unspecified (compatible with any offer).
    """
    reliable = bool(profiles) and all(p.reliability == "reliable" for p in profiles)
    transient = bool(profiles) and all(p.durability == "transient_local" for p in profiles)
    return replace(
        ROSBAG2_DEFAULT_QOS,
        depth=depth,
        reliability="reliable" if reliable or not profiles else "best_effort",
        durability="transient_local" if transient else "volatile",
    )
