"""Closed loop: the control law and growth rate (ROS-free), the rig's actuator, and the loop over loopback DDS.

Tolerances of the DDS run (bags/closed_loop/scenario.yaml: 1.6 kHz wheel, 25.6 kHz, hop 40 ms, 100 N/s):

- suppression time (enable → rig amplitude below the detection amplitude for good) against the energy-balance
  forecast (:func:`predict_suppression`, which already models the window delay and the actuator): ±0.4 s =
  the enable instant (first command ≤ 1 hop after the parameter is set, 40 ms) + window and chunk quantisation
  (2 × 40 ms) + the rig's allowed lag before it warns (5 chunks, 200 ms) + the residual cycle simulated ~10 % above
  the energy balance (≈ 0.5 N of the ~5 N crossing force at 100 N/s: 5 ms); measured: within 0.05 s.
- power: in the steady second before enabling (saturated sliding squeal, 0.204 W), |P_monitor − P_rig| ≤
  3 σ (σ² = the mean's CRLB-propagated variance + the rig's chunk-to-chunk variance of the mean) + 1 % (the
  coupled ring against the paper's moving base, −0.6 … −5 % at f_s ≈ 0.8 for M/m = 100 … 10, far less in sliding
  at f_s ≈ 0.003); measured: a few 1e-4 relative.
- commands: every one inside [control.min_force, control.max_force], no step above max_rate × MAX_STEP_INTERVAL.
"""

from __future__ import annotations

import math
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from frictiondamper_ros.monitor import MonitorConfig
from frictiondamper_ros.monitor import record_keys as keys
from frictiondamper_ros.monitor.control import MAX_STEP_INTERVAL, ControlConfig, ForceController
from frictiondamper_ros.monitor.growth import GrowthTracker, log_amplitude_slope
from frictiondamper_ros.scenario.closed_loop import (
    analyse_closed_loop,
    load_closed_loop_scenario,
    predict_suppression,
)
from frictiondamper_ros.scenario.rig import Actuator, ActuatorConfig, RigConfig, WheelRig

ROOT = Path(__file__).resolve().parents[1]
BAG = ROOT / "bags" / "closed_loop"
SUPPRESSION_TOLERANCE = 0.4  # s, see the module docstring
MODEL_POWER_TOLERANCE = 0.01


# -- control law --------------------------------------------------------------------------------------------------

def test_command_tracks_the_optimum_within_limits_and_rate():
    controller = ForceController(ControlConfig(enabled=True, min_force=5.0, max_force=100.0, max_rate=50.0))
    hop = 40_000_000
    first = controller.update(0, 80.0, "sliding", start_force=20.0)
    assert first.command == 20.0 and first.action == "track"  # no time has passed: no step
    commands = [controller.update(k * hop, 1e6, "sliding", 20.0).command for k in range(1, 200)]
    steps = np.diff([20.0, *commands])
    assert np.all(steps <= 50.0 * 0.04 + 1e-9) and max(commands) == 100.0  # rate limit, then max_force


def test_hold_in_uncertain_regime_and_without_squeal_then_relax_to_min():
    controller = ForceController(ControlConfig(enabled=True, min_force=5.0, max_force=500.0, max_rate=100.0,
                                               hold_time=0.2))
    controller.update(0, 300.0, "sliding", start_force=300.0)
    assert controller.update(40_000_000, 10.0, "uncertain", 300.0).action == "hold"
    assert controller.update(80_000_000, None, None, 300.0) .action == "hold"  # within hold_time of a squeal
    decision = controller.update(400_000_000, None, None, 300.0)
    assert decision.action == "relax" and decision.command == pytest.approx(300.0 - 100.0 * MAX_STEP_INTERVAL)
    for k in range(11, 200):
        decision = controller.update(k * 40_000_000, None, None, 300.0)
    assert decision.command == 5.0


@pytest.mark.parametrize("bad", [{"min_force": 0.0}, {"min_force": 10.0, "max_force": 5.0}, {"max_rate": 0.0},
                                 {"hold_time": -1.0}])
def test_control_config_refuses_bad_limits(bad):
    with pytest.raises(ValueError, match="control"):
        ControlConfig(**bad)


def test_control_parameters_are_in_the_table_and_validated():
    config = MonitorConfig.from_parameters({"control.enabled": True, "control.max_rate": 10.0})
    assert config.control.enabled and config.control.max_rate == 10.0
    assert MonitorConfig.from_parameters(config.to_parameters()) == config
    with pytest.raises(ValueError, match=r"control\.min_force"):
        MonitorConfig.from_parameters({"control.min_force": 10.0, "control.max_force": 5.0})


# -- growth rate --------------------------------------------------------------------------------------------------

def test_growth_rate_recovers_an_exponential_within_its_sigma():
    rng = np.random.default_rng(1)
    t = np.arange(8) * 0.04
    x = 1e-6 * np.exp(-3.0 * t) * (1 + 0.01 * rng.standard_normal(t.size))
    rate = log_amplitude_slope(t, x, 0.01 * x)
    assert abs(rate.rate + 3.0) < 4 * rate.rate_std and 0 < rate.rate_std < 0.5


def test_growth_history_restarts_without_squeal():
    tracker = GrowthTracker(4)
    assert tracker.update(0, 1e-6, 1e-8) is None
    assert tracker.update(40_000_000, 2e-6, 1e-8).rate == pytest.approx(math.log(2) / 0.04)
    assert tracker.update(80_000_000, None, None) is None
    assert tracker.update(120_000_000, 1e-6, 1e-8) is None


# -- rig ------------------------------------------------------------------------------------------------------------

def test_actuator_lag_rate_and_limits():
    actuator = Actuator(ActuatorConfig(time_constant=0.05, max_rate=1000.0, min_force=1.0, max_force=500.0), 20.0)
    assert actuator.set_command(float("nan")) is not None and actuator.command == 20.0
    assert "clamped" in actuator.set_command(-5.0) and actuator.command == 1.0
    assert "clamped" in actuator.set_command(1e9) and actuator.command == 500.0
    assert actuator.advance(0.01) == pytest.approx(30.0)  # rate-limited: 1000 N/s × 10 ms
    for _ in range(200):
        actuator.advance(0.01)
    assert actuator.force == pytest.approx(500.0)
    actuator.set_command(490.0)
    assert actuator.advance(0.05) == pytest.approx(500.0 - 10.0 * (1 - math.exp(-1.0)))  # first-order lag


@pytest.mark.parametrize(("bad", "match"), [({"ring.dynamic_friction_coefficient": 0.6}, "dynamic"),
                                        ({"actuator.initial_force": 0.5}, "initial_force"),
                                        ({"wheel.natural_frequency": 30000.0}, "Nyquist"),
                                        ({"noise.sensor_rms": -1.0}, "noise"), ({"typo": 1}, "unknown")])
def test_rig_config_is_validated(bad, match):
    with pytest.raises(ValueError, match=match):
        RigConfig.from_parameters(bad)


def test_rig_chunks_carry_truth_and_keep_time():
    config = RigConfig.from_parameters({"sample_rate": 25600.0, "wheel.natural_frequency": 1600.0,
                                        "initial_amplitude": 4.5e-6, "noise.sensor_rms": 0.0})
    rig = WheelRig(config)
    chunks = [rig.next_chunk() for _ in range(5)]
    assert [c.end_time for c in chunks] == pytest.approx([(k + 1) * 0.04 for k in range(5)])
    assert chunks[-1].acceleration.dtype == np.float32 and chunks[-1].acceleration.size == 1024
    last = chunks[-1]
    assert last.wheel_amplitude == pytest.approx(4.555e-6, rel=2e-3) and last.frequency == pytest.approx(1600, rel=1e-3)
    # sliding ring: ~4 μd N X f of friction power
    assert last.ring_power == pytest.approx(4 * 0.35 * 20.0 * last.wheel_amplitude * 1600.0, rel=0.05)


# -- the loop over DDS ----------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def forecast():
    scenario = load_closed_loop_scenario(BAG / "scenario.yaml")
    system = scenario.rig.system
    from frictiondamper_ros.physics.coupled import suppression_point

    saturated = suppression_point(system).saturated_amplitude
    return scenario, predict_suppression(scenario.rig, scenario.monitor, saturated)


def check_recording(summary, scenario, forecast) -> None:
    control = scenario.monitor.control
    assert abs(summary.suppression_time - forecast.suppression_time) <= SUPPRESSION_TOLERANCE, (
        summary.suppression_time, forecast.suppression_time)
    assert summary.after_amplitude < forecast.detection_amplitude
    rig_std = np.std(summary.ring_power[(summary.time > -1.0) & (summary.time <= 0)]) / math.sqrt(25)
    sigma = math.hypot(summary.before_predicted_power_std, rig_std)
    assert abs(summary.before_predicted_power - summary.before_ring_power) <= (
        3 * sigma + MODEL_POWER_TOLERANCE * summary.before_ring_power), summary.format()
    assert control.min_force <= summary.command_min and summary.command_max <= control.max_force
    assert np.all(np.abs(np.diff(summary.command)) <= control.max_rate * MAX_STEP_INTERVAL + 1e-9)
    assert summary.command[-1] == control.min_force  # relaxed once the squeal was gone
    assert summary.last_squeal_time <= summary.suppression_time + SUPPRESSION_TOLERANCE


@pytest.mark.slow
@pytest.mark.ros
@pytest.mark.realtime  # the suppression time is the monitor's reaction time: another test beside it shifts it
def test_closed_loop_over_dds_suppresses_the_squeal(forecast, tmp_path):
    # On a loaded machine the rig falls behind real time and publishes its late chunks late, in bursts: the
    # monitor rightly calls their times off the sample rate and does not analyse those windows, so the controller
    # sees no squeal and relaxes (measured: 295 of 364 windows refused with a concurrent run beside this one). The
    # timing checks are the pipeline tests' subject; here the monitor judges the samples alone (the chunk-time
    # checks off, a gap only beyond 1 s), and the suppression is timed on the rig's own clock (rig/time).
    from dataclasses import replace

    from frictiondamper_ros.ros.closed_loop import run_closed_loop

    scenario, prediction = forecast
    untimed = replace(scenario, monitor_values={**scenario.monitor_values, "sample_rate_tolerance": 0.0,
                                                "gap_tolerance": 1.0})
    assert untimed.monitor.sample_rate_tolerance == 0.0  # the parameter names are the config's
    run = run_closed_loop(untimed, tmp_path / "run", record_vibration=False)
    assert run.returncodes == (0, 0)
    check_recording(analyse_closed_loop(tmp_path / "run", prediction.detection_amplitude), scenario, prediction)


@pytest.mark.ros
def test_an_output_that_cannot_be_written_stops_the_nodes(tmp_path, node_processes):
    from frictiondamper_ros.bag.writer import BagWriterError
    from frictiondamper_ros.ros.closed_loop import run_closed_loop

    output = tmp_path / "a_file"
    output.write_text("")
    with pytest.raises(BagWriterError, match=rf"^{re.escape(str(output))}: exists and is not a directory$"):
        run_closed_loop(load_closed_loop_scenario(BAG / "scenario.yaml"), output)
    # The monitor starts first, the rig only once the recorder is set up and the monitor subscribes: here never.
    assert len(node_processes) == 1 and all(process.poll() is not None for process in node_processes)


@pytest.mark.ros
def test_a_failing_recorder_stops_the_nodes_and_shuts_rclpy_down(tmp_path, node_processes, failing_recorder):
    from frictiondamper_ros.ros.closed_loop import run_closed_loop

    nodes = failing_recorder
    with pytest.raises(RuntimeError, match=r"^no recorder today$"):
        run_closed_loop(load_closed_loop_scenario(BAG / "scenario.yaml"), tmp_path / "run")
    assert len(node_processes) == 1 and all(process.poll() is not None for process in node_processes)
    (node,) = nodes
    assert not node.context.ok()  # the node destroyed, its context shut down


@pytest.mark.ros
def test_a_node_that_cannot_start_stops_the_other(tmp_path, node_processes, monkeypatch):
    from frictiondamper_ros.ros.closed_loop import run_closed_loop

    recorded_popen = subprocess.Popen

    def popen(*args, **kwargs):
        if node_processes:  # the second node
            raise OSError("cannot start the second node")
        return recorded_popen(*args, **kwargs)

    monkeypatch.setattr(subprocess, "Popen", popen)
    with pytest.raises(OSError, match=r"^cannot start the second node$"):
        run_closed_loop(load_closed_loop_scenario(BAG / "scenario.yaml"), tmp_path / "run")
    assert len(node_processes) == 1 and node_processes[0].poll() is not None


@pytest.mark.ros
def test_demo_with_a_chart_that_cannot_be_written_exits_2(tmp_path, capsys, monkeypatch):
    pytest.importorskip("matplotlib")
    from frictiondamper_ros.cli.main import main
    from frictiondamper_ros.ros import closed_loop

    run = tmp_path / "run"
    shutil.copytree(BAG, run)
    monkeypatch.setattr(closed_loop, "run_closed_loop", lambda scenario, output: None)  # the bundled recording
    (tmp_path / "a_file").write_text("")
    chart = tmp_path / "a_file" / "closed_loop.png"
    assert main(["demo", "--closed-loop", "--output", str(run), "--overwrite", "--chart", str(chart)]) == 2
    errors = [line for line in capsys.readouterr().err.splitlines() if line.startswith("frictiondamper demo: ")]
    assert len(errors) == 1 and str(chart) in errors[0]


def test_a_rig_behind_real_time_is_timed_by_its_own_clock(tmp_path):
    # A loaded machine: from 1.5 s of its own time on, the rig publishes 0.5 s late (time is not stretched, chunks
    # are late). The squeal dies at 2.0 s of rig time, 1.0 s after the first command reached the rig (logged when
    # the rig was at 1.0 s). On the recording's log times that would read 1.5 s; the forecast is in the rig's time.
    from frictiondamper_ros.bag import cdr
    from frictiondamper_ros.bag.writer import BagWriter

    t0, chunk, detection = 1_800_000_000_000_000_000, 0.04, 1e-8
    topics = ["/rig/time", "/rig/wheel_amplitude", "/rig/ring_power", "/damper/applied_normal_force",
              "/damper/normal_force_command"]
    with BagWriter(tmp_path / "late") as bag:
        for topic in topics:
            bag.add_topic(topic, "std_msgs/msg/Float64")
        for k in range(1, 101):
            data_time = k * chunk
            log_ns = t0 + round((data_time + (0.5 if data_time > 1.5 else 0.0)) * 1e9)
            for topic, value in zip(topics[:4], (data_time, 1e-6 if data_time < 2.0 - 1e-9 else 1e-10, 0.1, 20.0),
                                    strict=True):
                bag.write(topic, cdr.float64(value), log_ns)
            if k == 25:  # the rig at 1.0 s: the first command arrives
                bag.write("/damper/normal_force_command", cdr.float64(30.0), log_ns + 5_000_000)
    summary = analyse_closed_loop(tmp_path / "late", detection)
    assert summary.suppression_time == pytest.approx(1.0, abs=chunk + 1e-9)


def test_bundled_recording_is_what_its_scenario_says(forecast):
    from frictiondamper_ros.bag import cdr
    from frictiondamper_ros.bag.reader import BagReader

    scenario, prediction = forecast
    assert sum(p.stat().st_size for p in BAG.iterdir()) < 2_000_000
    with BagReader(BAG) as reader:
        assert {"/vibration", "/damper/normal_force_command", "/rig/ring_power", "/squeal/growth_rate",
                "/squeal_monitor/windows"} <= set(reader.topics)
        first = next(reader.messages(topics="/damper/applied_normal_force", deserialize=False))
        assert cdr.decode_float64(first.data) == scenario.rig_values["actuator.initial_force"]
        chunk = next(reader.messages(topics="/vibration", deserialize=False))
        assert cdr.decode_float32_multi_array(chunk.data).data.size == scenario.rig_values["chunk_samples"]
    check_recording(analyse_closed_loop(BAG, prediction.detection_amplitude), scenario, prediction)


def test_chart_of_the_bundled_recording(forecast, tmp_path):
    """The demo's chart renders from a recording (it caught an import left behind by a charts refactor)."""
    pytest.importorskip("matplotlib")
    from frictiondamper_ros.charts.closed_loop import render_closed_loop

    _, prediction = forecast
    path = render_closed_loop(analyse_closed_loop(BAG, prediction.detection_amplitude),
                              prediction.detection_amplitude, tmp_path / "closed_loop.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# -- the recording replayed offline (issue 22, 2) -------------------------------------------------------------------

@pytest.fixture(scope="module")
def replayed(tmp_path_factory):
    """``frictiondamper analyse bags/closed_loop -o OUT``: its own parameters, applied force and control change."""
    from frictiondamper_ros.analysis import analyse_recording

    output = tmp_path_factory.mktemp("replay") / "out"
    return analyse_recording(BAG, output=output)


def _published(bag, topic: str, key: str) -> dict[int, float]:
    """Each ``std_msgs/Float64`` on ``topic`` by the end time of its window [ns]: the node publishes a window's
    numbers right before its record, so the n-th message is the n-th window record that carries ``key``."""
    from frictiondamper_ros.bag import cdr
    from frictiondamper_ros.bag.reader import BagReader

    with BagReader(bag) as reader:
        values = [cdr.decode_float64(m.data) for m in reader.messages(topics=[topic], deserialize=False)]
        stamps = [array.stamp_ns for array in (cdr.decode_diagnostic_array(m.data) for m in reader.messages(
            topics=["/squeal_monitor/windows"], deserialize=False)) if key in dict(array.statuses[0].values)]
    assert len(values) == len(stamps), (topic, len(values), len(stamps))
    return dict(zip(stamps, values, strict=True))


def _window_stamps(bag) -> list[int]:
    from frictiondamper_ros.analysis import read_diagnostics

    return [record.stamp_ns for record in read_diagnostics(bag) if record.values.get(keys.KIND) == "window"]


def _comparable_from(recorded: list[int], replayed: list[int], scenario) -> int:
    """The end [ns] of the first window after which the node and the replay have the same history.

    The node and the recorder are two subscribers of the rig, and one of them may miss the rig's first chunks (its
    subscription matched later: DDS discovery took up to 3 s on a loaded machine). Before the later start of the
    two, only one has windows; after it, the growth history and the squeal decision need ``growth.windows +
    detection.on_windows`` windows to forget what came before.
    """
    later = max(recorded[0], replayed[0])
    after = [stamp for stamp in sorted(set(recorded) & set(replayed)) if stamp >= later]
    return after[scenario.monitor.growth_windows + scenario.monitor.on_windows]


@pytest.mark.parametrize(("topic", "key"), [("/damper/normal_force_command", "normal_force_command [N]"),
                                            ("/squeal/growth_rate", "growth_rate [1/s]")])
def test_the_replay_reproduces_what_the_node_published(replayed, topic, key):
    # Every value the node published on the topic against the replay's for the same window. A value may differ
    # where the node took a /damper/applied_normal_force message between two chunks in another order than the
    # recorder logged them (the node and the recorder are two processes): that window is modelled at the previous
    # or next applied force, and its optimum and the command tracking it change with it.
    scenario = load_closed_loop_scenario(BAG / "scenario.yaml")
    recorded, replay = _published(BAG, topic, key), _published(replayed.output, topic, key)
    start = _comparable_from(_window_stamps(BAG), _window_stamps(replayed.output), scenario)
    recorded = {stamp: value for stamp, value in recorded.items() if stamp >= start}
    replay = {stamp: value for stamp, value in replay.items() if stamp >= start}
    assert len(recorded) > 40 and len(replay) == len(recorded), (len(replay), len(recorded))
    close = [stamp in replay and abs(replay[stamp] - value) <= 1e-6 * abs(value) for stamp, value in recorded.items()]
    assert np.mean(close) >= 0.95, np.mean(close)


@pytest.mark.ros  # rclpy serializes the ParameterEvent
def test_a_recording_with_parameter_events_instead_of_metadata_changes_replays_the_same(replayed, tmp_path):
    # As `ros2 bag record -a` records a monitor: its /parameter_events (control.enabled at the log time the bundled
    # metadata gives) and no recorded changes. The replay is the same.
    from builtin_interfaces.msg import Time
    from rcl_interfaces.msg import ParameterEvent
    from rclpy.parameter import Parameter
    from rclpy.serialization import serialize_message

    from frictiondamper_ros.analysis import analyse_recording
    from frictiondamper_ros.bag.reader import BagReader
    from frictiondamper_ros.bag.writer import BagWriter
    from frictiondamper_ros.monitor.recorded_parameters import CHANGES_KEY, RecordedParameters

    with BagReader(BAG) as reader:
        recorded = RecordedParameters.from_custom_data(reader.custom_data)
        (change,) = recorded.changes
        custom = {key: value for key, value in reader.custom_data.items() if key != CHANGES_KEY}
        with BagWriter(tmp_path / "events", custom_data=custom) as writer:
            for info in reader.topics.values():
                writer.add_topic(info.name, info.type_name, list(info.offered_qos_profiles))
            writer.add_topic("/parameter_events", "rcl_interfaces/msg/ParameterEvent")
            other = ParameterEvent(node="/wheel_rig", changed_parameters=[
                Parameter("control.enabled", value=False).to_parameter_msg()])  # another node's: not the monitor's
            event = ParameterEvent(stamp=Time(sec=change.log_time_ns // 10**9, nanosec=change.log_time_ns % 10**9),
                                   node="/squeal_monitor", changed_parameters=[
                                       Parameter(name, value=value).to_parameter_msg()
                                       for name, value in change.values.items()])
            writer.write("/parameter_events", serialize_message(event), change.log_time_ns)
            writer.write("/parameter_events", serialize_message(other), change.log_time_ns + 1)
            for message in reader.messages(deserialize=False):
                writer.write(message.topic, message.data, message.log_time_ns, message.publish_time_ns)
    analysis = analyse_recording(tmp_path / "events", output=tmp_path / "out")
    assert analysis.config.control.enabled
    for topic in ("/damper/normal_force_command", "/squeal/growth_rate"):
        key = "normal_force_command [N]" if "command" in topic else "growth_rate [1/s]"
        assert _published(tmp_path / "out", topic, key) == _published(replayed.output, topic, key), topic
