"""The running squeal monitor's parameters, read from its parameter services, for a recording's metadata.

A live recording made with control on replays to the commands the monitor sent only with the monitor's parameters
(:mod:`frictiondamper_ros.monitor.recorded_parameters`). :class:`MonitorParameterProbe` gets them as
``ros2 param dump`` does, with public rclpy only: it finds the monitor on the graph (a node named ``squeal_monitor``,
or one that publishes diagnostics on its own private ``~/windows``, a renamed monitor), asks its ``list_parameters``
service for every name, then its ``get_parameters`` for those of the monitor's table. Its changes while the
recording runs come from ``/parameter_events`` (:class:`ParameterChanges`), each at the time the monitor set it
(the event's stamp). A monitor is asked as soon as it appears, so a monitor started after the recorder is found too.

Exactly one monitor seen while recording: its parameters go into the bag's ``custom_data``. None, or several (which
one the recording is to be analysed with is not for the recorder to guess): :meth:`MonitorParameterProbe.finish`
says so in one line and the bag carries none.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Any

from frictiondamper_ros.monitor.parameter_table import SPECS
from frictiondamper_ros.monitor.recorded_parameters import ParameterChange, RecordedParameters
from frictiondamper_ros.monitor.topics import NODE_NAME, OUTPUT_TYPES, PARAMETER_EVENTS_TOPIC, WINDOWS_TOPIC
from frictiondamper_ros.ros.services import RESEND_SECONDS

__all__ = ["MonitorParameterProbe", "ParameterChanges", "monitor_nodes"]

_LOG = logging.getLogger(__name__)

#: The monitor's private windows topic under its node's fully qualified name (``/squeal_monitor`` + ``/windows``).
_WINDOWS_SUFFIX = WINDOWS_TOPIC.removeprefix("~")
_WINDOWS_TYPE = OUTPUT_TYPES[WINDOWS_TOPIC]


def _full_name(name: str, namespace: str) -> str:
    return f"{namespace.rstrip('/')}/{name}"


def monitor_nodes(node: Any) -> list[str]:
    """The fully qualified names of the squeal monitors ``node`` sees on the graph, sorted."""
    found = {_full_name(name, namespace) for name, namespace in node.get_node_names_and_namespaces()
             if name == NODE_NAME}
    for topic, types in node.get_topic_names_and_types():
        if topic.endswith(_WINDOWS_SUFFIX) and _WINDOWS_TYPE in types:
            found.update(full for e in node.get_publishers_info_by_topic(topic)
                         if topic == (full := _full_name(e.node_name, e.node_namespace)) + _WINDOWS_SUFFIX)
    return sorted(found)


class ParameterChanges:
    """The monitor table's parameter changes every node announces on ``/parameter_events``, each at the time its
    node set it (the event's stamp [ns]); start-up declarations are not changes."""

    def __init__(self, node: Any) -> None:
        from rcl_interfaces.msg import ParameterEvent

        self._events: list[tuple[str, ParameterChange]] = []
        node.create_subscription(ParameterEvent, PARAMETER_EVENTS_TOPIC, self._on_event, 100)

    def _on_event(self, event: Any) -> None:
        from rclpy.parameter import parameter_value_to_python

        values = {p.name: parameter_value_to_python(p.value) for p in event.changed_parameters if p.name in SPECS}
        if values:
            stamp_ns = event.stamp.sec * 1_000_000_000 + event.stamp.nanosec
            self._events.append((event.node, ParameterChange(stamp_ns, values)))

    def of(self, node_name: str, after_ns: int = 0) -> tuple[ParameterChange, ...]:
        """The changes node ``node_name`` (fully qualified) made after ``after_ns``, in time order."""
        changes = [change for name, change in self._events if name == node_name and change.log_time_ns > after_ns]
        return tuple(sorted(changes, key=lambda change: change.log_time_ns))


@dataclass
class _Query:
    """One monitor's parameter services, asked list then get; ``values`` once it answered, or ``error``."""

    name: str
    list_client: Any
    get_client: Any
    future: Any = None
    sent_at: float = 0.0
    asked_ns: int = 0
    values: dict | None = None
    error: str | None = None
    pending_names: list[str] = field(default_factory=list)
    checked: bool = False  #: ``values`` validated as a configuration (once: it builds the stages, loads the physics)
    invalid: str | None = None  #: why they are not a valid configuration, once checked

    def configuration_error(self) -> str | None:
        """Why ``values`` (given) are not a valid monitor configuration (None if they are), validated on the first
        call: a split recording asks at every file it closes."""
        if not self.checked:
            try:
                RecordedParameters(self.values).config()
            except ValueError as error:
                self.invalid = str(error)
            self.checked = True
        return self.invalid


class MonitorParameterProbe:
    """Ask every squeal monitor that appears on ``node``'s graph for its parameters (``node`` must be spun).

    Parameters
    ----------
    node : rclpy.node.Node
        The recording's node.
    period : float
        How often the graph is looked at and pending answers are checked [s].
    """

    def __init__(self, node: Any, period: float = 0.1) -> None:
        self.node = node
        self.changes = ParameterChanges(node)
        self._queries: dict[str, _Query] = {}
        self._look()
        self._timer = node.create_timer(period, self._look)

    def _look(self) -> None:
        from rcl_interfaces.srv import GetParameters, ListParameters

        for name in monitor_nodes(self.node):
            if name not in self._queries:
                _LOG.info("asking %s for its parameters", name)
                self._queries[name] = _Query(name, self.node.create_client(ListParameters, f"{name}/list_parameters"),
                                             self.node.create_client(GetParameters, f"{name}/get_parameters"))
        for query in self._queries.values():
            self._advance(query)

    def _advance(self, query: _Query) -> None:
        """Send the next request once the service is there; take an answer; send again an unanswered one
        (:mod:`frictiondamper_ros.ros.services` says why)."""
        from rcl_interfaces.srv import GetParameters, ListParameters

        if query.values is not None or query.error is not None:
            return
        if query.future is not None and query.future.done():
            self._take(query, query.future.result())
            query.future = None
            if query.values is not None:
                _LOG.info("%s gave its %d parameters", query.name, len(query.values))
            if query.values is not None or query.error is not None:
                return
        client = query.get_client if query.pending_names else query.list_client
        if query.future is not None:
            if time.monotonic() - query.sent_at < RESEND_SECONDS:
                return
            client.remove_pending_request(query.future)
        if not client.service_is_ready():
            return
        request = GetParameters.Request(names=query.pending_names) if query.pending_names \
            else ListParameters.Request(depth=ListParameters.Request.DEPTH_RECURSIVE)
        query.asked_ns = self.node.get_clock().now().nanoseconds
        query.future, query.sent_at = client.call_async(request), time.monotonic()

    @staticmethod
    def _take(query: _Query, response: Any) -> None:
        from rclpy.parameter import parameter_value_to_python

        if not query.pending_names:  # the list: ask for the monitor table's names among them
            query.pending_names = [name for name in response.result.names if name in SPECS]
            if not query.pending_names:
                query.error = "it has none of the monitor's parameters"
            return
        if len(response.values) != len(query.pending_names):
            query.error = f"get_parameters answered {len(response.values)} of {len(query.pending_names)} values"
            return
        query.values = {name: parameter_value_to_python(value)
                        for name, value in zip(query.pending_names, response.values, strict=True)}

    def finish(self, writer: Any) -> str:
        """Stop asking; add the one monitor's parameters (start-up values and changes) to ``writer``'s
        ``custom_data``; return, and log, the one line that says what the bag carries."""
        self.node.destroy_timer(self._timer)
        note, recorded = self._outcome()
        if recorded is None:
            _LOG.warning("%s", note)
        else:
            writer.add_custom_data(recorded.custom_data())
            _LOG.info("%s", note)
        return note

    def add_known(self, writer: Any) -> bool:
        """Add the one monitor's parameters as known now (start-up values, changes so far) to ``writer``'s
        ``custom_data``, and go on asking: what a file of a split bag carries when it closes. Returns whether
        there were any (:meth:`finish` says why not)."""
        _, recorded = self._outcome()
        if recorded is not None:
            writer.add_custom_data(recorded.custom_data())
        return recorded is not None

    def _outcome(self) -> tuple[str, RecordedParameters | None]:
        without = "the bag carries no monitor parameters"
        if not self._queries:
            return f"no {NODE_NAME} on the graph: {without}", None
        if len(self._queries) > 1:
            return f"several squeal monitors on the graph ({', '.join(self._queries)}): {without}", None
        ((name, query),) = self._queries.items()
        if query.values is None:
            return f"{name} did not give its parameters ({query.error or 'no answer'}): {without}", None
        invalid = query.configuration_error()
        if invalid is not None:
            return f"{name}'s parameters are not a valid configuration ({invalid}): {without}", None
        recorded = RecordedParameters(query.values, self.changes.of(name, after_ns=query.asked_ns))
        return (f"recorded {name}'s {len(query.values)} parameters and {len(recorded.changes)} change(s) into "
                "the bag's metadata"), recorded
