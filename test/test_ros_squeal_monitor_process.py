"""The colcon-installed squeal_monitor executable, as `ros2 run` starts it: parameters file, outputs, signals."""

from __future__ import annotations

import math
import signal
import subprocess
import threading
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.ros  # every test here needs rclpy or DDS
pytest.importorskip("rclpy", reason="needs ROS 2 Jazzy (the ros extra)")

from frictiondamper_ros.monitor import MonitorConfig, load_parameter_file  # noqa: E402
from frictiondamper_ros.physics.dimensional import Excitation, predict  # noqa: E402
from frictiondamper_ros.ros import services  # noqa: E402

from ros_harness import spinning_probe, tone_chunks, wait_for  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CONFIG_FILE = ROOT / "config" / "squeal_monitor.yaml"


def _start(colcon_install, installed_env):
    executable = colcon_install / "lib" / "frictiondamper_ros" / "squeal_monitor"
    # The test publishes faster than real time, so the sample-rate check is off; a gap of 0.5 s restarts the stream
    # after the warm-up.
    return subprocess.Popen(
        [str(executable), "--ros-args", "--params-file", str(CONFIG_FILE),
         "-p", "sample_rate_tolerance:=0.0", "-p", "gap_tolerance:=0.5"],
        env=installed_env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )


@pytest.fixture
def probe():
    with spinning_probe() as node:
        yield node


#: Seconds a stopped node may take to exit: 5x the 2 s target that benchmarks/bench_shutdown.py measures, for a
#: loaded CI machine; a hang (rclpy's SIGTERM race, issue 19) is forever.
EXIT_SECONDS = 10.0


@pytest.mark.slow
@pytest.mark.parametrize("stop_signals", [(signal.SIGINT,), (signal.SIGTERM,), (signal.SIGINT, signal.SIGINT)],
                         ids=["SIGINT", "SIGTERM", "SIGINTx2"])
def test_installed_executable_runs_and_stops_cleanly(colcon_install, installed_env, probe, stop_signals):
    """Data flows until the signal: SIGINT, SIGTERM, or two SIGINTs 20 ms apart (Ctrl-C under ros2 launch)."""
    process = _start(colcon_install, installed_env)
    try:
        assert wait_for(lambda: probe.vibration.get_subscription_count() > 0, timeout=20), "node did not start"
        assert probe.warm_up(), "node does not answer"
        frequency, acceleration = 2750.0, 300.0
        for chunk in tone_chunks(frequency, acceleration, 51200.0, 40, noise_std=1.0, seed=11):
            probe.publish(chunk)
            time.sleep(0.01)  # twice real time: a loaded CI machine keeps up
        assert wait_for(lambda: probe.count("damper/optimal_normal_force") >= 3, timeout=15)
        config = MonitorConfig.from_parameters(load_parameter_file(CONFIG_FILE))
        truth = predict(config.damper, Excitation(frequency, acceleration / (2 * math.pi * frequency) ** 2),
                        config.normal_force)
        last = next(values for level, _, values in reversed(probe.diagnostics()) if level == 1)
        sigma = float(last["optimal_normal_force_std [N]"])
        assert abs(probe.values("damper/optimal_normal_force")[-1].data - truth.optimal_normal_force) <= (
            5 * sigma + 1e-9 * truth.optimal_normal_force)
        assert abs(probe.values("squeal/frequency")[-1].data - frequency) <= 5 * float(last["mode0.frequency_std [Hz]"])
    finally:
        for index, signum in enumerate(stop_signals):
            if index:
                time.sleep(0.02)
            process.send_signal(signum)
        try:
            _, stderr = process.communicate(timeout=EXIT_SECONDS)
        except subprocess.TimeoutExpired:
            process.kill()
            raise
    assert process.returncode == 0, stderr
    assert "Traceback" not in stderr


def test_invalid_parameter_file_fails_with_a_message(colcon_install, installed_env, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(CONFIG_FILE.read_text().replace("dynamic_friction_coefficient: 0.35",
                                                   "dynamic_friction_coefficient: 0.9"))
    executable = colcon_install / "lib" / "frictiondamper_ros" / "squeal_monitor"
    run = subprocess.run([str(executable), "--ros-args", "--params-file", str(bad)], env=installed_env,
                         capture_output=True, text=True, timeout=30)
    assert run.returncode == 2
    assert "must not exceed damper.static_friction_coefficient" in run.stderr
    assert "Traceback" not in run.stderr


def test_parameter_file_applies_to_a_namespaced_renamed_node(colcon_install, installed_env, probe, tmp_path):
    """The installed file is keyed ``/**:``, so a monitor under a namespace and another name still takes it."""
    from rcl_interfaces.srv import GetParameters

    params = tmp_path / "params.yaml"
    params.write_text(CONFIG_FILE.read_text().replace("sample_rate: 51200.0", "sample_rate: 48000.0"))
    executable = colcon_install / "lib" / "frictiondamper_ros" / "squeal_monitor"
    process = subprocess.Popen([str(executable), "--ros-args", "--params-file", str(params),
                                "-r", "__ns:=/wheel1", "-r", "__node:=left_monitor"],
                               env=installed_env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        client = probe.create_client(GetParameters, "/wheel1/left_monitor/get_parameters")
        response = services.call(client, GetParameters.Request(names=["sample_rate"]), timeout=30)
        assert response.values[0].double_value == 48000.0
    finally:
        process.send_signal(signal.SIGINT)
        _, stderr = process.communicate(timeout=EXIT_SECONDS)
    assert process.returncode == 0, stderr


def test_a_subscriber_with_incompatible_qos_gets_a_warning(colcon_install, installed_env, probe):
    """A transient-local subscriber cannot be served by the volatile outputs: the node says so."""
    from rclpy.qos import DurabilityPolicy, QoSProfile
    from std_msgs.msg import Float64

    process = _start(colcon_install, installed_env)
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(process.stderr), daemon=True)  # until the pipe closes
    reader.start()
    try:
        assert wait_for(lambda: probe.vibration.get_subscription_count() > 0, timeout=30), "node did not start"
        probe.create_subscription(Float64, "damper/power", lambda message: None,
                                  QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
        # Discovery both ways, then the node's event callback: waited for in what the node says.
        wait_for(lambda: any("incompatible QoS" in line for line in list(lines)), timeout=30)
    finally:
        process.send_signal(signal.SIGINT)
        process.wait(timeout=EXIT_SECONDS)
        reader.join(timeout=EXIT_SECONDS)
    stderr = "".join(lines)
    assert "on damper/power has incompatible QoS" in stderr and "DURABILITY" in stderr, stderr


def test_repeated_sigint_until_exit_still_exits_cleanly(colcon_install, installed_env, probe):
    """Ctrl-C pressed again and again (or a launch forwarding it late): a SIGINT every 5 ms until the node is gone.

    Some land after the clean-up, while the interpreter finalizes: Python resets the handlers it installed to the
    default there, so such a SIGINT killed the node (exit -2) unless the executable ignores stop signals by then.
    """
    process = _start(colcon_install, installed_env)
    try:
        assert wait_for(lambda: probe.vibration.get_subscription_count() > 0, timeout=20), "node did not start"
        for chunk in tone_chunks(2750.0, 300.0, 51200.0, 20, noise_std=1.0, seed=12):
            probe.publish(chunk)
            time.sleep(0.01)
    finally:
        deadline = time.monotonic() + EXIT_SECONDS
        while process.poll() is None and time.monotonic() < deadline:
            process.send_signal(signal.SIGINT)
            time.sleep(0.005)
        if process.poll() is None:
            process.kill()
        _, stderr = process.communicate()
    assert process.returncode == 0, stderr
    assert "Traceback" not in stderr


@pytest.mark.slow
def test_a_flood_of_oversized_messages_is_refused_and_the_node_keeps_running(colcon_install, installed_env, probe):
    """Twenty 1 MB messages on ``vibration`` (4x the default ``max_chunk_size``): each one that arrives is an ERROR
    record (``exceeds max_chunk_size``), none is analysed, and the node answers afterwards.

    The subscription takes the chunks raw (ros/raw_chunks.py): no message is deserialised, no sample copied. What
    that saves in memory, for these and for 16 MB messages (which this rmw may drop before the callback over
    loopback), is benchmarks/bench_oversized.py's to measure.
    """
    import numpy as np

    oversized = np.zeros(262_144, dtype=np.float32)
    process = _start(colcon_install, installed_env)
    try:
        assert wait_for(lambda: probe.vibration.get_subscription_count() > 0, timeout=30), "node did not start"
        assert probe.warm_up(), "node does not answer"
        for _ in range(20):
            probe.publish(oversized)
        refused = lambda: [d for d in probe.diagnostics() if "exceeds max_chunk_size" in d[1]]  # noqa: E731
        assert wait_for(lambda: len(refused()) >= 1, timeout=30), probe.diagnostics()
        assert all(level == 2 for level, _, _ in refused())
        assert not any(values.get("squeal") == "true" for *_, values in probe.diagnostics())
        assert probe.warm_up(), "node does not answer after the oversized messages"
        assert process.poll() is None
    finally:
        process.send_signal(signal.SIGINT)
        _, stderr = process.communicate(timeout=EXIT_SECONDS)
    assert process.returncode == 0, stderr
