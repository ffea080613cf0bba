"""Robustness of the ROS-free pipeline: configurations it cannot run, stale stream state, chunk times, sources,
plausibility. Each test reproduces a defect found on the node (issue "Node robustness") at the pipeline level."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from frictiondamper_ros.analysis import analyse_recording
from frictiondamper_ros.bag.reader import BagReader
from frictiondamper_ros.bag.writer import BagWriter
from frictiondamper_ros.monitor import Level, MonitorConfig, MonitorPipeline
from frictiondamper_ros.monitor.config import resolve_changes

ROOT = Path(__file__).resolve().parents[1]
FS = 51200.0
CHUNK = 1024
CHUNK_NS = round(CHUNK / FS * 1e9)  # 20 ms
T0 = 1_700_000_000_000_000_000


def tone(n, frequency=3150.0, amplitude=400.0, noise=2.0, seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(n) / FS
    return (amplitude * np.sin(2 * np.pi * frequency * t + 0.3) + noise * rng.standard_normal(n)).astype(np.float32)


def feed_at(pipeline, samples, times_ns, **kwargs):
    """Feed one chunk of CHUNK samples per chunk time; returns (chunk index, result) pairs."""
    results = []
    for k, time_ns in enumerate(times_ns):
        extra = {name: value[k] for name, value in kwargs.items()}
        results += [(k, r) for r in pipeline.process_chunk(samples[k * CHUNK:(k + 1) * CHUNK], time_ns, **extra)]
    return results


def exact_times(n, start_ns=T0, interval_ns=CHUNK_NS):
    return [start_ns + (k + 1) * interval_ns for k in range(n)]


# -- 1: every rule of the estimator, pipeline and model is checked before a change is accepted ---------------
def test_a_band_the_estimator_cannot_use_is_refused_by_validation():
    with pytest.raises(ValueError, match="usable bins"):
        MonitorConfig.from_parameters({"band.min_frequency": 9990.0})


def test_a_reconfiguration_that_fails_keeps_the_previous_configuration():
    pipeline = MonitorPipeline()
    before = pipeline.config
    unusable = dataclasses.replace(before, band=(9990.0, 10000.0))  # bypasses validation on purpose
    with pytest.raises(ValueError, match="usable bins"):
        pipeline.reconfigure(unusable)
    assert pipeline.config == before
    results = [r for _, r in feed_at(pipeline, tone(12 * CHUNK), exact_times(12))]
    assert results[-1].publishable  # the previous configuration still runs


# -- 2: stale rate-mismatch state ----------------------------------------------------------------------------
def test_disabling_the_rate_check_clears_a_standing_mismatch():
    pipeline = MonitorPipeline()
    samples = tone(200 * CHUNK)
    half_pace = exact_times(200, interval_ns=CHUNK_NS // 2)  # the stream really runs at 2 x 51.2 kHz
    first = [r for _, r in feed_at(pipeline, samples[:100 * CHUNK], half_pace[:100])]
    assert first[-1].level == Level.ERROR
    pipeline.reconfigure(dataclasses.replace(pipeline.config, sample_rate_tolerance=0.0))
    later = [r for _, r in feed_at(pipeline, samples[100 * CHUNK:], half_pace[100:])]
    assert later and all(r.level != Level.ERROR for r in later), later[-1].message


# -- 5: a change of pace is caught in the window it starts in; jitter is not --------------------------------
@pytest.mark.parametrize("pace", [2.0, 0.625], ids=["2x", "0.625x"])
def test_no_numbers_from_windows_after_a_change_of_pace(pace):
    pipeline = MonitorPipeline()
    times = exact_times(60)
    change = 60  # chunks 60.. arrive at the new pace
    times += [times[-1] + round((k + 1) * CHUNK_NS / pace) for k in range(40)]
    results = feed_at(pipeline, tone(100 * CHUNK), times)
    before = [r for k, r in results if k < change]
    assert before[-1].publishable
    after = [(k, r) for k, r in results if k >= change]
    assert after and not any(r.publishable for _, r in after)
    assert all(r.level == Level.ERROR for _, r in after)
    assert "timeline" in after[0][1].message or "samples/s" in after[0][1].message


def test_four_ms_of_jitter_rejects_no_window():
    pipeline = MonitorPipeline()
    rng = np.random.default_rng(7)
    n = 300  # 149 windows
    times = [t + int(rng.uniform(-4e6, 4e6)) for t in exact_times(n)]
    results = [r for _, r in feed_at(pipeline, tone(n * CHUNK), times)]
    assert len(results) == 149
    assert not [r.message for r in results if r.level == Level.ERROR]


def test_rate_mismatch_within_the_timeline_still_found_by_the_fit():
    pipeline = MonitorPipeline()
    times = exact_times(100, interval_ns=round(CHUNK_NS / 1.08))  # 8 % fast: 1.5 ms per chunk, under the residual
    results = [r for _, r in feed_at(pipeline, tone(100 * CHUNK), times)]
    assert results[-1].level == Level.ERROR and "samples/s" in results[-1].message


# -- timestamps: non-increasing, duplicate, zero, stamp/sample-count mismatch ---------------------------------
def test_a_duplicated_chunk_time_is_an_error_never_a_number():
    pipeline = MonitorPipeline()
    times = exact_times(40)
    times[20] = times[19]
    results = feed_at(pipeline, tone(40 * CHUNK), times)
    (duplicate,) = [r for k, r in results if k == 20]
    assert duplicate.level == Level.ERROR and "did not increase" in duplicate.message


def test_zero_chunk_times_are_errors():
    pipeline = MonitorPipeline()
    results = [r for _, r in feed_at(pipeline, tone(20 * CHUNK), [0] * 20)]
    assert results and all(r.level == Level.ERROR and not r.publishable for r in results)
    assert "no time stamp" in results[0].message


def test_a_late_stamp_makes_the_windows_it_touches_errors():
    pipeline = MonitorPipeline()
    times = exact_times(40)
    times[20] += 15_000_000  # 15 ms late: under the 50 ms gap tolerance, beyond the timing tolerance
    results = feed_at(pipeline, tone(40 * CHUNK), times)
    config = pipeline.config
    chunks_per_hop, chunks_per_window = config.hop // CHUNK, config.window_size // CHUNK
    for k, result in results:
        touches = k - chunks_per_window < 20 <= k  # the window ends in chunk k and spans chunk 20
        assert (result.level == Level.ERROR) == touches, (k, result.message)
    assert sum(1 for k, r in results if r.level == Level.ERROR) == chunks_per_window // chunks_per_hop
    assert results[-1][1].publishable  # and then it recovers by itself


def _copy_with_publish_times(source: Path, target: Path, retime) -> None:
    """Copy a bag's vibration chunks, with publish times changed by ``retime(index, publish_time_ns)``."""
    with BagReader(source) as reader, BagWriter(target) as writer:
        writer.add_topic("/vibration", "std_msgs/msg/Float32MultiArray")
        for index, item in enumerate(reader.messages(topics=["/vibration"], deserialize=False)):
            writer.write("/vibration", bytes(item.data), item.log_time_ns, retime(index, item.publish_time_ns))


@pytest.fixture(scope="module")
def curve_squeal_reference():
    return analyse_recording(ROOT / "bags" / "curve_squeal")


def test_offline_a_repeated_publish_time_gives_errors_not_numbers(tmp_path, curve_squeal_reference):
    times: dict[int, int] = {}

    def repeat_every_tenth(index, publish_ns):
        times[index] = publish_ns
        return times[index - 1] if index % 10 == 9 else publish_ns

    _copy_with_publish_times(ROOT / "bags" / "curve_squeal", tmp_path / "dup", repeat_every_tenth)
    analysis = analyse_recording(tmp_path / "dup")
    errors = [r for r in analysis.records if r.level == 2]
    assert errors and any("did not increase" in r.message for r in errors)
    reference = {r.stamp_ns: r for r in curve_squeal_reference.records if r.level == 1}
    # Every number published is the one the intact recording gives for that window: none is smoothed over.
    for record in analysis.records:
        if record.level == 1 and record.values.get("kind") == "window":
            assert record.stamp_ns in reference
            assert record.number("power [W]") == reference[record.stamp_ns].number("power [W]")


def test_offline_zero_publish_times_give_no_numbers(tmp_path):
    _copy_with_publish_times(ROOT / "bags" / "curve_squeal", tmp_path / "zero", lambda index, publish_ns: 0)
    analysis = analyse_recording(tmp_path / "zero")
    assert analysis.summary.levels.get(1, 0) == 0
    assert all(r.level == 2 for r in analysis.records)


# -- 4: sequence numbers belong to a publisher ---------------------------------------------------------------
def test_two_interleaved_publishers_are_an_error_not_losses():
    pipeline = MonitorPipeline()
    n = 40
    samples = tone(n * CHUNK)
    times = exact_times(n, interval_ns=CHUNK_NS // 2)  # each publisher at its own 20 ms pace, interleaved
    publishers = [b"A" if k % 2 == 0 else b"B" for k in range(n)]
    sequences = [1000 + k // 2 if k % 2 == 0 else 17 + k // 2 for k in range(n)]
    results = [r for _, r in feed_at(pipeline, samples, times, publisher=publishers, sequence_number=sequences)]
    assert pipeline.counters.chunks_lost == 0
    assert results and all(r.level == Level.ERROR and not r.publishable for r in results[1:])
    assert any("several publishers on vibration" in r.message for r in results)
    # B falls silent: A alone is a good stream again.
    later = exact_times(30, start_ns=times[-1] + 2 * 10**9)
    tail = [r for _, r in feed_at(pipeline, tone(30 * CHUNK, seed=1), later, publisher=[b"A"] * 30,
                                  sequence_number=list(range(1020, 1050)))]
    assert tail[-1].publishable and pipeline.counters.chunks_lost == 0


def test_sequence_numbers_are_tracked_per_publisher():
    pipeline = MonitorPipeline()
    feed_at(pipeline, tone(5 * CHUNK), exact_times(5), publisher=[b"A"] * 5, sequence_number=[1, 2, 3, 4, 5])
    # A stops; B takes over with its own numbering: a change of source, not 59 000 lost chunks.
    results = feed_at(pipeline, tone(5 * CHUNK), exact_times(5, start_ns=T0 + 3 * 10**9), publisher=[b"B"] * 5,
                      sequence_number=[60000, 60001, 60002, 60004, 60005])
    assert pipeline.counters.chunks_lost == 1  # the one B really skipped
    assert [r.message for _, r in results if r.kind == "stream"] == ["publisher changed: stream restarted",
                                                                    "1 chunk(s) lost in transport: stream restarted"]


# -- 8: plausibility; gaps and losses are errors ---------------------------------------------------------------
def test_samples_beyond_the_sensor_range_are_rejected():
    pipeline = MonitorPipeline()
    samples = np.full(12 * CHUNK, 3.0e38, np.float32) * np.sign(tone(12 * CHUNK))
    results = [r for _, r in feed_at(pipeline, samples, exact_times(12))]
    assert results and all(r.level == Level.ERROR and not r.publishable for r in results)
    assert "sensor_range" in results[0].message


def test_an_implausibly_small_tone_is_an_error_not_a_number():
    pipeline = MonitorPipeline()
    results = [r for _, r in feed_at(pipeline, tone(12 * CHUNK, amplitude=1e-30, noise=1e-33), exact_times(12))]
    assert results and not any(r.publishable for r in results)
    assert any(r.level == Level.ERROR and "displacement" in r.message for r in results)


def test_a_gap_is_an_error():
    pipeline = MonitorPipeline()
    times = exact_times(10) + exact_times(10, start_ns=T0 + 10 * CHUNK_NS + 100_000_000)
    results = [r for _, r in feed_at(pipeline, tone(20 * CHUNK), times)]
    (gap,) = [r for r in results if "gap of" in r.message]
    assert gap.level == Level.ERROR


def test_a_lost_chunk_is_an_error():
    pipeline = MonitorPipeline()
    results = [r for _, r in feed_at(pipeline, tone(20 * CHUNK), exact_times(20),
                                     sequence_number=[k if k < 10 else k + 1 for k in range(20)])]
    (lost,) = [r for r in results if "lost in transport" in r.message]
    assert lost.level == Level.ERROR


# -- 7: per-parameter requests (ros2 param load) resolved against held values --------------------------------
CURRENT = MonitorConfig().to_parameters()


@pytest.mark.parametrize("order", [("damper.static_friction_coefficient", "damper.dynamic_friction_coefficient"),
                                   ("damper.dynamic_friction_coefficient", "damper.static_friction_coefficient")])
def test_a_consistent_pair_ends_applied_in_either_order(order):
    file = {"damper.static_friction_coefficient": 0.3, "damper.dynamic_friction_coefficient": 0.2}
    current, held = dict(CURRENT), {}
    for name in order:
        decision = resolve_changes(current, held, {name: file[name]})
        current.update(decision.apply)
        held = decision.held
    assert {name: current[name] for name in file} == file and not held
    MonitorConfig.from_parameters(current)


def test_a_lone_inconsistent_value_is_refused_and_held_not_applied():
    decision = resolve_changes(CURRENT, {}, {"damper.static_friction_coefficient": 0.3})
    assert not decision.apply and decision.refused
    assert "must not exceed damper.static_friction_coefficient" in decision.refused
    assert decision.held == {"damper.static_friction_coefficient": 0.3}


def test_a_value_bad_on_its_own_is_refused_and_not_held():
    decision = resolve_changes(CURRENT, {}, {"damper.mass": -1.0})
    assert decision.refused and not decision.held and not decision.apply


def test_four_good_one_bad_applies_the_four():
    file = {"damper.mass": 3.0, "damper.normal_force": 900.0, "hop": 1024, "damper.damping_ratio": 0.02,
            "damper.natural_frequency": -5.0}
    current, held, refused = dict(CURRENT), {}, []
    for name, value in file.items():
        decision = resolve_changes(current, held, {name: value})
        current.update(decision.apply)
        held = decision.held
        refused += [name] if decision.refused else []
    assert refused == ["damper.natural_frequency"]
    assert all(current[name] == value for name, value in file.items() if name != "damper.natural_frequency")
    assert current["damper.natural_frequency"] == CURRENT["damper.natural_frequency"]
    MonitorConfig.from_parameters(current)


def test_without_publisher_ids_sequence_continuity_tells_publishers_apart():
    # rclpy's message info has no publisher GID: two publishers are told apart by their sequence numbers.
    for offset in (983, 0):  # far apart (17 and 1000), and two publishers started together
        pipeline = MonitorPipeline()
        n = 40
        sequences = [1000 + k // 2 if k % 2 == 0 else 1000 - offset + k // 2 for k in range(n)]
        results = [r for _, r in feed_at(pipeline, tone(n * CHUNK), exact_times(n, interval_ns=CHUNK_NS // 2),
                                         sequence_number=sequences)]
        assert pipeline.counters.chunks_lost == 0, offset
        assert any("several publishers on vibration" in r.message for r in results)
        assert not any(r.publishable for r in results)
