"""The closed loop over loopback DDS: ``wheel_rig`` and ``squeal_monitor`` as processes, everything recorded.

:func:`run_closed_loop` starts both nodes with the parameters of a closed-loop scenario
(:func:`~frictiondamper_ros.scenario.closed_loop.load_closed_loop_scenario`), records every topic they publish,
waits for ``establish`` seconds of squeal windows at the rig's fixed force, sets ``control.enabled`` on the monitor
(its parameter service, as ``ros2 param set`` does), records ``after`` seconds more of the rig's own time (its
``rig/time``: a rig behind real time on a loaded machine is waited for, not cut short) and stops both with SIGINT.
The monitor starts first, and the rig once the monitor subscribes, so that the monitor receives every chunk the
rig publishes. The bag's metadata carries the monitor's start-up parameters and its changes (from its
``/parameter_events``), so that ``frictiondamper analyse`` replays the run to the commands the monitor sent.
The demo, the closed-loop test and the bundled ``bags/closed_loop`` go through it.
"""

from __future__ import annotations

import contextlib
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import yaml

from frictiondamper_ros.monitor.recorded_parameters import RecordedParameters
from frictiondamper_ros.monitor.topics import (
    APPLIED_NORMAL_FORCE_TOPIC,
    NODE_NAME,
    OUTPUT_TYPES,
    SQUEAL_AMPLITUDE_TOPIC,
    VIBRATION_TOPIC,
    qualified,
)
from frictiondamper_ros.ros.environment import ensure_loopback_domain
from frictiondamper_ros.ros.live_replay import NodeStartError, stop_node_process
from frictiondamper_ros.ros.monitor_parameters import ParameterChanges
from frictiondamper_ros.scenario.closed_loop import ClosedLoopScenario

#: The rig's ground truth topics (see :mod:`frictiondamper_ros.ros.wheel_rig`).
RIG_TIME_TOPIC = "rig/time"
RIG_TOPICS = (RIG_TIME_TOPIC, APPLIED_NORMAL_FORCE_TOPIC, "rig/wheel_amplitude", "rig/frequency", "rig/ring_power")
#: Wall-clock seconds allowed per second of the rig's time after enabling, and on top: a rig at a tenth of real
#: time still finishes; one that stopped does not hang the run.
RIG_TIME_ALLOWANCE = (10.0, 30.0)


@dataclass(frozen=True)
class ClosedLoopRun:
    """Outcome of :func:`run_closed_loop`: the bag, when control was enabled (wall clock, ns), exit statuses."""

    output: Path
    enabled_ns: int
    returncodes: tuple[int, int]
    messages: dict[str, int]


def _parameter_file(directory: Path, name: str, values: dict) -> Path:
    path = directory / f"{name}.yaml"
    path.write_text(yaml.safe_dump({"/**": {"ros__parameters": values}}))
    return path


def _recorded_topics(record_vibration: bool) -> list[str]:
    """Every topic the monitor and the rig publish, the rig's vibration samples too if ``record_vibration``."""
    topics = [qualified(name) for name in (*OUTPUT_TYPES, *RIG_TOPICS)]
    if record_vibration:
        topics.append(qualified(VIBRATION_TOPIC))
    return topics


def _start_node(module: str, parameter_file: Path, started: list[subprocess.Popen]) -> None:
    """A node of this package as a process, appended to ``started`` as soon as it runs (so that the caller can stop
    the first one if the second fails to start)."""
    started.append(subprocess.Popen([sys.executable, "-m", f"frictiondamper_ros.ros.{module}", "--ros-args",
                                     "--params-file", str(parameter_file)], stdin=subprocess.DEVNULL))


def _wait_for_monitor(processes: list[subprocess.Popen], node, start_timeout: float) -> None:
    """Until the monitor's subscriptions are on the graph, so that the rig, started next, has the monitor as a
    subscriber of its first chunk (the recorder subscribes once the rig's publishers appear)."""
    inputs = (qualified(VIBRATION_TOPIC), qualified(APPLIED_NORMAL_FORCE_TOPIC))
    deadline = time.monotonic() + start_timeout
    while not all(node.count_subscribers(topic) for topic in inputs):
        if processes[0].poll() is not None:
            raise NodeStartError(f"squeal_monitor exited with status {processes[0].returncode}")
        if time.monotonic() > deadline:
            raise NodeStartError(f"squeal_monitor did not subscribe within {start_timeout:g} s")
        time.sleep(0.02)


def _wait_for_squeal(processes: list[subprocess.Popen], recorder, topics: list[str], squeal_windows: list,
                     needed: int, start_timeout: float) -> None:
    """Until every topic is recorded and ``needed`` squeal windows came; NodeStartError on an exit or the timeout."""
    deadline = time.monotonic() + start_timeout
    while len(recorder.subscribed) < len(topics) or len(squeal_windows) < needed:
        for process in processes:
            if process.poll() is not None:
                raise NodeStartError(f"{process.args[2]} exited with status {process.returncode}")
        if time.monotonic() > deadline:
            raise NodeStartError(f"no established squeal within {start_timeout:g} s (topics "
                                 f"{len(recorder.subscribed)}/{len(topics)}, squeal windows "
                                 f"{len(squeal_windows)}/{needed})")
        time.sleep(0.02)


def _wait_for_rig_time(processes: list[subprocess.Popen], rig_time: list[float], until: float) -> None:
    """Until the rig's clock (its latest ``rig/time``) reached ``until`` [s]; NodeStartError on an exit or the
    deadline (:data:`RIG_TIME_ALLOWANCE`)."""
    start = rig_time[-1] if rig_time else 0.0
    per_second, extra = RIG_TIME_ALLOWANCE
    timeout = per_second * max(0.0, until - start) + extra
    deadline = time.monotonic() + timeout
    while not rig_time or rig_time[-1] < until:
        for process in processes:
            if process.poll() is not None:
                raise NodeStartError(f"{process.args[2]} exited with status {process.returncode}")
        if time.monotonic() > deadline:
            raise NodeStartError(f"the rig's clock reached {rig_time[-1] if rig_time else 0.0:.2f} s, not "
                                 f"{until:.2f} s, within {timeout:g} s")
        time.sleep(0.02)


def _enable_control(client) -> int:
    """Set ``control.enabled`` through the monitor's parameter service; the wall-clock time [ns] of the request."""
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter

    from frictiondamper_ros.ros import services

    request = SetParameters.Request(parameters=[Parameter("control.enabled", value=True).to_parameter_msg()])
    enabled_ns = time.time_ns()
    try:
        (result,) = services.call(client, request, timeout=30.0).results
    except services.ServiceTimeoutError as error:
        raise NodeStartError(f"squeal_monitor's parameter service: {error}") from None
    if not result.successful:
        raise NodeStartError(f"control.enabled refused: {result.reason}")
    return enabled_ns


def run_closed_loop(scenario: ClosedLoopScenario, output: str | Path, *, start_timeout: float = 60.0,
                    record_vibration: bool = True) -> ClosedLoopRun:
    """Run the scenario's closed loop and record it into the bag directory ``output`` (overwritten).

    Raises
    ------
    NodeStartError
        A node exited early, was not connected within ``start_timeout``, or never squealed.
    BagWriterError or OSError
        ``output`` cannot be written. On any error the node processes are stopped before it propagates.
    """
    ensure_loopback_domain()
    from rcl_interfaces.srv import SetParameters
    from std_msgs.msg import Float64

    from frictiondamper_ros.ros.executable import BackgroundSpinner, driver_node
    from frictiondamper_ros.ros.recorder import Recorder

    output = Path(output)
    topics = _recorded_topics(record_vibration)
    # Whatever fails once a node process runs (the rclpy set-up, the recorder, the run), the processes are stopped
    # first (the finally), then what was set up is torn down in reverse (the ExitStack): spinner, recorder,
    # executor, node, context.
    processes: list[subprocess.Popen] = []
    with tempfile.TemporaryDirectory() as scratch, contextlib.ExitStack() as teardown:
        try:
            _start_node("squeal_monitor", _parameter_file(Path(scratch), "monitor", scenario.monitor_values),
                        processes)
            node, executor = driver_node("frictiondamper_closed_loop", teardown)
            squeal_windows, rig_time = [], []
            node.create_subscription(Float64, SQUEAL_AMPLITUDE_TOPIC, squeal_windows.append, 100)
            node.create_subscription(Float64, RIG_TIME_TOPIC, lambda message: rig_time.append(message.data), 100)
            changes = ParameterChanges(node)
            client = node.create_client(SetParameters, f"/{NODE_NAME}/set_parameters")
            recorder = Recorder(node, output, topics, overwrite=True)
            teardown.callback(recorder.close)
            spinner = BackgroundSpinner(executor)
            teardown.callback(spinner.stop)
            _wait_for_monitor(processes, node, start_timeout)
            listening_ns = node.get_clock().now().nanoseconds  # later changes are the run's, not start-up
            _start_node("wheel_rig", _parameter_file(Path(scratch), "rig", scenario.rig_values), processes)
            needed = round(scenario.establish * scenario.monitor.sample_rate / scenario.monitor.hop)
            _wait_for_squeal(processes, recorder, topics, squeal_windows, needed, start_timeout)
            enabled_ns = _enable_control(client)
            _wait_for_rig_time(processes, rig_time, (rig_time[-1] if rig_time else 0.0) + scenario.after)
            # What the replay needs to reproduce the monitor: its start-up parameters and the changes made.
            recorded = RecordedParameters(dict(scenario.monitor_values),
                                          changes.of(f"/{NODE_NAME}", after_ns=listening_ns))
            recorder.writer.add_custom_data(recorded.custom_data())
        finally:
            # The rig first: the monitor then has every chunk the recorder has (the replay reproduces it).
            codes = tuple(reversed([stop_node_process(process) for process in reversed(processes)]))
    summary = recorder.close()  # closed by the teardown already: close() is idempotent and returns the summary
    return ClosedLoopRun(output, enabled_ns, codes, summary.per_topic)
