"""Live replay: a recording played over loopback DDS into a running ``squeal_monitor``, its outputs recorded.

This is the path users take with ``ros2 run frictiondamper_ros squeal_monitor`` and ``ros2 bag play``; the demo
and the DDS replay tests go through it. The node runs as its own process
(``python -m frictiondamper_ros.ros.squeal_monitor``) with a parameter file; the player and the recorder share one
rclpy node in this process.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from frictiondamper_ros.errors import FrictionDamperError
from frictiondamper_ros.monitor.topics import OUTPUT_TYPES, VIBRATION_TOPIC, WINDOWS_TOPIC, qualified
from frictiondamper_ros.ros.environment import ensure_loopback_domain


@dataclass(frozen=True)
class LiveReplay:
    """Outcome of :func:`replay_live`.

    Attributes
    ----------
    output : Path
        The bag of the node's outputs (``/diagnostics`` and the numeric topics).
    offset_ns : int
        Wall-clock time of playback minus recorded log time, at rate 1: subtract it from an output stamp to get
        the recording's clock (the node stamps windows with the DDS source time of the chunk completing them).
    first_log_time_ns : int
        Recorded log time of the first chunk played.
    messages_published : int
        Vibration chunks the player published.
    timings : tuple of PublishTiming
        Per chunk: recorded log time, scheduled and actual publication time (wall clock).
    node_returncode : int
        Exit status of the node after SIGINT (0 for a clean shutdown).
    """

    output: Path
    offset_ns: int
    first_log_time_ns: int
    messages_published: int
    timings: tuple
    node_returncode: int


class NodeStartError(FrictionDamperError, RuntimeError):
    """The squeal_monitor process exited or did not come up."""


class OtherMonitorError(NodeStartError):
    """Another node publishes the monitor's outputs on the domain: its windows would be counted with this run's."""


def refuse_other_publishers(node, topic: str) -> None:
    """Raise :class:`OtherMonitorError` when more than the one monitor started here publishes ``topic``."""
    publishers = node.get_publishers_info_by_topic(topic)
    if len(publishers) > 1:
        names = ", ".join(sorted({f"{info.node_namespace.rstrip('/')}/{info.node_name}" for info in publishers}))
        raise OtherMonitorError(
            f"{len(publishers)} nodes publish {topic} on ROS_DOMAIN_ID {os.environ.get('ROS_DOMAIN_ID', '0')} "
            f"({names}): another monitor's windows would be counted with this run's; stop it or set another "
            "ROS_DOMAIN_ID")


def stop_node_process(process: subprocess.Popen, timeout: float = 30.0) -> int:
    """SIGINT a node process (a clean shutdown), kill it after ``timeout`` s; returns its exit status."""
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
    return process.returncode


def _wait_for_connection(node_process: subprocess.Popen, recorder, player, start_timeout: float) -> None:
    """Until the recorder has every output topic and the node subscribes to the player; NodeStartError if the node
    exits or ``start_timeout`` passes first."""
    deadline = time.monotonic() + start_timeout
    while (len(recorder.subscribed) < len(OUTPUT_TYPES)
           or not player.wait_for_subscribers(0.1, topics=[qualified(VIBRATION_TOPIC)])):
        if node_process.poll() is not None:
            raise NodeStartError(f"squeal_monitor exited with status {node_process.returncode}")
        if time.monotonic() > deadline:
            raise NodeStartError(f"squeal_monitor was not connected within {start_timeout:g} s")


def replay_live(bag: str | Path, output: str | Path, parameter_file: str | Path, *, rate: float = 1.0,
                node_arguments: Sequence[str] = (), start_timeout: float = 60.0, settle: float = 0.5) -> LiveReplay:
    """Start squeal_monitor, record its outputs, play ``bag``'s ``/vibration`` into it, and stop it.

    Parameters
    ----------
    bag : path
        Recording with ``/vibration`` chunks (bag directory or ``.mcap`` file).
    output : path
        Bag directory for the node's outputs (overwritten).
    parameter_file : path
        ROS 2 parameter file for the node (``--ros-args --params-file``).
    rate : float
        Playback speed factor.
    node_arguments : sequence of str
        Further ``--ros-args`` for the node, e.g. ``["-p", "gap_tolerance:=0.1"]``.
    start_timeout : float
        Seconds to wait for the node and the recorder to be connected.
    settle : float
        Seconds to keep recording after the last chunk, for the last windows' outputs.

    Raises
    ------
    NodeStartError
        If the node exits early or is not connected within ``start_timeout``; :class:`OtherMonitorError` if
        another node publishes the monitor's outputs on the domain (before or during the replay).
    BagWriterError or OSError
        ``output`` cannot be written. On any error the node process is stopped before it propagates.
    """
    ensure_loopback_domain()

    from frictiondamper_ros.bag.reader import BagReader
    from frictiondamper_ros.ros.executable import BackgroundSpinner, driver_node
    from frictiondamper_ros.ros.player import BagPlayer
    from frictiondamper_ros.ros.recorder import Recorder

    output = Path(output)
    # Whatever fails once the node process runs (the rclpy set-up, the recorder, the replay), the process is stopped
    # first (the finally), then what was set up is torn down in reverse (the ExitStack): spinner, recorder,
    # executor, node, context.
    processes: list[subprocess.Popen] = []
    with contextlib.ExitStack() as teardown:
        try:
            processes.append(subprocess.Popen(
                [sys.executable, "-m", "frictiondamper_ros.ros.squeal_monitor", "--ros-args", "--params-file",
                 str(parameter_file), *node_arguments],
                stdin=subprocess.DEVNULL,
            ))
            node, executor = driver_node("frictiondamper_replay", teardown)
            recorder = Recorder(node, output, [qualified(name) for name in OUTPUT_TYPES], overwrite=True)
            teardown.callback(recorder.close)
            spinner = BackgroundSpinner(executor)
            teardown.callback(spinner.stop)
            player = BagPlayer(BagReader(bag), node, rate=rate, topics=[qualified(VIBRATION_TOPIC)],
                               record_timing=True)
            _wait_for_connection(processes[0], recorder, player, start_timeout)
            refuse_other_publishers(node, qualified(WINDOWS_TOPIC))  # one discovered before the replay
            result = player.play()
            time.sleep(settle)
            refuse_other_publishers(node, qualified(WINDOWS_TOPIC))  # or during it
        finally:
            returncodes = [stop_node_process(process) for process in processes]
    first = result.timings[0] if result.timings else None
    offset_ns = first.scheduled_ns - first.log_time_ns if first is not None else 0
    first_log_ns = first.log_time_ns if first is not None else 0
    return LiveReplay(output, offset_ns, first_log_ns, result.messages_published, result.timings,
                      returncodes[0])
