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

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy, qos_policy_name_from_kind
from std_msgs.msg import Float32MultiArray, Float64, String

from frictiondamper_ros.monitor import PARAMETERS, Level, MonitorConfig, MonitorPipeline, MonitorResult, ParameterSpec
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


class SquealMonitor(Node):
    """Live squeal estimation and ring-damper prediction (see the module docstring for the interface)."""

    def __init__(self, **kwargs) -> None:
        super().__init__(NODE_NAME, **kwargs)
        for spec in PARAMETERS:
            self.declare_parameter(spec.name, spec.default, descriptor(spec))
        # Raises ValueError (node does not start) when a parameter file breaks a rule between parameters.
        self._pipeline = MonitorPipeline(MonitorConfig.from_parameters(self._parameter_values()))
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
        self._subscription = self.create_subscription(Float32MultiArray, VIBRATION_TOPIC, self._on_chunk, qos,
                                                      event_callbacks=events)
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
    def _parameter_values(self, changes: list[Parameter] | None = None) -> dict:
        values = {spec.name: self.get_parameter(spec.name).value for spec in PARAMETERS}
        for parameter in changes or ():
            values[parameter.name] = parameter.value
        return values

    def _validate_parameters(self, changes: list[Parameter]) -> SetParametersResult:
        """Accept a set of changes only if the whole resulting configuration is valid."""
        try:
            MonitorConfig.from_parameters(self._parameter_values(changes))
        except ValueError as error:
            return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _apply_parameters(self, _changes: list[Parameter]) -> None:
        before = self._pipeline.config
        result = self._pipeline.reconfigure(MonitorConfig.from_parameters(self._parameter_values()))
        config = self._pipeline.config
        self._identity = self._identity._replace(hardware_id=config.hardware_id)
        if config.diagnostics_period != before.diagnostics_period:
            self.destroy_timer(self._status_timer)
            self._status_timer = self.create_timer(config.diagnostics_period, self._publish_status)
        self._control_parameters_applied(before)
        self.get_logger().info("parameters applied")
        if result is not None:
            self._publish(result)

    # -- data -------------------------------------------------------------------------------------------------
    def _on_chunk(self, message: Float32MultiArray, info: dict) -> None:
        stamp_ns = info.get("source_timestamp") or info.get("received_timestamp") or self.get_clock().now().nanoseconds
        try:
            data = np.frombuffer(message.data, dtype=np.float32)
            dims = [(d.label, d.size, d.stride) for d in message.layout.dim]
            results = self._pipeline.process_chunk(data, int(stamp_ns), dims, message.layout.data_offset,
                                                   info.get("publication_sequence_number") or None)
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
