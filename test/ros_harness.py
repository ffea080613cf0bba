"""Helpers for tests that talk to the squeal_monitor node over loopback DDS (conftest sets the environment)."""

from __future__ import annotations

import contextlib
import math
import threading
import time
from collections import defaultdict
from collections.abc import Callable

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterValue
from rcl_interfaces.srv import SetParameters, SetParametersAtomically
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float32MultiArray, Float64, String

from frictiondamper_ros.monitor.outputs import NUMERIC_TOPICS
from frictiondamper_ros.monitor.topics import REGIME_TOPIC
from frictiondamper_ros.ros import services
from frictiondamper_ros.ros.squeal_monitor import SquealMonitor

OUTPUT_TOPICS = (*NUMERIC_TOPICS, REGIME_TOPIC)
#: The monitor's per-window records (``~/windows`` of a monitor named squeal_monitor in the root namespace).
WINDOWS = "/squeal_monitor/windows"


def tone_chunks(frequency: float, amplitude: float, sample_rate: float, n_chunks: int, chunk: int = 1024,
                noise_std: float = 0.0, seed: int = 0) -> list[np.ndarray]:
    """Consecutive float32 chunks of amplitude·sin(2π f t) plus white noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(n_chunks * chunk) / sample_rate
    signal = amplitude * np.sin(2 * np.pi * frequency * t + 0.3) + noise_std * rng.standard_normal(t.size)
    return list(signal.astype(np.float32).reshape(n_chunks, chunk))


class Probe(Node):
    """Publishes chunks on ``vibration`` and records everything the monitor publishes."""

    def __init__(self, context: Context, *, reliable: bool = True, namespace: str | None = None) -> None:
        super().__init__("probe", context=context, namespace=namespace)
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE if reliable
                         else ReliabilityPolicy.BEST_EFFORT)
        self.vibration = self.create_publisher(Float32MultiArray, "vibration", qos)
        self.received: dict[str, list] = defaultdict(list)
        self._arrival: dict[str, list[float]] = defaultdict(list)  # time.monotonic() of each received message
        self._last_publish = -math.inf  # time.monotonic() of the latest
        self._lock = threading.Lock()
        for name in OUTPUT_TOPICS:
            kind = String if name == "damper/regime" else Float64
            self.create_subscription(kind, name, self._recorder(name), 1000)
        for name in (WINDOWS, "/diagnostics"):
            self.create_subscription(DiagnosticArray, name, self._recorder(name), 1000)

    def _recorder(self, name: str) -> Callable:
        def record(message) -> None:
            with self._lock:
                self.received[name].append(message)
                self._arrival[name].append(time.monotonic())
        return record

    def publish(self, samples: np.ndarray, layout=None) -> None:
        message = Float32MultiArray()
        message.data = np.asarray(samples, dtype=np.float32).tobytes()
        if layout is not None:
            message.layout = layout
        self.vibration.publish(message)
        self._last_publish = time.monotonic()

    def warm_up(self, sample_rate: float = 51200.0, timeout: float = 20.0) -> bool:
        """Publish quiet chunks until the monitor answers with a window record, so discovery is complete both ways.

        Returns once an answer came, the monitor said in its periodic ``/diagnostics`` status that a whole period
        passed without data (so it has processed every chunk it got: no late record of the warm-up comes after
        the clear), and a second passed since the last chunk (a gap: the monitor restarts its stream if its
        gap_tolerance is below a second), with the records cleared.
        """
        rng = np.random.default_rng(99)
        deadline = time.monotonic() + timeout
        while self.count(WINDOWS) == 0 and time.monotonic() < deadline:
            for _ in range(4):
                self.publish(rng.normal(0.0, 1.0, 1024))
            wait_for(lambda: self.count(WINDOWS) > 0, timeout=0.3)
        answered = self.count(WINDOWS) > 0
        if answered:
            wait_for(lambda: self.drained(), timeout=timeout)
        wait_for(lambda: time.monotonic() - self._last_publish > 1.0, timeout=2.0)  # the gap, on the stream's clock
        self.clear()
        return answered

    def drained(self) -> bool:
        """A /diagnostics status published after the last chunk says that its period had no data."""
        with self._lock:
            arrays = [array for array, received in zip(self.received["/diagnostics"],
                                                       self._arrival["/diagnostics"], strict=True)
                      if received > self._last_publish]
        return any(status.message.startswith("no data") for array in arrays for status in array.status)

    def count(self, name: str) -> int:
        with self._lock:
            return len(self.received[name])

    def values(self, name: str) -> list:
        with self._lock:
            return list(self.received[name])

    def clear(self) -> None:
        with self._lock:
            self.received.clear()
            self._arrival.clear()

    def diagnostics(self, topic: str = WINDOWS) -> list:
        """(level, message, {key: value}) of every status received on ``topic`` (default: the window records)."""
        return [(status.level[0] if isinstance(status.level, bytes) else int(status.level), status.message,
                 {kv.key: kv.value for kv in status.values})
                for array in self.values(topic) for status in array.status]

    def statuses(self) -> list:
        """(name, hardware_id, level, message, {key: value}) of every periodic /diagnostics status received."""
        return [(status.name, status.hardware_id, status.level[0] if isinstance(status.level, bytes)
                 else int(status.level), status.message, {kv.key: kv.value for kv in status.values})
                for array in self.values("/diagnostics") for status in array.status]


class Spinner:
    """Spins nodes of one context in a background thread."""

    def __init__(self, context: Context, *nodes: Node) -> None:
        self.executor = SingleThreadedExecutor(context=context)
        for node in nodes:
            self.executor.add_node(node)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._running = True
        self._thread.start()

    def _spin(self) -> None:
        while self._running and rclpy.ok(context=self.executor.context):
            try:
                self.executor.spin_once(timeout_sec=0.05)
            except Exception:  # context shut down under us
                break

    def stop(self) -> None:
        self._running = False
        self._thread.join(timeout=5)
        self.executor.shutdown()


def wait_for(condition: Callable[[], bool], timeout: float = 10.0, interval: float = 0.02) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(interval)
    return condition()


def spin_until(executor, condition: Callable[[], bool], timeout: float = 30.0) -> bool:
    """Spin ``executor`` in this thread until ``condition()`` holds (True) or ``timeout`` s passed (False)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
        if condition():
            return True
    return False


# -- the monitor in a context of its own, for test_ros_squeal_monitor*.py (conftest's ``ros`` fixture) ---------------
SAMPLE_RATE = 51200.0
FREQUENCY = 3150.0  # Hz, between FFT bins of a 4096 window
ACCELERATION = 400.0  # m/s², a loud squeal
# The tests publish faster than real time: the timing checks (gaps, observed sample rate) are exercised by the
# ROS-free pipeline tests with exact times, and by test_ros_squeal_monitor's test_gap_is_reported.
RELAXED = [Parameter("sample_rate_tolerance", value=0.0), Parameter("gap_tolerance", value=10.0)]


@contextlib.contextmanager
def spinning_probe():
    """A probe in a fresh context, spinning in the background; yields it, then destroys it and the context."""
    context = rclpy.Context()
    rclpy.init(context=context)
    probe = Probe(context)
    spinner = Spinner(context, probe)
    try:
        yield probe
    finally:
        spinner.stop()
        probe.destroy_node()
        context.try_shutdown()


@contextlib.contextmanager
def running_monitor():
    """A fresh context; yields ``start(overrides, reliable, namespace)``, which starts the monitor and a probe
    spinning in the background and returns them once each has discovered the other. Both are destroyed after."""
    context = rclpy.Context()
    rclpy.init(context=context)
    nodes = {}

    def start(overrides=RELAXED, reliable=True, namespace=None):
        monitor = SquealMonitor(context=context, parameter_overrides=overrides, namespace=namespace)
        probe = Probe(context, reliable=reliable, namespace=namespace)
        nodes["spinner"] = Spinner(context, monitor, probe)
        nodes["monitor"], nodes["probe"] = monitor, probe
        # Both directions of discovery: the probe sees the subscription and the monitor sees the publisher.
        assert wait_for(lambda: probe.vibration.get_subscription_count() > 0)
        assert wait_for(lambda: monitor._subscription.get_publisher_count() > 0)
        return monitor, probe

    try:
        yield start
    finally:
        if "spinner" in nodes:
            nodes["spinner"].stop()
            nodes["monitor"].destroy_node()
            nodes["probe"].destroy_node()
        context.try_shutdown()


def publish_all(probe, chunks, pause=0.002):
    for chunk in chunks:
        probe.publish(chunk)
        time.sleep(pause)  # let a best-effort subscription keep up on a loaded machine


def call_service(probe, service_type, name, request):
    """The monitor's ``name`` service (what ``ros2 param`` calls), called from the probe."""
    client = probe.create_client(service_type, f"/squeal_monitor/{name}")
    try:
        return services.call(client, request, timeout=30)
    finally:
        probe.destroy_client(client)


def parameter_value(value) -> ParameterValue:
    return Parameter("x", value=value).to_parameter_msg().value


def set_parameters(probe, atomically=False, **values):
    """Set the monitor's parameters (``band__min_frequency`` for ``band.min_frequency``); the services' results."""
    parameters = [ParameterMsg(name=name.replace("__", "."), value=parameter_value(v)) for name, v in values.items()]
    if atomically:
        return [call_service(probe, SetParametersAtomically, "set_parameters_atomically",
                             SetParametersAtomically.Request(parameters=parameters)).result]
    return call_service(probe, SetParameters, "set_parameters", SetParameters.Request(parameters=parameters)).results
