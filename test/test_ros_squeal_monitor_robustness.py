"""The node's robustness over loopback DDS: no parameter kills it, no stale state, a heartbeat when the sensor dies,
several publishers, parameter files loaded one parameter at a time, implausible input (issue "Node robustness")."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import numpy as np
import pytest

pytestmark = pytest.mark.ros  # every test here needs rclpy or DDS
pytest.importorskip("rclpy", reason="needs ROS 2 Jazzy (the ros extra)")

import rclpy  # noqa: E402
from rcl_interfaces.srv import GetParameters  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from std_msgs.msg import Float32MultiArray  # noqa: E402

from frictiondamper_ros.monitor import MonitorConfig  # noqa: E402

from ros_harness import (  # noqa: E402
    ACCELERATION,
    FREQUENCY,
    OUTPUT_TOPICS,
    RELAXED,
    SAMPLE_RATE,
    WINDOWS,
    Probe,
    Spinner,
    call_service,
    publish_all,
    set_parameters,
    tone_chunks,
    wait_for,
)


def _numbers_flow_again(probe, seed=21):
    before = probe.count("damper/power")
    publish_all(probe, tone_chunks(FREQUENCY, ACCELERATION, SAMPLE_RATE, 10, seed=seed))
    return wait_for(lambda: probe.count("damper/power") > before)


# -- 1 --------------------------------------------------------------------------------------------------------
def test_a_band_the_estimator_cannot_use_is_refused_and_the_node_keeps_running(ros):
    monitor, probe = ros()
    (result,) = set_parameters(probe, band__min_frequency=9990.0)
    assert not result.successful and "usable bins" in result.reason
    assert monitor.get_parameter("band.min_frequency").value == 400.0
    assert _numbers_flow_again(probe)


def test_a_failure_while_applying_rolls_back_and_is_logged(ros, monkeypatch):
    monitor, probe = ros()

    def fail(config):
        raise RuntimeError("estimator exploded")

    logged = []
    monkeypatch.setattr(monitor.session.pipeline, "reconfigure", fail)
    monkeypatch.setattr(monitor.get_logger(), "error", lambda message, **_: logged.append(message))
    (result,) = set_parameters(probe, damper__normal_force=700.0)
    assert result.successful  # accepted: the failure comes after
    assert wait_for(lambda: monitor.get_parameter("damper.normal_force").value == 1500.0)
    assert monitor.session.pipeline.config.normal_force == 1500.0
    assert any("estimator exploded" in message and "rolled back" in message for message in logged)
    monkeypatch.undo()
    assert _numbers_flow_again(probe)


# -- 2 --------------------------------------------------------------------------------------------------------
def test_disabling_the_rate_check_clears_its_error(ros):
    # Chunks published faster than real time: the chunk times do not fit the sample rate.
    _, probe = ros(overrides=[Parameter("gap_tolerance", value=10.0)])
    publish_all(probe, tone_chunks(FREQUENCY, ACCELERATION, SAMPLE_RATE, 60, seed=2))
    assert wait_for(lambda: probe.count(WINDOWS) >= 20)
    assert probe.diagnostics()[-1][0] == 2
    (result,) = set_parameters(probe, sample_rate_tolerance=0.0)
    assert result.successful
    publish_all(probe, tone_chunks(FREQUENCY, ACCELERATION, SAMPLE_RATE, 12, seed=3))
    # The windows of the 12 new chunks, told from late ones of the 60 by the node's chunk count (no clock).
    after = lambda: [(level, message) for level, message, values in probe.diagnostics()  # noqa: E731
                     if int(values.get("chunks_received", 0)) > 60]
    assert wait_for(lambda: len(after()) >= 5)
    assert 2 not in [level for level, _ in after()], after()[-1][1]


# -- 3 --------------------------------------------------------------------------------------------------------
def test_a_sensor_that_stops_after_streaming_is_reported_until_it_returns(ros):
    _, probe = ros(overrides=[*RELAXED, Parameter("diagnostics_period", value=0.2)])
    publish_all(probe, tone_chunks(FREQUENCY, ACCELERATION, SAMPLE_RATE, 50, seed=6), pause=0.02)
    assert wait_for(lambda: any(level == 1 for _, _, level, _, _ in probe.statuses()))
    probe.clear()
    time.sleep(5.0)  # the sensor stops for 5 s
    silent = [(level, message) for _, _, level, message, _ in probe.statuses()]
    assert len(silent) >= 15 and all(level == 2 and message.startswith("no data for") for level, message in silent[1:])
    assert float(silent[-1][1].split()[3]) >= 4.5  # the age grows: "no data for 4.9 s"
    probe.clear()
    publish_all(probe, tone_chunks(FREQUENCY, ACCELERATION, SAMPLE_RATE, 20, seed=7), pause=0.02)
    assert wait_for(lambda: any(level == 1 for _, _, level, _, _ in probe.statuses()))


# -- 4 --------------------------------------------------------------------------------------------------------
def test_two_publishers_on_vibration_are_an_error_not_losses(ros):
    monitor, probe = ros()
    second = Node("second_sensor", context=probe.context)
    publisher = second.create_publisher(Float32MultiArray, "vibration", QoSProfile(
        depth=100, reliability=ReliabilityPolicy.RELIABLE))
    try:
        assert wait_for(lambda: monitor._subscription.get_publisher_count() == 2)
        for _ in range(30):  # the second sensor has its own sequence numbers, far from the probe's
            publisher.publish(Float32MultiArray())
        chunks = tone_chunks(FREQUENCY, ACCELERATION, SAMPLE_RATE, 60)
        for k, chunk in enumerate(chunks):
            message = Float32MultiArray()
            message.data = chunk.tobytes()
            (probe.vibration if k % 2 else publisher).publish(message)
            time.sleep(0.002)
        assert wait_for(lambda: any("several publishers on vibration" in message
                                    for _, message, _ in probe.diagnostics()))
        assert wait_for(probe.drained, timeout=30)  # every chunk's record is in
        records = probe.diagnostics()
        assert all(values["lost_chunks"] == "0" for _, _, values in records)
        assert all(probe.count(name) == 0 for name in OUTPUT_TOPICS)
    finally:
        second.destroy_node()


# -- 7 --------------------------------------------------------------------------------------------------------
def _consistent(monitor):
    damper = monitor.session.pipeline.config.damper
    return damper.dynamic_friction_coefficient <= damper.static_friction_coefficient


def test_a_consistent_pair_loaded_one_by_one_ends_applied_static_first(ros):
    monitor, probe = ros()
    (first,) = set_parameters(probe, damper__static_friction_coefficient=0.3)  # vs the old dynamic 0.35: held
    assert not first.successful and "held" in first.reason
    assert _consistent(monitor) and monitor.get_parameter("damper.static_friction_coefficient").value == 0.5
    (second,) = set_parameters(probe, damper__dynamic_friction_coefficient=0.2)
    assert second.successful, second.reason
    assert monitor.get_parameter("damper.static_friction_coefficient").value == 0.3
    assert monitor.get_parameter("damper.dynamic_friction_coefficient").value == 0.2
    assert monitor.session.pipeline.config.damper.static_friction_coefficient == 0.3


def test_a_consistent_pair_in_one_request_ends_applied_in_either_order(ros):
    monitor, probe = ros()
    # One set_parameters request is applied parameter by parameter, in order, as `ros2 param load` does.
    set_parameters(probe, damper__static_friction_coefficient=0.3, damper__dynamic_friction_coefficient=0.2)
    assert (monitor.session.pipeline.config.damper.static_friction_coefficient,
            monitor.session.pipeline.config.damper.dynamic_friction_coefficient) == (0.3, 0.2)
    # Dynamic first: 0.45 > the current static 0.3, so it is held until static 0.6 makes it consistent.
    results = set_parameters(probe, damper__dynamic_friction_coefficient=0.45, damper__static_friction_coefficient=0.6)
    assert [r.successful for r in results] == [False, True] and "held" in results[0].reason
    assert (monitor.get_parameter("damper.static_friction_coefficient").value,
            monitor.get_parameter("damper.dynamic_friction_coefficient").value) == (0.6, 0.45)
    assert _consistent(monitor)


def test_a_lone_inconsistent_set_is_refused_and_expires(ros):
    monitor, probe = ros()
    (result,) = set_parameters(probe, damper__static_friction_coefficient=0.3)
    assert not result.successful and "must not exceed damper.static_friction_coefficient" in result.reason
    time.sleep(1.3)  # longer than the hold
    (result,) = set_parameters(probe, damper__dynamic_friction_coefficient=0.2)
    assert result.successful
    assert monitor.get_parameter("damper.static_friction_coefficient").value == 0.5  # never applied


def test_four_good_values_and_one_bad_apply_the_four(ros):
    monitor, probe = ros()
    results = set_parameters(probe, damper__mass=3.0, damper__normal_force=900.0, hop=1024, damper__damping_ratio=1.5,
                   damper__natural_frequency=750.0)
    assert [r.successful for r in results] == [True, True, True, False, True]
    config = monitor.session.pipeline.config
    assert (config.damper.mass, config.normal_force, config.hop, config.damper.natural_frequency) == (
        3.0, 900.0, 1024, 750.0)
    assert config.damper.damping_ratio == 0.01
    assert MonitorConfig.from_parameters(monitor._parameter_values()) == config


def test_an_integer_for_a_double_is_accepted(ros):
    monitor, probe = ros()
    (result,) = set_parameters(probe, damper__mass=3)
    assert result.successful, result.reason
    assert monitor.get_parameter("damper.mass").value == 3.0
    assert monitor.get_parameter("damper.mass").type_ == Parameter.Type.DOUBLE


# -- 8 --------------------------------------------------------------------------------------------------------
def test_samples_beyond_the_sensor_range_are_an_error(ros):
    _, probe = ros()
    probe.publish(np.full(1024, 3.0e38, np.float32))
    assert wait_for(lambda: any("sensor_range" in message for _, message, _ in probe.diagnostics()))
    assert all(probe.count(name) == 0 for name in OUTPUT_TOPICS)
    assert _numbers_flow_again(probe)


def test_a_gap_is_an_error_on_diagnostics(ros):
    _, probe = ros(overrides=[Parameter("sample_rate_tolerance", value=0.0), Parameter("gap_tolerance", value=0.2),
                              Parameter("diagnostics_period", value=0.2)])
    chunks = tone_chunks(FREQUENCY, ACCELERATION, SAMPLE_RATE, 10)
    publish_all(probe, chunks[:5])
    time.sleep(0.6)
    publish_all(probe, chunks[5:])
    assert wait_for(lambda: any(level == 2 and "gap of" in message for _, _, level, message, _ in probe.statuses()))
    assert [level for level, message, _ in probe.diagnostics() if "gap of" in message] == [2]


# -- 6: start-up parameter files, the process as users start it ----------------------------------------------
def _run_node(*arguments, timeout=30):
    return subprocess.run([sys.executable, "-m", "frictiondamper_ros.ros.squeal_monitor", "--ros-args", *arguments],
                          capture_output=True, text=True, timeout=timeout)


@pytest.mark.parametrize(("line", "name", "rule"), [
    ("mass: -2.0", "damper.mass", "must be in (0, 10000]"),
    ("mass: abc", "damper.mass", "must be of type float"),
    ("mass: .nan", "damper.mass", "finite"),
    ("queue_depth: 0", "queue_depth", "must be in [1, 10000]"),
], ids=["negative", "string", "nan", "queue_depth_0"])
def test_a_bad_parameter_file_ends_in_one_line(tmp_path, line, name, rule):
    file = tmp_path / "bad.yaml"
    nested = "    damper:\n      " if name.startswith("damper.") else "    "
    file.write_text(f"/**:\n  ros__parameters:\n{nested}{line}\n")
    run = _run_node("--params-file", str(file))
    assert run.returncode == 2, run.stderr
    assert "Traceback" not in run.stderr, run.stderr
    lines = [text for text in run.stderr.splitlines() if text.strip()]
    assert len(lines) == 1, run.stderr
    assert name in lines[0] and str(file) in lines[0] and rule in lines[0], lines[0]


def test_an_integer_for_a_double_and_unknown_names_in_a_parameter_file(tmp_path):
    file = tmp_path / "params.yaml"
    file.write_text("/**:\n  ros__parameters:\n    damper:\n      mass: 3\n      masss: 2.0\n    windw_size: 4\n")
    process = subprocess.Popen([sys.executable, "-m", "frictiondamper_ros.ros.squeal_monitor", "--ros-args",
                                "--params-file", str(file)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    context = rclpy.Context()
    rclpy.init(context=context)
    probe = Probe(context)
    spinner = Spinner(context, probe)
    try:
        response = call_service(probe, GetParameters, "get_parameters", GetParameters.Request(names=["damper.mass"]))
        assert response.values[0].double_value == 3.0
        # The band the estimator cannot use is refused; the process lives on.
        (result,) = set_parameters(probe, band__min_frequency=9990.0)
        assert not result.successful and "usable bins" in result.reason
        time.sleep(0.5)
        assert process.poll() is None
    finally:
        process.send_signal(signal.SIGINT)
        _, stderr = process.communicate(timeout=10)
        spinner.stop()
        probe.destroy_node()
        context.try_shutdown()
    assert process.returncode == 0, stderr
    for unknown in ("damper.masss", "windw_size"):  # rclpy does not say which file set a value: none is named
        assert f"unknown parameter {unknown}" in stderr, stderr


# -- parameters as ROS users expect (issue 25, 6) ---------------------------------------------------------------
@pytest.mark.ros
def test_use_sim_time_can_be_set_so_a_dump_loads_back(ros):
    # `ros2 param load` of a `ros2 param dump` sets use_sim_time too: the monitor's own checks must let it through.
    monitor, probe = ros()
    (result,) = set_parameters(probe, use_sim_time=True)
    assert result.successful, result.reason
    assert monitor.get_parameter("use_sim_time").value is True


@pytest.mark.ros
@pytest.mark.parametrize(("name", "value", "rule"), [("sample_rate", 10, "sample_rate must be in [1000, "),
                                                      ("damper__mass", 20000, "damper.mass must be in (0, 10000]")])
def test_an_integer_out_of_range_is_refused_for_its_range_not_its_type(ros, name, value, rule):
    _, probe = ros()
    (result,) = set_parameters(probe, **{name: value})
    assert not result.successful and rule in result.reason and "type" not in result.reason, result.reason
    (result,) = set_parameters(probe, **{name: 4000 if name == "sample_rate" else 3})  # an integer in range is taken
    assert result.successful, result.reason


@pytest.mark.ros
def test_a_value_breaking_a_single_value_rule_is_refused_at_once_not_held(ros):
    monitor, probe = ros()
    (result,) = set_parameters(probe, damper__mass=0.0)
    assert not result.successful and "held" not in result.reason, result.reason
    assert "damper.mass must be in (0, 10000]" in result.reason
    (result,) = set_parameters(probe, damper__normal_force=900.0)  # a following change does not apply it
    assert result.successful and monitor.get_parameter("damper.mass").value == 2.0


# -- start-up parameter files that are not (issue 25, 5) ---------------------------------------------------------
@pytest.mark.ros
def test_a_missing_parameter_file_ends_in_one_line(tmp_path):
    missing = tmp_path / "nonexistent.yaml"
    run = _run_node("--params-file", str(missing))
    lines = [text for text in run.stderr.splitlines() if text.strip()]
    assert run.returncode == 2 and "Traceback" not in run.stderr and len(lines) == 1, run.stderr
    assert str(missing) in lines[0] and "No such file" in lines[0], lines[0]


@pytest.mark.ros
def test_a_file_that_is_not_a_parameter_file_is_refused(tmp_path):
    file = tmp_path / "hello.yaml"
    file.write_text("hello world\n")  # rcl loads it, setting nothing: the node started silently with defaults
    run = _run_node("--params-file", str(file))
    lines = [text for text in run.stderr.splitlines() if text.strip()]
    assert run.returncode == 2 and len(lines) == 1, run.stderr
    assert str(file) in lines[0] and "not a ROS 2 parameter file" in lines[0], lines[0]


# -- the node's clock (issue 22, 5) -------------------------------------------------------------------------------
def _sim_clock(probe):
    from builtin_interfaces.msg import Time
    from rosgraph_msgs.msg import Clock

    publisher = probe.create_publisher(Clock, "/clock", 10)

    def set_clock(monitor, seconds: float) -> None:
        """Publish /clock until the monitor's clock reads ``seconds``."""
        stamp = Time(sec=int(seconds), nanosec=round((seconds % 1) * 1e9))
        assert wait_for(lambda: publisher.publish(Clock(clock=stamp))
                        or monitor.get_clock().now().nanoseconds == round(seconds * 1e9), timeout=10)
    return set_clock


@pytest.mark.ros
def test_with_use_sim_time_the_hold_follows_the_nodes_clock(ros):
    monitor, probe = ros(overrides=[*RELAXED, Parameter("use_sim_time", value=True)])
    set_clock = _sim_clock(probe)
    set_clock(monitor, 1000.0)
    (first,) = set_parameters(probe, damper__static_friction_coefficient=0.3)  # vs dynamic 0.35: held for 1 s
    assert not first.successful and "held" in first.reason
    time.sleep(1.5)  # 1.5 s of wall time while the node's clock stands still: still held
    (second,) = set_parameters(probe, damper__dynamic_friction_coefficient=0.2)
    assert second.successful and monitor.get_parameter("damper.static_friction_coefficient").value == 0.3
    (first,) = set_parameters(probe, damper__static_friction_coefficient=0.15)  # vs dynamic 0.2: held
    assert not first.successful and "held" in first.reason
    set_clock(monitor, 1002.0)  # 2 s of the node's clock at once: the hold has expired
    (second,) = set_parameters(probe, damper__dynamic_friction_coefficient=0.1)
    assert second.successful and monitor.get_parameter("damper.static_friction_coefficient").value == 0.3


@pytest.mark.ros
def test_with_use_sim_time_the_status_timer_follows_the_nodes_clock(ros):
    monitor, probe = ros(overrides=[*RELAXED, Parameter("use_sim_time", value=True)])
    set_clock = _sim_clock(probe)
    set_clock(monitor, 1000.0)
    time.sleep(1.5)  # wall time alone: no period ends
    stamps = [array.header.stamp.sec for array in probe.values("/diagnostics")]
    assert all(stamp == 1000 for stamp in stamps), stamps  # at most the one period the clock's start closed
    before = len(stamps)
    for tenth in range(1, 31):  # 3 s of the node's clock in 0.1 s steps, faster than wall time
        set_clock(monitor, 1000.0 + tenth / 10)
    assert wait_for(lambda: len(probe.values("/diagnostics")) >= before + 3)
    stamps = [array.header.stamp.sec + array.header.stamp.nanosec / 1e9 for array in probe.values("/diagnostics")]
    assert stamps[before:before + 3] == pytest.approx([1001.0, 1002.0, 1003.0], abs=0.11), stamps


# -- the closed loop says what happens (issue 25, 9) ---------------------------------------------------------------
@pytest.mark.ros
def test_the_node_logs_squeal_detected_command_raised_and_suppressed_once_each(ros, monkeypatch):
    # At 20 N the optimum (~970 N) is above the applied force: the command is raised.
    monitor, probe = ros(overrides=[*RELAXED, Parameter("control.enabled", value=True),
                                    Parameter("control.max_rate", value=2000.0),
                                    Parameter("damper.normal_force", value=20.0)])
    told = []
    monkeypatch.setattr(monitor.get_logger(), "info", lambda message, **_: told.append(message))
    rng = np.random.default_rng(8)
    quiet = list(rng.normal(0.0, 2.0, (12, 1024)).astype(np.float32))
    publish_all(probe, [*tone_chunks(FREQUENCY, ACCELERATION, SAMPLE_RATE, 30, noise_std=2.0, seed=9), *quiet])
    assert wait_for(lambda: any(message.startswith("squeal suppressed") for message in told)), told
    time.sleep(0.2)
    story = [message.split(":")[0].split(" after")[0] for message in told
             if message.startswith(("squeal", "normal-force command"))]
    assert story == ["squeal detected", "normal-force command raised", "squeal suppressed"], told


@pytest.mark.ros
def test_a_dump_of_every_parameter_loads_back_one_by_one(ros):
    # `ros2 param dump` then `ros2 param load`: every listed parameter's value set back, one per request. Only the
    # read-only ones refuse, by ROS's own rule.
    from rcl_interfaces.msg import Parameter as ParameterMsg
    from rcl_interfaces.srv import ListParameters, SetParameters

    _, probe = ros()
    names = call_service(probe, ListParameters, "list_parameters", ListParameters.Request()).result.names
    values = call_service(probe, GetParameters, "get_parameters", GetParameters.Request(names=names)).values
    refused = {}
    for name, value in zip(names, values, strict=True):
        request = SetParameters.Request(parameters=[ParameterMsg(name=name, value=value)])
        (result,) = call_service(probe, SetParameters, "set_parameters", request).results
        if not result.successful:
            refused[name] = result.reason
    assert {"use_sim_time", "damper.mass", "control.enabled"} <= set(names)
    assert set(refused) <= {"queue_depth", "start_type_description_service"}, refused
    assert all("read-only" in reason for reason in refused.values()), refused
