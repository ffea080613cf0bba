"""The ``squeal_monitor`` node: a thin rclpy adapter around :class:`~frictiondamper_ros.monitor.MonitorPipeline`.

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

import sys
import time
from collections.abc import Sequence
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy, qos_policy_name_from_kind
from std_msgs.msg import Float32MultiArray, Float64, String

from frictiondamper_ros.monitor import (
    PARAMETERS,
    Level,
    MonitorConfig,
    MonitorPipeline,
    MonitorResult,
    ParameterSpec,
    load_parameter_file,
)
from frictiondamper_ros.monitor.config import HOLD_SECONDS, SPECS, resolve_changes
from frictiondamper_ros.monitor.control import ControlDecision, ForceController
from frictiondamper_ros.monitor.growth import GrowthTracker
from frictiondamper_ros.monitor.outputs import NUMERIC_TOPICS, output_payloads, period_status_payload, status_identity
from frictiondamper_ros.monitor.status import PeriodicStatus
from frictiondamper_ros.monitor.topics import (
    APPLIED_NORMAL_FORCE_TOPIC,
    DIAGNOSTICS_TOPIC,
    GROWTH_RATE_TOPIC,
    NODE_NAME,
    NORMAL_FORCE_COMMAND_TOPIC,
    REGIME_TOPIC,
    VIBRATION_TOPIC,
    WINDOWS_TOPIC,
)
from frictiondamper_ros.ros.executable import run_node
from frictiondamper_ros.ros.raw_chunks import decode_raw_chunk

#: Seconds between repeats of the same kind of log message.
LOG_THROTTLE = 5.0


def descriptor(spec: ParameterSpec) -> ParameterDescriptor:
    """The ROS parameter descriptor of one entry of the parameter table (ranges with step 0: continuous)."""
    result = ParameterDescriptor(name=spec.name, description=spec.description, read_only=spec.read_only)
    if spec.choices:
        result.additional_constraints = "one of: " + ", ".join(spec.choices)
    if spec.kind is float and spec.minimum is not None:
        result.floating_point_range = [FloatingPointRange(from_value=float(spec.minimum),
                                                          to_value=float(spec.maximum), step=0.0)]
    elif spec.kind is int and spec.minimum is not None:
        result.integer_range = [IntegerRange(from_value=int(spec.minimum), to_value=int(spec.maximum), step=0)]
    return result


def parameter_files(arguments: Sequence[str]) -> list[Path]:
    """The ``--params-file`` arguments of a command line, in order (a later file overrides an earlier one)."""
    return [Path(arguments[index + 1]) for index, argument in enumerate(arguments[:-1])
            if argument == "--params-file"]


def _source_of(name: str, files: Sequence[Path], node_name: str = NODE_NAME) -> str:
    """Where a start-up value of parameter ``name`` came from: the last parameter file that sets it."""
    for file in reversed(files):
        try:
            if name in load_parameter_file(file, node_name):
                return f"in {file}"
        except ValueError:
            continue
    return "on the command line"


class SquealMonitor(Node):
    """Live squeal estimation and ring-damper prediction (see the module docstring for the interface)."""

    def __init__(self, **kwargs) -> None:
        super().__init__(NODE_NAME, **kwargs)
        # Raises ValueError (the node does not start, exit 2) naming the parameter, its file and the rule.
        self._check_start_up_values(parameter_files(kwargs.get("cli_args") or sys.argv))
        for spec in PARAMETERS:
            self.declare_parameter(spec.name, spec.default, descriptor(spec))
        self._pipeline = MonitorPipeline(MonitorConfig.from_parameters(self._parameter_values()))
        self._held: dict[str, tuple[object, float]] = {}  # refused changes that a following one may complete
        self._refusal: str | None = None
        self._rollback_timer = None
        self.add_pre_set_parameters_callback(self._resolve_parameters)
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)

        self._outputs = {name: self._publisher(Float64, name) for name in NUMERIC_TOPICS}
        self._outputs[REGIME_TOPIC] = self._publisher(String, REGIME_TOPIC)
        self._outputs[WINDOWS_TOPIC] = self._publisher(DiagnosticArray, WINDOWS_TOPIC)
        self._outputs[DIAGNOSTICS_TOPIC] = self._publisher(DiagnosticArray, DIAGNOSTICS_TOPIC)
        # Best effort matches both reliable and best-effort publishers.
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=self._pipeline.config.queue_depth,
                         reliability=ReliabilityPolicy.BEST_EFFORT)
        warning = self._incompatible_qos_warning(VIBRATION_TOPIC, "publisher")
        events = SubscriptionEventCallbacks(incompatible_qos=warning, use_default_callbacks=False)
        # Raw: the chunk's CDR bytes, never copied into a message (ros/raw_chunks.py bounds oversized ones).
        self._subscription = self.create_subscription(Float32MultiArray, VIBRATION_TOPIC, self._on_chunk, qos,
                                                      event_callbacks=events, raw=True)
        self._set_up_control()
        self._identity = status_identity(self.get_fully_qualified_name(), self._pipeline.config.hardware_id)
        self._status = PeriodicStatus(self._now_ns())
        self._status_timer = self.create_timer(self._pipeline.config.diagnostics_period, self._publish_status)
        self.get_logger().info(
            f"listening on {self._subscription.topic_name} at {self._pipeline.config.sample_rate:g} Hz "
            f"({self._pipeline.config.measured_quantity})"
        )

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
    def _check_start_up_values(self, files: Sequence[Path]) -> None:
        """Check the parameter files' and command line's values before they are declared; warn of unknown names.

        An integer for a double parameter is taken as that double (``mass: 2`` is 2.0 kg), as users expect; rclpy
        would refuse it for its type.
        """
        def source(name: str) -> str:
            return _source_of(name, files, self.get_name())

        # rclpy's own parameters (use_sim_time, qos_overrides.*) are not unknown.
        unknown = [name for name in sorted(set(self._parameter_overrides) - set(SPECS))
                   if not self.has_parameter(name) and not name.startswith("qos_overrides.")]
        for name in unknown:
            self.get_logger().warn(f"unknown parameter {name} {source(name)}: ignored")
        for name, override in list(self._parameter_overrides.items()):
            spec = SPECS.get(name)
            if spec is None:
                continue
            try:
                value = spec.check(override.value)
            except ValueError as error:
                raise ValueError(f"{error} ({source(name)})") from None
            self._parameter_overrides[name] = Parameter(name, value=value)
        try:
            MonitorConfig.from_parameters({**{spec.name: spec.default for spec in PARAMETERS},
                                           **{name: self._parameter_overrides[name].value
                                              for name in self._parameter_overrides if name in SPECS}})
        except ValueError as error:
            sources = sorted({source(name) for name in self._parameter_overrides if name in SPECS})
            raise ValueError(f"{error} ({', '.join(sources) or 'defaults'})") from None

    def _parameter_values(self, changes: list[Parameter] | None = None) -> dict:
        values = {spec.name: self.get_parameter(spec.name).value for spec in PARAMETERS}
        for parameter in changes or ():
            values[parameter.name] = parameter.value
        return values

    def _resolve_parameters(self, changes: list[Parameter]) -> list[Parameter]:
        """rclpy's pre-set callback: decide the request against the held changes (see :func:`resolve_changes`).

        ``ros2 param load`` sends one parameter per request: a value refused only by a rule between parameters is
        held for ``HOLD_SECONDS``, and applied with the request that makes it consistent. The returned list is what
        rclpy then checks and sets atomically, integers for doubles converted.
        """
        self._refusal = None
        try:
            now = time.monotonic()
            held = {name: value for name, (value, since) in self._held.items() if now - since <= HOLD_SECONDS}
            decision = resolve_changes(self._parameter_values(), held,
                                       {parameter.name: parameter.value for parameter in changes})
            # A held value keeps the time it was first refused; a value of this request starts its hold now.
            self._held = {name: (value, now if name in (p.name for p in changes) else self._held[name][1])
                          for name, value in decision.held.items()}
            if decision.refused is not None:
                self._refusal = decision.refused
                return changes
            completed = sorted(set(decision.apply) - {parameter.name for parameter in changes})
            if completed:
                self.get_logger().info(f"held change(s) of {', '.join(completed)} now consistent: applied")
            return [Parameter(name, value=value) for name, value in decision.apply.items()]
        except Exception as error:  # a parameter request must never end the node
            self._refusal = f"cannot check the change: {error!r}"
            return changes

    def _validate_parameters(self, changes: list[Parameter]) -> SetParametersResult:
        """Accept a set of changes only if the whole resulting configuration is valid (and buildable)."""
        if self._refusal is not None:
            reason, self._refusal = self._refusal, None
            return SetParametersResult(successful=False, reason=reason)
        try:
            MonitorConfig.from_parameters(self._parameter_values(changes))
        except ValueError as error:
            return SetParametersResult(successful=False, reason=str(error))
        except Exception as error:  # a parameter request must never end the node
            return SetParametersResult(successful=False, reason=f"cannot check the change: {error!r}")
        return SetParametersResult(successful=True)

    def _apply_parameters(self, changes: list[Parameter]) -> None:
        """Apply accepted changes; if that fails, keep the previous configuration and roll the parameters back."""
        if self._rollback_timer is not None:  # the rollback's own set
            return
        before = self._pipeline.config
        try:
            result = self._pipeline.reconfigure(MonitorConfig.from_parameters(self._parameter_values()))
        except Exception as error:
            names = ", ".join(parameter.name for parameter in changes)
            self.get_logger().error(f"could not apply {names}: {error!r}; rolled back to the previous configuration")
            previous = [Parameter(name, value=value) for name, value in before.to_parameters().items()
                        if name in {parameter.name for parameter in changes}]
            # Not from inside rclpy's set: a one-shot timer sets the previous values back.
            self._rollback_timer = self.create_timer(0.0, lambda: self._roll_back(previous))
            return
        config = self._pipeline.config
        self._identity = self._identity._replace(hardware_id=config.hardware_id)
        if config.diagnostics_period != before.diagnostics_period:
            self.destroy_timer(self._status_timer)
            self._status_timer = self.create_timer(config.diagnostics_period, self._publish_status)
        self._control_parameters_applied(before)
        self.get_logger().info("parameters applied")
        if result is not None:
            self._publish(result)

    def _roll_back(self, previous: list[Parameter]) -> None:
        self.destroy_timer(self._rollback_timer)
        try:
            self.set_parameters_atomically(previous)
        finally:
            self._rollback_timer = None

    # -- data -------------------------------------------------------------------------------------------------
    def _on_chunk(self, raw: bytes, info: dict) -> None:
        stamp_ns = info.get("source_timestamp") or info.get("received_timestamp") or self.get_clock().now().nanoseconds
        try:
            data, dims, data_offset = decode_raw_chunk(raw, self._pipeline.config.max_chunk_size)
            # rclpy (Jazzy) has no publisher GID in the message info: the pipeline tells publishers apart by their
            # sequence numbers; a future rclpy's GID is used as it is.
            gid = info.get("publisher_gid")
            results = self._pipeline.process_chunk(data, int(stamp_ns), dims, data_offset,
                                                   info.get("publication_sequence_number") or None,
                                                   bytes(gid) if gid is not None else None)
        except Exception as error:  # the node must keep running whatever arrives
            self.get_logger().error(f"chunk dropped: {error!r}", throttle_duration_sec=LOG_THROTTLE)
            return
        self._status.note_data(self._now_ns())
        for result in results:
            self._publish(result)

    def _publish(self, result: MonitorResult) -> None:
        growth = self._growth.observe(result)
        decision = self._control_decision(result)
        for topic, payload in output_payloads(result, self._identity, growth=growth, control=decision):
            self._outputs[topic].publish(payload)  # CDR bytes: rclpy publishes them as they are
        self._status.add(result, self._now_ns())
        if result.level == Level.ERROR:
            self.get_logger().warn(result.message, throttle_duration_sec=LOG_THROTTLE)

    # -- growth rate and normal-force control ---------------------------------------------------------------
    def _set_up_control(self) -> None:
        config = self._pipeline.config
        self._growth = GrowthTracker(config.growth_windows)
        self._controller = ForceController(config.control)
        self._applied_force: float | None = None
        self._outputs[GROWTH_RATE_TOPIC] = self._publisher(Float64, GROWTH_RATE_TOPIC)
        self._outputs[NORMAL_FORCE_COMMAND_TOPIC] = self._publisher(Float64, NORMAL_FORCE_COMMAND_TOPIC)
        self._applied_subscription = self.create_subscription(Float64, APPLIED_NORMAL_FORCE_TOPIC,
                                                              self._on_applied_force, 10)

    def _on_applied_force(self, message: Float64) -> None:
        """The actuator's force: the model's normal force from now on (a non-positive or NaN value is ignored)."""
        try:
            self._pipeline.use_normal_force(message.data)
        except ValueError as error:
            self.get_logger().warn(f"{APPLIED_NORMAL_FORCE_TOPIC} ignored: {error}",
                                   throttle_duration_sec=LOG_THROTTLE)
            return
        self._applied_force = float(message.data)

    def _control_parameters_applied(self, before) -> None:
        config = self._pipeline.config
        if self._applied_force is not None:
            self._pipeline.use_normal_force(self._applied_force)  # a parameter change must not undo the measurement
        if config.growth_windows != before.growth_windows:
            self._growth = GrowthTracker(config.growth_windows)
        self._controller.reconfigure(config.control)
        if config.control.enabled and not before.control.enabled:
            self._controller.reset()  # starts from the applied force at the next window
            self.get_logger().info(f"normal-force control enabled ({config.control.min_force:g} … "
                                   f"{config.control.max_force:g} N, {config.control.max_rate:g} N/s)")

    def _control_decision(self, result: MonitorResult) -> ControlDecision | None:
        """The command after an analysed window when control is enabled (never for a rejected chunk or a
        re-evaluation); tracking only on a window whose numbers are published."""
        if not self._pipeline.config.control.enabled or result.kind != "window":
            return None
        optimum = result.prediction.optimal_normal_force if result.publishable else None
        regime = result.prediction.regime if result.publishable else None
        return self._controller.update(result.stamp_ns, optimum, regime, self._pipeline.config.normal_force)

    def _publish_status(self) -> None:
        """The timer's summary of the period on /diagnostics (an ERROR when no data came)."""
        status = self._status.close_period(self._now_ns())
        self._outputs[DIAGNOSTICS_TOPIC].publish(period_status_payload(status, self._identity))


def main(args: list[str] | None = None) -> int:
    """Run the node until SIGINT/SIGTERM; returns 0 on a clean shutdown, 2 on invalid parameters."""
    return run_node(SquealMonitor, NODE_NAME, args)


if __name__ == "__main__":
    sys.exit(main())
