"""The ``wheel_rig`` node: a simulated wheel + ring damper that squeals in real time and answers the force command.

Publishes, one chunk every ``chunk_samples / sample_rate`` seconds of wall-clock time
    ``vibration`` (std_msgs/Float32MultiArray): the accelerometer, ``chunk_samples`` samples [m/s², float32], one
    layout dimension ``samples``; its DDS source timestamp is the publication, right after the chunk's last sample
    is due. Then the chunk's truth (std_msgs/Float64): ``rig/time`` [s] (the chunk's end on the rig's own clock,
    which a late chunk does not stretch), ``damper/applied_normal_force`` [N], ``rig/wheel_amplitude`` [m],
    ``rig/frequency`` [Hz], ``rig/ring_power`` [W] (:mod:`frictiondamper_ros.scenario.rig`).
Subscribes
    ``damper/normal_force_command`` (std_msgs/Float64) [N]: through the actuator (lag, rate and force limits); NaN
    is refused, values outside the actuator's limits are clamped, each with a (throttled) warning.
Publishes, once per ``diagnostics_period``
    ``/diagnostics``: OK, or WARN / ERROR when the simulation fell behind real time by more than
    ``realtime.warn_lag_chunks`` / ``realtime.error_lag_chunks`` chunks (with a log line). Time is never
    stretched: chunk k is due at start + (k + 1) · chunk duration; a late chunk is published late, as soon as it is
    computed, and the lag is reported.
Parameters
    :data:`frictiondamper_ros.scenario.rig.RIG_PARAMETERS` (``config/wheel_rig.yaml``); every change is validated
    as a whole (:meth:`RigConfig.from_parameters`), read-only ones are fixed at start-up.
"""

from __future__ import annotations

import math
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import ParameterType, SetParametersResult
from rclpy.exceptions import InvalidParameterValueException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float32MultiArray, Float64

from frictiondamper_ros.bag import cdr
from frictiondamper_ros.monitor.topics import (
    APPLIED_NORMAL_FORCE_TOPIC,
    DIAGNOSTICS_TOPIC,
    NORMAL_FORCE_COMMAND_TOPIC,
    VIBRATION_TOPIC,
)
from frictiondamper_ros.ros.executable import run_node
from frictiondamper_ros.ros.squeal_monitor import LOG_THROTTLE, descriptor
from frictiondamper_ros.scenario.rig import RIG_NODE_NAME, RIG_PARAMETERS, RigConfig, WheelRig

#: Ground-truth topics (std_msgs/Float64), one message per chunk.
WHEEL_AMPLITUDE_TOPIC = "rig/wheel_amplitude"  # m
FREQUENCY_TOPIC = "rig/frequency"  # Hz
RING_POWER_TOPIC = "rig/ring_power"  # W
RIG_TIME_TOPIC = "rig/time"  # s, first: the chunk's truth is logged after its time
TRUTH_TOPICS = (RIG_TIME_TOPIC, APPLIED_NORMAL_FORCE_TOPIC, WHEEL_AMPLITUDE_TOPIC, FREQUENCY_TOPIC, RING_POWER_TOPIC)


#: The kind of each rig parameter (float or int).
KINDS = {spec.name: spec.kind for spec in RIG_PARAMETERS}


def _doubles_from_integers(changes: list[Parameter]) -> list[Parameter]:
    """rclpy's pre-set callback: an integer for a double parameter (``ros2 param set /wheel_rig ring.mass 2``) is
    that double, before rclpy checks the type."""
    return [Parameter(p.name, value=float(p.value)) if KINDS.get(p.name) is float
            and p.type_ == Parameter.Type.INTEGER else p for p in changes]


class WheelRigNode(Node):
    """Real-time coupled wheel + ring (see the module docstring)."""

    def __init__(self, **kwargs) -> None:
        super().__init__(RIG_NODE_NAME, **kwargs)
        self._declare_parameters()
        self._rig = WheelRig(RigConfig.from_parameters(self._parameter_values()))  # ValueError: does not start
        self._clamping = False  # the last command was refused or clamped
        self.add_pre_set_parameters_callback(_doubles_from_integers)
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        reliable = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=50, reliability=ReliabilityPolicy.RELIABLE)
        self._vibration = self.create_publisher(Float32MultiArray, VIBRATION_TOPIC, reliable)
        self._truth = {name: self.create_publisher(Float64, name, 50) for name in TRUTH_TOPICS}
        self._diagnostics = self.create_publisher(DiagnosticArray, DIAGNOSTICS_TOPIC, 10)
        self.create_subscription(Float64, NORMAL_FORCE_COMMAND_TOPIC, self._on_command, 10)
        self._status_name = f"{self.get_fully_qualified_name().lstrip('/')}: real time"
        self._start_ns = time.monotonic_ns()
        self._worst_lag = self._max_lag = 0
        self._commands = self._refused = 0
        self._chunk_timer = self.create_timer(0.5 * self._rig.config.chunk_duration, self._produce)
        self._status_timer = self.create_timer(float(self._rig.config["diagnostics_period"]), self._publish_status)
        c = self._rig.config
        self.get_logger().info(f"wheel {c.system.wheel.natural_frequency:g} Hz, {c.sample_rate:g} Hz in chunks "
                               f"of {c.chunk_samples}, normal force {self._rig.actuator.force:g} N")

    # -- parameters -------------------------------------------------------------------------------------------
    def _declare_parameters(self) -> None:
        """Declare the table's parameters. An integer for a double (``ring.mass: 2`` in a parameter file) is that
        double, as the monitor takes it: a double is declared with dynamic typing, so that rclpy takes the
        override whatever its type, an integer is set as that double, then the parameter gets its own descriptor
        (``set_descriptor``: type, range, read-only), which refuses any other type (exit status 2)."""
        for spec in RIG_PARAMETERS:
            final = descriptor(spec)
            if spec.kind is not float:
                self.declare_parameter(spec.name, spec.default, final)
                continue
            final.type = ParameterType.PARAMETER_DOUBLE
            loose = descriptor(spec)
            loose.dynamic_typing, loose.read_only, loose.floating_point_range = True, False, []
            value = self.declare_parameter(spec.name, spec.default, loose).value
            if isinstance(value, int) and not isinstance(value, bool):  # no callback is registered yet
                (result,) = self.set_parameters([Parameter(spec.name, value=float(value))])
                if not result.successful:
                    raise InvalidParameterValueException(spec.name, value, result.reason)
            self.set_descriptor(spec.name, final)  # a value of another type fails here: exit status 2

    def _parameter_values(self, changes: list[Parameter] | None = None) -> dict:
        values = {spec.name: self.get_parameter(spec.name).value for spec in RIG_PARAMETERS}
        for parameter in changes or ():
            values[parameter.name] = parameter.value
        return values

    def _validate_parameters(self, changes: list[Parameter]) -> SetParametersResult:
        try:
            RigConfig.from_parameters(self._parameter_values(changes))
        except ValueError as error:
            return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _apply_parameters(self, _changes: list[Parameter]) -> None:
        before = self._rig.config
        self._rig.reconfigure(RigConfig.from_parameters(self._parameter_values()))
        if self._rig.config["diagnostics_period"] != before["diagnostics_period"]:
            self.destroy_timer(self._status_timer)
            self._status_timer = self.create_timer(float(self._rig.config["diagnostics_period"]),
                                                   self._publish_status)
        self.get_logger().info("parameters applied")

    # -- command ----------------------------------------------------------------------------------------------
    def _on_command(self, message: Float64) -> None:
        """Through the actuator. The first refused or clamped command after one it took is always logged; the
        repeats of a run of them (a controller pushing at the limit) at most once per ``LOG_THROTTLE``."""
        self._commands += 1
        warning = self._rig.actuator.set_command(message.data)
        first, self._clamping = warning is not None and not self._clamping, warning is not None
        if warning is None:
            return
        self._refused += 1
        if first:
            self.get_logger().warn(warning)
        else:
            self.get_logger().warn(warning, throttle_duration_sec=LOG_THROTTLE)

    # -- real time --------------------------------------------------------------------------------------------
    def _produce(self) -> None:
        """Publish every chunk whose last sample is due by now (more than one only when behind)."""
        duration_ns = self._rig.config.chunk_duration * 1e9
        due = math.floor((time.monotonic_ns() - self._start_ns) / duration_ns)
        lag = due - self._rig.chunks_produced
        self._max_lag = max(self._max_lag, lag)
        if lag > int(self._rig.config["realtime.warn_lag_chunks"]):
            self.get_logger().warn(f"behind real time by {lag} chunks ({lag * duration_ns / 1e6:.0f} ms): the "
                                   "simulation cannot keep up; chunks are late, time is not stretched",
                                   throttle_duration_sec=LOG_THROTTLE)
        while self._rig.chunks_produced < due:
            chunk = self._rig.next_chunk()
            self._vibration.publish(cdr.float32_multi_array(chunk.acceleration, "samples"))
            for name, value in zip(TRUTH_TOPICS, (chunk.end_time, chunk.applied_force, chunk.wheel_amplitude,
                                                  chunk.frequency, chunk.ring_power), strict=True):
                self._truth[name].publish(cdr.float64(value))

    def _publish_status(self) -> None:
        c = self._rig.config
        lag, self._max_lag = self._max_lag, 0
        self._worst_lag = max(self._worst_lag, lag)
        level = 2 if lag > int(c["realtime.error_lag_chunks"]) else 1 if lag > int(c["realtime.warn_lag_chunks"]) \
            else 0
        message = "real time" if level == 0 else f"behind real time by up to {lag} chunks in the period"
        values = [("max_lag [chunks]", str(lag)), ("max_lag [s]", f"{lag * c.chunk_duration:.3f}"),
                  ("worst_lag_since_start [chunks]", str(self._worst_lag)),
                  ("chunks_published", str(self._rig.chunks_produced)),
                  ("applied_normal_force [N]", f"{self._rig.actuator.force:.6g}"),
                  ("commanded_normal_force [N]", f"{self._rig.actuator.command:.6g}"),
                  ("commands_received", str(self._commands)), ("commands_clamped_or_refused", str(self._refused))]
        status = cdr.DiagnosticStatusFields(level, self._status_name, message, "", values)
        self._diagnostics.publish(cdr.diagnostic_array(self.get_clock().now().nanoseconds, [status]))


def main(args: list[str] | None = None) -> int:
    """Run the rig until SIGINT/SIGTERM; 0 on a clean shutdown, 2 on invalid parameters."""
    return run_node(WheelRigNode, RIG_NODE_NAME, args)


if __name__ == "__main__":
    sys.exit(main())
