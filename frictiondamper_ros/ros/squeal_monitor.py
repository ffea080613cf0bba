"""The ``squeal_monitor`` node: a thin rclpy adapter around :class:`~frictiondamper_ros.monitor.session.MonitorSession`.

The node converts messages to arrays, parameters to a configuration and the session's records to publications; every
stage of the monitor (stream checks to control) is the session's. Its timers and the 1 s parameter hold run on the
node's clock, so with ``use_sim_time`` (``ros2 bag play --clock``) they follow the recording's time.

Subscribes
    ``vibration`` (std_msgs/Float32MultiArray): consecutive samples of one sensor, any chunk length.
Publishes, once per analysed window with squeal (std_msgs/Float64, SI units)
    ``squeal/frequency`` [Hz], ``squeal/amplitude`` [m, base displacement amplitude], ``damper/energy_per_cycle``
    [J], ``damper/power`` [W], ``damper/optimal_normal_force`` [N], ``damper/max_power`` [W], and
    ``damper/regime`` (std_msgs/String).
Publishes, for every window and every rejected chunk
    ``~/windows`` (diagnostic_msgs/DiagnosticArray, stamp = window end): the window's record, OK without squeal,
    WARN with squeal, ERROR on bad input, with every number and its uncertainty; it follows the window's numbers.
Publishes, once per ``diagnostics_period`` (1 s)
    ``/diagnostics`` (diagnostic_msgs/DiagnosticArray): one status named after the node's fully qualified name,
    the worst level of the period and a summary (:mod:`frictiondamper_ros.monitor.status`); ERROR "no data for N s"
    when the sensor fell silent.
Publishes, once per squeal window after the first
    ``squeal/growth_rate`` (std_msgs/Float64) [1/s]: slope of ln amplitude over the last ``growth.windows`` squeal
    windows (:mod:`frictiondamper_ros.monitor.growth`); its σ is in the window record.
Control (off unless ``control.enabled``; :mod:`frictiondamper_ros.monitor.control`)
    Publishes ``damper/normal_force_command`` (std_msgs/Float64) [N] after every analysed window: tracking the
    optimal normal force while squeal is detected, holding, or relaxing to ``control.min_force``; the action is in
    the window record. Subscribes ``damper/applied_normal_force`` (std_msgs/Float64) [N]: once it is published, the
    model uses it instead of ``damper.normal_force`` (and the command starts from it when control is enabled).
Parameters
    See :data:`frictiondamper_ros.monitor.config.PARAMETERS` (``ros2 param describe`` shows units and ranges).
"""

from __future__ import annotations

import logging
import sys

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy, qos_policy_name_from_kind
from std_msgs.msg import Float32MultiArray, Float64, String

from frictiondamper_ros.monitor import PARAMETERS, MonitorConfig, ParameterSpec
from frictiondamper_ros.monitor.config import HOLD_SECONDS, SPECS, resolve_changes
from frictiondamper_ros.monitor.session import LogEvent, MonitorSession, SessionStep
from frictiondamper_ros.monitor.topics import APPLIED_NORMAL_FORCE_TOPIC, NODE_NAME, OUTPUT_TYPES, VIBRATION_TOPIC
from frictiondamper_ros.ros.executable import run_node
from frictiondamper_ros.ros.raw_chunks import decode_raw_chunk

#: Seconds between repeats of the same kind of log message.
LOG_THROTTLE = 5.0
#: The message class of each output type name (monitor.topics.OUTPUT_TYPES).
MESSAGE_TYPES = {"std_msgs/msg/Float64": Float64, "std_msgs/msg/String": String,
                 "diagnostic_msgs/msg/DiagnosticArray": DiagnosticArray}
#: The parameters rclpy declares on every node (Jazzy), with its own rules.
RCLPY_PARAMETERS = frozenset({"use_sim_time", "start_type_description_service"})


def replace_descriptor(original: ParameterDescriptor, *, read_only: bool, ranges: bool) -> ParameterDescriptor:
    """A copy of ``original`` with ``read_only`` and without its ranges unless ``ranges``."""
    copy = ParameterDescriptor(name=original.name, description=original.description, read_only=read_only,
                               dynamic_typing=original.dynamic_typing,
                               additional_constraints=original.additional_constraints)
    if ranges:
        copy.floating_point_range, copy.integer_range = original.floating_point_range, original.integer_range
    return copy


def descriptor(spec: ParameterSpec) -> ParameterDescriptor:
    """The ROS parameter descriptor of one entry of the parameter table (ranges with step 0: continuous).

    Typing is dynamic: an integer for a double (``mass: 2``, ``ros2 param set … damper.mass 3``) reaches the node's
    own check, which takes it as that double or refuses it for its range, not for its type; the node's callbacks
    keep every value of the parameter's own type.
    """
    result = ParameterDescriptor(name=spec.name, description=spec.description, read_only=spec.read_only,
                                 dynamic_typing=True)
    if spec.choices:
        result.additional_constraints = "one of: " + ", ".join(spec.choices)
    if spec.kind is float and spec.minimum is not None:
        result.floating_point_range = [FloatingPointRange(from_value=float(spec.minimum),
                                                          to_value=float(spec.maximum), step=0.0)]
    elif spec.kind is int and spec.minimum is not None:
        result.integer_range = [IntegerRange(from_value=int(spec.minimum), to_value=int(spec.maximum), step=0)]
    return result


class SquealMonitor(Node):
    """Live squeal estimation and ring-damper prediction (see the module docstring for the interface)."""

    def __init__(self, **kwargs) -> None:
        super().__init__(NODE_NAME, **kwargs, automatically_declare_parameters_from_overrides=True)
        # Raises ValueError (the node does not start, exit 2) naming the parameter and the rule.
        config = self._declare_parameters()
        self._session = MonitorSession(config, start_ns=self._now_ns(), node_name=self.get_fully_qualified_name())
        self._held: dict[str, tuple[object, int]] = {}  # refused changes a following one may complete: (value, ns)
        self._refusal: str | None = None
        self._rollback_timer = None
        self.add_pre_set_parameters_callback(self._resolve_parameters)
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)

        # Every topic the session's records may name (a new stage's output: add it to OUTPUT_TYPES).
        self._outputs = {name: self._publisher(MESSAGE_TYPES[type_name], name)
                         for name, type_name in OUTPUT_TYPES.items()}
        # Best effort matches both reliable and best-effort publishers.
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=config.queue_depth,
                         reliability=ReliabilityPolicy.BEST_EFFORT)
        warning = self._incompatible_qos_warning(VIBRATION_TOPIC, "publisher")
        events = SubscriptionEventCallbacks(incompatible_qos=warning, use_default_callbacks=False)
        # Raw: the chunk's CDR bytes, never copied into a message (ros/raw_chunks.py bounds oversized ones).
        self._subscription = self.create_subscription(Float32MultiArray, VIBRATION_TOPIC, self._on_chunk, qos,
                                                      event_callbacks=events, raw=True)
        self._applied_subscription = self.create_subscription(Float64, APPLIED_NORMAL_FORCE_TOPIC,
                                                              self._on_applied_force, 10)
        self._status_timer = self.create_timer(config.diagnostics_period, self._on_status_timer)
        self.get_logger().info(
            f"listening on {self._subscription.topic_name} at {config.sample_rate:g} Hz ({config.measured_quantity})"
        )

    @property
    def session(self) -> MonitorSession:
        """The ROS-free session this node adapts."""
        return self._session

    def _publisher(self, message_type: type, topic: str):
        """A publisher of depth 10 that warns when a subscriber requests QoS it does not offer.

        Only the incompatible-QoS event is registered (not rclpy's default set): each event is one more entity in
        every wait of the executor.
        """
        events = PublisherEventCallbacks(incompatible_qos=self._incompatible_qos_warning(topic, "subscription"),
                                         use_default_callbacks=False)
        return self.create_publisher(message_type, topic, 10, event_callbacks=events)

    def _incompatible_qos_warning(self, topic: str, peer: str):
        def warn(event) -> None:
            self.get_logger().warn(f"a {peer} on {topic} has incompatible QoS: no messages flow between us "
                                   f"(last incompatible policy: {qos_policy_name_from_kind(event.last_policy_kind)})")
        return warn

    def _now_ns(self) -> int:
        return self.get_clock().now().nanoseconds

    # -- parameters -------------------------------------------------------------------------------------------
    def _declare_parameters(self) -> MonitorConfig:
        """Declare the table's parameters with their start-up values (parameter files, ``-p``, overrides), check
        them with the table's rules, then give them their ranges; warn of names the table lacks.

        rclpy declares every start-up value itself (``automatically_declare_parameters_from_overrides``): that is
        the public way to learn the names given, and each of ours is then declared afresh with its descriptor. The
        ranges (and read-only) come after the check, so a value is refused by the table's message, not rclpy's.
        """
        for name in self.list_parameters([], 0).names:
            if name in SPECS:
                self.undeclare_parameter(name)
            elif name not in RCLPY_PARAMETERS and not name.startswith("qos_overrides."):
                self.get_logger().warn(f"unknown parameter {name} at start-up: ignored")
                self.undeclare_parameter(name)
        for spec in PARAMETERS:
            self.declare_parameter(spec.name, spec.default,
                                   replace_descriptor(descriptor(spec), read_only=False, ranges=False))
        values = {}
        for spec in PARAMETERS:
            values[spec.name] = spec.check(self.get_parameter(spec.name).value)  # ValueError: does not start
        config = MonitorConfig.from_parameters(values)
        converted = [Parameter(name, value=value) for name, value in values.items()
                     if type(self.get_parameter(name).value) is not type(value)]
        if converted:  # an integer given for a double parameter is that double
            self.set_parameters(converted)
        for spec in PARAMETERS:
            self.set_descriptor(spec.name, descriptor(spec))
        return config

    def _parameter_values(self, changes: list[Parameter] | None = None) -> dict:
        values = {spec.name: self.get_parameter(spec.name).value for spec in PARAMETERS}
        for parameter in changes or ():
            if parameter.name in SPECS:
                values[parameter.name] = parameter.value
        return values

    def _resolve_parameters(self, changes: list[Parameter]) -> list[Parameter]:
        """rclpy's pre-set callback: decide the request against the held changes (see :func:`resolve_changes`).

        ``ros2 param load`` sends one parameter per request: a value refused only by a rule between parameters is
        held for ``HOLD_SECONDS`` of the node's clock, and applied with the request that makes it consistent. The
        returned list is what rclpy then checks and sets atomically, integers for doubles converted. Parameters not
        in the table (``use_sim_time``, ``qos_overrides.*``) pass through to rclpy's own rules.
        """
        self._refusal = None
        ours = [parameter for parameter in changes if parameter.name in SPECS]
        others = [parameter for parameter in changes if parameter.name not in SPECS]
        if not ours:
            return changes
        try:
            now = self._now_ns()
            held = {name: value for name, (value, since) in self._held.items()
                    if 0 <= now - since <= HOLD_SECONDS * 1e9}
            decision = resolve_changes(self._parameter_values(), held,
                                       {parameter.name: parameter.value for parameter in ours})
            # A held value keeps the time it was first refused; a value of this request starts its hold now.
            self._held = {name: (value, now if name in (p.name for p in ours) else self._held[name][1])
                          for name, value in decision.held.items()}
            if decision.refused is not None:
                self._refusal = decision.refused
                return changes
            completed = sorted(set(decision.apply) - {parameter.name for parameter in ours})
            if completed:
                self.get_logger().info(f"held change(s) of {', '.join(completed)} now consistent: applied")
            return [*(Parameter(name, value=value) for name, value in decision.apply.items()), *others]
        except Exception as error:  # a parameter request must never end the node
            self._refusal = f"cannot check the change: {error!r}"
            return changes

    def _validate_parameters(self, changes: list[Parameter]) -> SetParametersResult:
        """Accept a set of changes only if the whole resulting configuration is valid (and buildable)."""
        if self._refusal is not None:
            reason, self._refusal = self._refusal, None
            return SetParametersResult(successful=False, reason=reason)
        if not any(parameter.name in SPECS for parameter in changes):
            return SetParametersResult(successful=True)  # rclpy's own (use_sim_time): its rules apply
        try:
            for parameter in changes:
                if parameter.name in SPECS:
                    SPECS[parameter.name].check(parameter.value)
            MonitorConfig.from_parameters(self._parameter_values(changes))
        except ValueError as error:
            return SetParametersResult(successful=False, reason=str(error))
        except Exception as error:  # a parameter request must never end the node
            return SetParametersResult(successful=False, reason=f"cannot check the change: {error!r}")
        return SetParametersResult(successful=True)

    def _apply_parameters(self, changes: list[Parameter]) -> None:
        """Apply accepted changes; if that fails, keep the previous configuration and roll the parameters back."""
        if self._rollback_timer is not None or not any(p.name in SPECS for p in changes):
            return  # the rollback's own set, or only rclpy's parameters
        before = self._session.config
        try:
            step = self._session.reconfigure(MonitorConfig.from_parameters(self._parameter_values()),
                                             self._now_ns())
        except Exception as error:
            names = ", ".join(parameter.name for parameter in changes)
            self.get_logger().error(f"could not apply {names}: {error!r}; rolled back to the previous configuration")
            previous = [Parameter(name, value=value) for name, value in before.to_parameters().items()
                        if name in {parameter.name for parameter in changes}]
            # Not from inside rclpy's set: a one-shot timer sets the previous values back.
            self._rollback_timer = self.create_timer(0.0, lambda: self._roll_back(previous))
            return
        if self._session.config.diagnostics_period != before.diagnostics_period:
            self.destroy_timer(self._status_timer)
            self._status_timer = self.create_timer(self._session.config.diagnostics_period, self._on_status_timer)
        self.get_logger().info("parameters applied")
        self._publish(step)

    def _roll_back(self, previous: list[Parameter]) -> None:
        self.destroy_timer(self._rollback_timer)
        try:
            self.set_parameters_atomically(previous)
        finally:
            self._rollback_timer = None

    # -- data -------------------------------------------------------------------------------------------------
    def _on_chunk(self, raw: bytes, info: dict) -> None:
        now_ns = self._now_ns()
        stamp_ns = info.get("source_timestamp") or info.get("received_timestamp") or now_ns
        try:
            data, dims, data_offset = decode_raw_chunk(raw, self._session.config.max_chunk_size)
            # rclpy (Jazzy) has no publisher GID in the message info: the pipeline tells publishers apart by their
            # sequence numbers; a future rclpy's GID is used as it is.
            gid = info.get("publisher_gid")
            step = self._session.process_chunk(data, int(stamp_ns), dims, data_offset,
                                               info.get("publication_sequence_number") or None,
                                               bytes(gid) if gid is not None else None, now_ns=now_ns)
        except Exception as error:  # the node must keep running whatever arrives
            self.get_logger().error(f"chunk dropped: {error!r}", throttle_duration_sec=LOG_THROTTLE)
            return
        self._publish(step)

    def _on_applied_force(self, message: Float64) -> None:
        """The actuator's force: the model's normal force from now on (a non-positive or NaN value is ignored)."""
        try:
            self._session.apply_normal_force(message.data)
        except ValueError as error:
            self.get_logger().warn(f"{APPLIED_NORMAL_FORCE_TOPIC} ignored: {error}",
                                   throttle_duration_sec=LOG_THROTTLE)

    def _on_status_timer(self) -> None:
        """The summary of every period that ended by now on /diagnostics (an ERROR when no data came)."""
        self._publish(self._session.advance(self._now_ns()))

    def _publish(self, step: SessionStep) -> None:
        for record in step.records:
            self._outputs[record.topic].publish(record.payload)  # CDR bytes: rclpy publishes them as they are
        for event in step.events:
            self._log(event)

    def _log(self, event: LogEvent) -> None:
        logger = self.get_logger()
        if event.level >= logging.WARNING and event.repeats:
            logger.warn(event.message, throttle_duration_sec=LOG_THROTTLE)
        elif event.level >= logging.WARNING:
            logger.warn(event.message)
        else:
            logger.info(event.message)


def main(args: list[str] | None = None) -> int:
    """Run the node until SIGINT/SIGTERM; returns 0 on a clean shutdown, 2 on invalid parameters."""
    return run_node(SquealMonitor, NODE_NAME, args)


if __name__ == "__main__":
    sys.exit(main())
