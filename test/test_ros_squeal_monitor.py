"""The squeal_monitor node in-process over loopback DDS: outputs against the physics core, parameters, bad input."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.ros  # every test here needs rclpy or DDS
pytest.importorskip("rclpy", reason="needs ROS 2 Jazzy (the ros extra)")

import rclpy  # noqa: E402
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from rcl_interfaces.msg import ParameterType  # noqa: E402
from rcl_interfaces.srv import (  # noqa: E402
    DescribeParameters,
    GetParameters,
    ListParameters,
)
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402
from std_msgs.msg import Float32MultiArray, MultiArrayDimension, MultiArrayLayout  # noqa: E402

from frictiondamper_ros.monitor import PARAMETERS, MonitorConfig, load_parameter_file  # noqa: E402
from frictiondamper_ros.physics.dimensional import Excitation, predict  # noqa: E402
from frictiondamper_ros.ros.squeal_monitor import SquealMonitor  # noqa: E402

from ros_harness import (  # noqa: E402
    ACCELERATION,
    FREQUENCY,
    OUTPUT_TOPICS,
    RELAXED,
    SAMPLE_RATE,
    WINDOWS,
    call_service,
    publish_all,
    set_parameters,
    tone_chunks,
    wait_for,
)

CONFIG_FILE = Path(__file__).resolve().parents[1] / "config" / "squeal_monitor.yaml"



def _windows_expected(n_chunks, chunk=1024, window=4096, hop=2048):
    return (n_chunks * chunk - window) // hop + 1


@pytest.mark.parametrize("reliable", [True, False], ids=["reliable", "best_effort"])
def test_outputs_match_physics_on_the_true_tone(ros, reliable):
    monitor, probe = ros(reliable=reliable)
    chunks = tone_chunks(FREQUENCY, ACCELERATION, SAMPLE_RATE, 40, noise_std=2.0, seed=3)
    publish_all(probe, chunks)
    windows = _windows_expected(len(chunks))
    assert wait_for(lambda: probe.count(WINDOWS) >= windows)
    # Squeal needs on_windows consecutive tonal windows before numbers are published.
    squeal_windows = windows - (monitor.get_parameter("detection.on_windows").value - 1)
    assert wait_for(lambda: all(probe.count(name) == squeal_windows for name in OUTPUT_TOPICS), timeout=5)

    config = MonitorConfig.from_parameters()
    true_x0 = ACCELERATION / (2 * math.pi * FREQUENCY) ** 2
    truth = predict(config.damper, Excitation(FREQUENCY, true_x0), config.normal_force)
    levels = [level for level, _, _ in probe.diagnostics()]
    assert levels.count(1) == squeal_windows and 2 not in levels
    last = probe.diagnostics()[-1][2]
    sigma_f = float(last["mode0.frequency_std [Hz]"])
    sigma_x = float(last["mode0.displacement_amplitude_std [m]"])
    # 5 σ: the check must hold for every window of the run, and the estimator is within ~1× the CRLB.
    for value in probe.values("squeal/frequency"):
        assert abs(value.data - FREQUENCY) <= 5 * sigma_f
    for value in probe.values("squeal/amplitude"):
        assert abs(value.data - true_x0) <= 5 * sigma_x
    for name, attribute in [("damper/power", "power"), ("damper/energy_per_cycle", "energy_per_cycle"),
                            ("damper/optimal_normal_force", "optimal_normal_force"),
                            ("damper/max_power", "max_power")]:
        unit = {"power": "W", "energy_per_cycle": "J", "optimal_normal_force": "N", "max_power": "W"}[attribute]
        sigma = float(last[f"{attribute}_std [{unit}]"])
        expected = getattr(truth, attribute)
        for value in probe.values(name):
            assert abs(value.data - expected) <= 5 * sigma + 1e-9 * abs(expected), name
    assert {m.data for m in probe.values("damper/regime")} == {truth.regime}


def test_quiet_input_publishes_only_ok_diagnostics(ros):
    _, probe = ros()
    rng = np.random.default_rng(5)
    publish_all(probe, list(rng.normal(0, 1.0, (12, 1024)).astype(np.float32)))
    assert wait_for(lambda: probe.count(WINDOWS) >= _windows_expected(12))
    assert wait_for(probe.drained, timeout=30)  # every chunk processed: an output would have come by now
    assert all(probe.count(name) == 0 for name in OUTPUT_TOPICS)
    assert {level for level, _, _ in probe.diagnostics()} == {0}


def test_diagnostics_stamp_is_the_window_end(ros):
    _, probe = ros()
    before = time.time_ns()
    publish_all(probe, tone_chunks(FREQUENCY, ACCELERATION, SAMPLE_RATE, 4))
    assert wait_for(lambda: probe.count(WINDOWS) >= 1)
    stamp = probe.values(WINDOWS)[0].header.stamp
    stamp_ns = stamp.sec * 1_000_000_000 + stamp.nanosec
    assert before - 1e9 < stamp_ns < time.time_ns()  # source time of the chunk completing the first window


@pytest.mark.parametrize(
    ("payload", "layout", "match"),
    [
        (np.zeros(0, np.float32), None, "empty chunk"),
        (np.full(1024, np.nan, np.float32), None, "non-finite"),
        (np.r_[np.zeros(1000), np.inf, np.zeros(23)].astype(np.float32), None, "non-finite"),
        (np.zeros(70000, np.float32), None, "exceeds max_chunk_size"),
        (np.zeros(1024, np.float32),
         MultiArrayLayout(dim=[MultiArrayDimension(label="a", size=2, stride=1024),
                               MultiArrayDimension(label="b", size=512, stride=512)]), "wrong layout"),
    ],
    ids=["empty", "nan", "inf", "too_large", "layout"],
)
def test_bad_chunks_are_reported_and_the_node_recovers(ros, payload, layout, match):
    _, probe = ros()
    probe.publish(payload, layout)
    assert wait_for(lambda: any(match in message for _, message, _ in probe.diagnostics()))
    assert [level for level, message, _ in probe.diagnostics() if match in message] == [2]
    assert all(probe.count(name) == 0 for name in OUTPUT_TOPICS)
    publish_all(probe, tone_chunks(FREQUENCY, ACCELERATION, SAMPLE_RATE, 8))
    assert wait_for(lambda: probe.count("damper/power") >= 1)  # good data again: numbers again


def test_gap_is_reported(ros):
    _, probe = ros(overrides=[Parameter("sample_rate_tolerance", value=0.0), Parameter("gap_tolerance", value=0.2)])
    chunks = tone_chunks(FREQUENCY, ACCELERATION, SAMPLE_RATE, 10)
    publish_all(probe, chunks[:5])
    time.sleep(0.6)
    publish_all(probe, chunks[5:])
    assert wait_for(lambda: any("gap of" in message for _, message, _ in probe.diagnostics()))
    assert int(probe.diagnostics()[-1][2]["gaps"]) == 1


def test_two_channel_layout_picks_the_configured_channel(ros):
    _, probe = ros(overrides=[*RELAXED, Parameter("channel", value=1)])
    tone = tone_chunks(FREQUENCY, ACCELERATION, SAMPLE_RATE, 8)
    layout = MultiArrayLayout(dim=[MultiArrayDimension(label="channels", size=2, stride=2048),
                                   MultiArrayDimension(label="samples", size=1024, stride=1024)])
    for chunk in tone:
        probe.publish(np.concatenate([np.zeros_like(chunk), chunk]), layout)  # channel 0 silent
        time.sleep(0.002)
    assert wait_for(lambda: probe.count("squeal/frequency") >= 1)
    assert abs(probe.values("squeal/frequency")[-1].data - FREQUENCY) < 1.0


# -- parameters through the rcl_interfaces services (what `ros2 param` calls) ---------------------------------
def test_list_describe_get(ros):
    _, probe = ros()
    listed = call_service(probe, ListParameters, "list_parameters", ListParameters.Request()).result.names
    assert {spec.name for spec in PARAMETERS} <= set(listed)
    names = [spec.name for spec in PARAMETERS]
    descriptors = call_service(probe, DescribeParameters, "describe_parameters",
                        DescribeParameters.Request(names=names)).descriptors
    for spec, described in zip(PARAMETERS, descriptors, strict=True):
        assert described.description == spec.description and described.read_only == spec.read_only
        if spec.kind is float and spec.minimum is not None:
            (interval,) = described.floating_point_range
            assert (interval.from_value, interval.to_value, interval.step) == (spec.minimum, spec.maximum, 0.0)
            assert described.type == ParameterType.PARAMETER_DOUBLE
        if spec.kind is int:
            (interval,) = described.integer_range
            assert (interval.from_value, interval.to_value, interval.step) == (spec.minimum, spec.maximum, 0)
    values = call_service(probe, GetParameters, "get_parameters", GetParameters.Request(names=["damper.mass"])).values
    assert values[0].double_value == MonitorConfig().damper.mass


def test_set_is_validated_as_a_whole(ros):
    monitor, probe = ros()
    (result,) = set_parameters(probe, damper__dynamic_friction_coefficient=0.9)
    assert not result.successful and "must not exceed damper.static_friction_coefficient" in result.reason
    (result,) = set_parameters(probe, damper__damping_ratio=1.0)
    assert not result.successful and "damping_ratio" in result.reason
    (result,) = set_parameters(probe, queue_depth=10)
    assert not result.successful  # read-only: the subscription's queue cannot change live
    (result,) = set_parameters(probe, damper__mass="heavy")
    assert not result.successful
    # Atomically: the pair is valid together although the first change alone would not be.
    (result,) = set_parameters(probe, atomically=True, damper__static_friction_coefficient=0.2,
                     damper__dynamic_friction_coefficient=0.15)
    assert result.successful, result.reason
    assert monitor.get_parameter("damper.static_friction_coefficient").value == 0.2
    assert monitor.session.pipeline.config.damper.dynamic_friction_coefficient == 0.15


def test_change_is_applied_at_once_on_the_last_estimate(ros):
    monitor, probe = ros()
    publish_all(probe, tone_chunks(FREQUENCY, ACCELERATION, SAMPLE_RATE, 8))
    assert wait_for(lambda: probe.count("damper/power") >= 2)
    assert wait_for(probe.drained, timeout=30)  # every chunk's outputs are in: the next one is the change's
    before = probe.count("damper/power")
    (result,) = set_parameters(probe, damper__normal_force=700.0)
    assert result.successful
    assert wait_for(lambda: probe.count("damper/power") == before + 1)  # no new chunk was sent
    last = probe.diagnostics()[-1][2]
    tone_frequency = float(last["mode0.frequency [Hz]"])
    tone_x0 = float(last["mode0.displacement_amplitude [m]"])
    expected = predict(monitor.session.pipeline.config.damper, Excitation(tone_frequency, tone_x0), 700.0)
    assert probe.values("damper/power")[-1].data == pytest.approx(expected.power, rel=1e-6)


def test_load_parameter_file_like_ros2_param_load(ros):
    monitor, probe = ros(overrides=[*RELAXED, Parameter("damper.normal_force", value=999.0)])
    values = load_parameter_file(CONFIG_FILE)
    results = set_parameters(probe, **{name.replace(".", "__"): value for name, value in values.items()
                             if name != "queue_depth"})
    assert all(r.successful for r in results), [r.reason for r in results]
    assert monitor.get_parameter("damper.normal_force").value == values["damper.normal_force"]


# -- fuzz of the chunk callback: no exception reaches the catch-all, no unfounded number is published -----------
finite_or_not = st.floats(width=32, allow_nan=True, allow_infinity=True)
payloads = st.one_of(
    st.lists(finite_or_not, max_size=2500),
    st.integers(0, 9000).map(lambda n: list(tone_chunks(FREQUENCY, ACCELERATION, SAMPLE_RATE, 1, chunk=n)[0])
                             if n else []),
)
layouts = st.lists(st.builds(MultiArrayDimension, label=st.sampled_from(["samples", "channels", "x"]),
                             size=st.integers(0, 4000), stride=st.integers(0, 4000)), max_size=3)


@pytest.fixture(scope="module")
def bare_monitor():
    context = rclpy.Context()
    rclpy.init(context=context)
    monitor = SquealMonitor(context=context, parameter_overrides=RELAXED)
    yield monitor
    monitor.destroy_node()
    context.try_shutdown()


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(chunks=st.lists(st.tuples(payloads, layouts, st.integers(0, 5), st.integers(-10**8, 10**8)),
                       min_size=1, max_size=6))
def test_fuzz_chunk_callback(bare_monitor, chunks, monkeypatch):
    published = []
    monkeypatch.setattr(bare_monitor, "_publish", published.append)
    caught = []
    monkeypatch.setattr(bare_monitor.get_logger(), "error", lambda *a, **k: caught.append(a))
    now = 1_800_000_000_000_000_000
    for data, dims, offset, jitter in chunks:
        now += 20_000_000 + jitter
        message = Float32MultiArray(layout=MultiArrayLayout(dim=dims, data_offset=offset))
        message.data = np.asarray(data, dtype=np.float32).tobytes()
        # The subscription is raw: the callback gets the serialized message.
        bare_monitor._on_chunk(serialize_message(message), {"source_timestamp": now, "received_timestamp": now})
    assert not caught, caught  # every bad input is handled by the pipeline, not by the catch-all
    for result in (outcome.result for step in published for outcome in step.outcomes):
        if result.publishable:
            numbers = (result.tone.frequency, result.tone.displacement_amplitude, result.prediction.power,
                       result.prediction.energy_per_cycle, result.prediction.optimal_normal_force)
            assert all(math.isfinite(v) and v >= 0 for v in numbers)


def test_sample_rate_change_mid_stream(ros):
    # The sensor is switched to 25.6 kHz: the parameter change restarts the stream, and the tone measured in the
    # new samples is right for the new rate (same tone, half as many samples per second).
    monitor, probe = ros()
    publish_all(probe, tone_chunks(FREQUENCY, ACCELERATION, SAMPLE_RATE, 8))
    assert wait_for(lambda: probe.count("squeal/frequency") >= 2)
    (result,) = set_parameters(probe, sample_rate=25600.0)
    assert result.successful, result.reason
    restarts = monitor.session.pipeline.counters.stream_restarts
    probe.clear()
    publish_all(probe, tone_chunks(FREQUENCY, ACCELERATION, 25600.0, 10))
    assert wait_for(lambda: probe.count("squeal/frequency") >= 2)
    assert abs(probe.values("squeal/frequency")[-1].data - FREQUENCY) < 0.5
    assert monitor.session.pipeline.counters.stream_restarts == restarts
    assert monitor.session.pipeline.config.sample_rate == 25600.0


def test_diagnostics_is_one_status_per_period_named_after_the_node(ros):
    """diagnostic_updater's convention: one status per period, named after the node, with the configured id."""
    period = 0.2
    overrides = [*RELAXED, Parameter("diagnostics_period", value=period), Parameter("hardware_id", value="wheel_7")]
    _, probe = ros(overrides=overrides, namespace="/bogie1")
    publish_all(probe, tone_chunks(FREQUENCY, ACCELERATION, SAMPLE_RATE, 60, noise_std=2.0, seed=4), pause=0.01)
    assert wait_for(lambda: any(level == 1 for _, _, level, _, _ in probe.statuses()))
    statuses = probe.statuses()
    assert {(name, hardware_id) for name, hardware_id, *_ in statuses} == {("bogie1/squeal_monitor: squeal",
                                                                            "wheel_7")}
    squeal = next(values for _, _, level, _, values in statuses if level == 1)
    assert float(squeal["frequency [Hz]"]) == pytest.approx(FREQUENCY, abs=2.0)
    stamps = [a.header.stamp.sec + a.header.stamp.nanosec * 1e-9 for a in probe.values("/diagnostics")]
    # The timer's period; the median absorbs a loaded machine's late wake-ups.
    assert np.median(np.diff(stamps)) == pytest.approx(period, rel=0.25)


def test_a_silent_sensor_is_an_error_on_diagnostics(ros):
    overrides = [*RELAXED, Parameter("diagnostics_period", value=0.2)]
    _, probe = ros(overrides=overrides)
    publish_all(probe, tone_chunks(FREQUENCY, ACCELERATION, SAMPLE_RATE, 8, seed=5))
    assert wait_for(lambda: probe.count(WINDOWS) >= 1)
    # Nothing more is published: within a few periods the status says the data stopped, with its age.
    assert wait_for(lambda: any(message.startswith("no data for") and level == 2
                                for _, _, level, message, _ in probe.statuses()), timeout=5)
