"""The ROS-free monitor pipeline with exact chunk times: windows, timing checks, detection, model, reconfiguration."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from frictiondamper_ros.monitor import PARAMETERS, Level, MonitorConfig, MonitorPipeline, load_parameter_file
from frictiondamper_ros.monitor.config import SPECS
from frictiondamper_ros.physics.dimensional import Excitation, predict

ROOT = Path(__file__).resolve().parents[1]
FS = 51200.0
CHUNK = 1024
CHUNK_NS = round(CHUNK / FS * 1e9)
T0 = 1_700_000_000_000_000_000


def numbers(prediction):
    return (prediction.regime, prediction.energy_per_cycle, prediction.power, prediction.optimal_normal_force,
            prediction.max_power, prediction.f_s, prediction.r)


def tone(n, frequency=3150.0, amplitude=400.0, noise=2.0, seed=0, phase=0.3):
    rng = np.random.default_rng(seed)
    t = np.arange(n) / FS
    return (amplitude * np.sin(2 * np.pi * frequency * t + phase) + noise * rng.standard_normal(n)).astype(np.float32)


def feed(pipeline, samples, start_ns=T0, chunk=CHUNK):
    """Feed samples in chunks whose times are exactly those of their last samples."""
    results = []
    for start in range(0, samples.size, chunk):
        piece = samples[start:start + chunk]
        end_ns = start_ns + round((start + piece.size) / FS * 1e9)
        results += pipeline.process_chunk(piece, end_ns)
    return results


# -- configuration --------------------------------------------------------------------------------------------
def test_parameter_file_defaults_equal_the_table():
    values = load_parameter_file(ROOT / "config" / "squeal_monitor.yaml")
    assert set(values) == {spec.name for spec in PARAMETERS}
    for name, value in values.items():
        assert value == SPECS[name].default and type(value) is type(SPECS[name].default), name


def test_config_round_trip():
    config = MonitorConfig.from_parameters({"damper.normal_force": 900.0, "hop": 1024})
    assert MonitorConfig.from_parameters(config.to_parameters()) == config
    assert MonitorConfig.from_parameters() == MonitorConfig()


@pytest.mark.parametrize(
    ("values", "match"),
    [
        ({"damper.dynamic_friction_coefficient": 0.6}, "must not exceed damper.static_friction_coefficient"),
        ({"band.min_frequency": 5000.0, "band.max_frequency": 4000.0}, "below band.max_frequency"),
        ({"detection.off_threshold": 20.0}, "off_threshold must not exceed"),
        ({"damper.damping_ratio": 1.0}, "damping_ratio"),
        ({"damper.mass": 0.0}, "damper.mass"),
        ({"damper.normal_force": 0.0}, "normal_force"),
        ({"measured_quantity": "jerk"}, "one of acceleration, velocity, displacement"),
        ({"window_size": 8}, r"window_size must be in \[256"),
        ({"sample_rate": float("nan")}, "finite"),
        ({"hop": 1.5}, "of type int"),
        ({"damper.massive": 1.0}, "unknown parameter"),
    ],
)
def test_invalid_configurations_name_the_rule(values, match):
    with pytest.raises(ValueError, match=match):
        MonitorConfig.from_parameters(values)


# -- streaming ------------------------------------------------------------------------------------------------
def test_window_count_and_stamps():
    pipeline = MonitorPipeline()
    results = feed(pipeline, tone(40 * CHUNK))
    config = pipeline.config
    assert len(results) == (40 * CHUNK - config.window_size) // config.hop + 1
    for k, result in enumerate(results):
        end_sample = config.window_size + k * config.hop
        assert result.stamp_ns == pytest.approx(T0 + end_sample / FS * 1e9, abs=1)



@pytest.mark.parametrize("samples", [np.ones(1024, complex), np.ones(1024, bool), np.array(["a"] * 1024),
                                     np.ones((2, 512)), np.array([None] * 1024)])
def test_chunks_that_are_not_real_samples_are_rejected_not_raised(samples):
    pipeline = MonitorPipeline()
    (result,) = pipeline.process_chunk(samples, T0)
    assert result.kind == "chunk" and result.level == Level.ERROR
    assert "not a flat array of real numbers" in result.message and str(samples.dtype) in result.message
    assert pipeline.counters.chunks_rejected == 1
    results = [r for k in range(8) for r in pipeline.process_chunk(np.zeros(1024, np.int16), T0 + (k + 1) * CHUNK_NS)]
    assert results and all(r.kind == "window" for r in results)  # the stream goes on

def test_squeal_prediction_matches_the_physics_core():
    pipeline = MonitorPipeline()
    results = feed(pipeline, tone(40 * CHUNK))
    on = pipeline.config.on_windows
    assert [r.level for r in results[: on - 1]] == [Level.OK] * (on - 1)  # hysteresis: needs `on` windows
    squealing = results[on - 1:]
    assert all(r.publishable and r.level == Level.WARN for r in squealing)
    config = pipeline.config
    x0 = 400.0 / (2 * math.pi * 3150.0) ** 2
    truth = predict(config.damper, Excitation(3150.0, x0), config.normal_force)
    for r in squealing:
        assert abs(r.tone.frequency - 3150.0) < 5 * r.tone.frequency_std
        same = predict(config.damper, Excitation(r.tone.frequency, r.tone.displacement_amplitude),
                       config.normal_force)
        assert numbers(r.prediction) == numbers(same)  # the published numbers are the physics core's
        assert abs(r.prediction.power - truth.power) <= 5 * r.uncertainty.power + 1e-12
        assert abs(r.prediction.optimal_normal_force - truth.optimal_normal_force) <= (
            5 * r.uncertainty.optimal_normal_force + 1e-9 * truth.optimal_normal_force)


def test_gap_restarts_the_stream_and_no_window_spans_it():
    pipeline = MonitorPipeline()
    samples = tone(20 * CHUNK)
    first = feed(pipeline, samples[: 10 * CHUNK])
    gap_ns = 100_000_000  # 100 ms of missing chunks (5 chunks), above the 50 ms default tolerance
    second = feed(pipeline, samples[10 * CHUNK:], start_ns=T0 + 10 * CHUNK_NS + gap_ns)
    assert pipeline.counters.gaps == 1
    gap, *windows = second
    assert "gap of" in gap.message and gap.kind == "stream" and gap.level == Level.ERROR
    # After the gap a window needs window_size new samples: the first one ends window_size after the gap.
    assert windows[0].stamp_ns == pytest.approx(T0 + 10 * CHUNK_NS + gap_ns + 4096 / FS * 1e9, abs=2)
    assert len(first) + len(windows) == 2 * ((10 * CHUNK - 4096) // 2048 + 1)


def test_time_going_backwards_is_rejected():
    pipeline = MonitorPipeline()
    feed(pipeline, tone(4 * CHUNK))
    (result,) = pipeline.process_chunk(tone(CHUNK), T0)
    assert result.level == Level.ERROR and "did not increase" in result.message


def test_sample_rate_mismatch_stops_numbers():
    pipeline = MonitorPipeline()
    # The stream really runs at 2 × 51.2 kHz: chunk times advance half as fast as the configured rate says.
    samples = tone(120 * CHUNK)
    results = []
    for k in range(120):
        results += pipeline.process_chunk(samples[k * CHUNK:(k + 1) * CHUNK], T0 + (k + 1) * CHUNK_NS // 2)
    late = results[-10:]
    assert all(r.level == Level.ERROR and "sample_rate" in r.message and not r.publishable for r in late)
    relaxed = MonitorPipeline(dataclasses.replace(MonitorConfig(), sample_rate_tolerance=0.0))
    results = []
    for k in range(120):
        results += relaxed.process_chunk(samples[k * CHUNK:(k + 1) * CHUNK], T0 + (k + 1) * CHUNK_NS // 2)
    assert all(r.publishable for r in results[-10:])


def test_bad_windows_are_errors_without_numbers():
    pipeline = MonitorPipeline()
    results = feed(pipeline, np.zeros(8 * CHUNK, np.float32))
    assert results and all(r.level == Level.ERROR and not r.publishable for r in results)
    assert all(r.analysis.reason for r in results)


def test_damper_change_is_re_evaluated_on_the_last_estimate():
    pipeline = MonitorPipeline()
    results = feed(pipeline, tone(12 * CHUNK))
    last = results[-1]
    new = dataclasses.replace(pipeline.config, normal_force=600.0)
    again = pipeline.reconfigure(new)
    assert again.kind == "reconfigure" and again.stamp_ns == last.stamp_ns and again.tone == last.tone
    assert numbers(again.prediction) == numbers(
        predict(new.damper, Excitation(last.tone.frequency, last.tone.displacement_amplitude), 600.0))
    assert pipeline.reconfigure(new) is None  # nothing changed
    # A stream setting change discards the buffer and the estimate.
    assert pipeline.reconfigure(dataclasses.replace(new, hop=1024)) is None
    assert pipeline.reconfigure(dataclasses.replace(new, hop=1024, normal_force=700.0)) is None


def test_sample_rate_change_restarts_the_stream():
    pipeline = MonitorPipeline()
    feed(pipeline, tone(6 * CHUNK))
    restarts = pipeline.counters.stream_restarts
    pipeline.reconfigure(dataclasses.replace(pipeline.config, sample_rate=25600.0))
    assert pipeline.counters.stream_restarts == restarts + 1
    assert pipeline.process_chunk(tone(CHUNK), T0 + 10**10) == []  # buffer starts empty again


# -- fuzz: whatever arrives, the pipeline neither raises nor publishes a number it cannot stand behind ----------
finite_or_not = st.floats(width=32, allow_nan=True, allow_infinity=True)
chunks = st.one_of(
    st.lists(finite_or_not, max_size=3000).map(lambda xs: np.array(xs, dtype=np.float32)),
    st.integers(0, 5000).map(lambda n: tone(n, amplitude=400.0)),
    st.integers(0, 5000).map(lambda n: np.full(n, 3.4e38, np.float32)),
)
dims = st.lists(st.tuples(st.sampled_from(["samples", "channels", "x", ""]), st.integers(0, 5000),
                          st.integers(0, 5000)), max_size=3)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(chunks, st.integers(-10**9, 10**9), dims, st.integers(0, 10)), min_size=1, max_size=8))
def test_fuzz_process_chunk(sequence):
    pipeline = MonitorPipeline()
    now = T0
    for samples, jitter, layout, offset in sequence:
        now += CHUNK_NS + jitter
        for result in pipeline.process_chunk(samples, now, layout, offset):
            if result.publishable:
                p = result.prediction
                assert all(math.isfinite(v) and v >= 0 for v in
                           (p.energy_per_cycle, p.power, p.optimal_normal_force, p.max_power))
                assert math.isfinite(result.tone.frequency) and result.tone.displacement_amplitude > 0


def test_lost_chunk_is_found_by_its_sequence_number_whatever_the_times():
    # A chunk lost in transport: the publisher's sequence numbers skip one, while the chunk times (jittery source
    # timestamps) hide the 20 ms hole under the gap tolerance.
    pipeline = MonitorPipeline()
    samples = tone(30 * CHUNK)
    results = []
    for k in [*range(12), *range(13, 30)]:
        results += pipeline.process_chunk(samples[k * CHUNK:(k + 1) * CHUNK], T0 + (k + 1) * CHUNK_NS,
                                          sequence_number=100 + k)
    assert pipeline.counters.chunks_lost == 1
    assert pipeline.counters.gaps == 0
    (lost,) = [r for r in results if r.kind == "stream"]
    assert "1 chunk(s) lost in transport" in lost.message and lost.level == Level.ERROR
    after = [r for r in results if r.stamp_ns > T0 + 13 * CHUNK_NS and r.kind == "window"]
    # No window spans the hole: the first one after it ends window_size samples after the chunk that followed it.
    assert after[0].stamp_ns == T0 + 17 * CHUNK_NS
    counters = dict(after[0].key_values())
    assert (counters["dropped_chunks"], counters["rejected_chunks"], counters["lost_chunks"]) == ("1", "0", "1")
