"""The periodic status (monitor.status): one summary per period, the worst level, and silence as an ERROR."""

from __future__ import annotations

import numpy as np
import pytest

from frictiondamper_ros.analysis import analyse_recording
from frictiondamper_ros.bag.cdr import decode_diagnostic_array
from frictiondamper_ros.bag.reader import BagReader
from frictiondamper_ros.monitor import Level, MonitorConfig, MonitorPipeline
from frictiondamper_ros.monitor.status import PeriodicStatus

from pipeline_samples import squeal_results

SECOND = 1_000_000_000
BAGS = __import__("pathlib").Path(__file__).resolve().parents[1] / "bags"


def _values(status) -> dict[str, str]:
    return dict(status.values)


def test_a_period_of_squeal_reports_warn_with_the_latest_numbers():
    results = [r for r in squeal_results() if r.kind == "window"]
    status = PeriodicStatus(0)
    for result in results:
        status.add(result, SECOND // 2)
    summary = status.close_period(SECOND)
    latest = [r for r in results if r.publishable][-1]
    assert summary.level == Level.WARN
    values = _values(summary)
    assert float(values["power [W]"]) == pytest.approx(latest.prediction.power, rel=1e-8)
    assert float(values["frequency [Hz]"]) == pytest.approx(latest.tone.frequency, rel=1e-8)
    assert int(values["windows_warn"]) == sum(r.level == Level.WARN for r in results)
    assert "squeal" in summary.message and f"{len(results)} windows" in summary.message


def test_the_worst_level_of_the_period_wins_and_the_next_period_starts_clean():
    results = squeal_results()  # the last one is a rejected chunk (ERROR)
    status = PeriodicStatus(0)
    for result in results:
        status.add(result, SECOND // 2)
    first = status.close_period(SECOND)
    assert first.level == Level.ERROR and results[-1].message in first.message
    status.add(results[-2], SECOND + 1)
    assert status.close_period(2 * SECOND).level == results[-2].level


def test_silence_is_an_error_that_says_for_how_long():
    status = PeriodicStatus(0)
    status.add(squeal_results()[0], SECOND // 4)
    status.close_period(SECOND)
    silent = status.close_period(3 * SECOND)
    assert silent.level == Level.ERROR
    assert silent.message == "no data for 2.8 s"  # since the last chunk, at 0.25 s
    assert PeriodicStatus(0).close_period(SECOND).message == "no data for 1.0 s (none since the start)"  # never any


def test_minutes_of_silence_say_minutes():
    # A monitor that never received a chunk said "no data for 1.0 s" every period, for ever.
    never, after = PeriodicStatus(0), PeriodicStatus(0)
    after.add(squeal_results()[0], SECOND // 4)
    for period in range(1, 181):
        last_never, last_after = never.close_period(period * SECOND), after.close_period(period * SECOND)
    assert last_never.message == "no data for 180.0 s (none since the start)"
    assert last_after.message == "no data for 179.8 s"


def test_chunks_without_a_complete_window_are_not_silence():
    status = PeriodicStatus(0)
    status.note_data(SECOND // 2)
    summary = status.close_period(SECOND)
    assert summary.level == Level.OK and "no window" in summary.message


def test_offline_analysis_writes_one_status_per_second_of_recording(tmp_path):
    config = MonitorConfig()
    analysis = analyse_recording(BAGS / "curve_squeal", config, output=tmp_path / "out")
    with BagReader(tmp_path / "out") as reader:
        arrays = [decode_diagnostic_array(m.data) for m in reader.messages(topics=["/diagnostics"],
                                                                                deserialize=False)]
        windows = reader.topics["/squeal_monitor/windows"].message_count
    with BagReader(BAGS / "curve_squeal") as recording:
        chunk_times = [m.publish_time_ns for m in recording.messages(topics=["/vibration"], deserialize=False)]
    span, period = chunk_times[-1] - chunk_times[0], round(config.diagnostics_period * SECOND)
    # One status per full period of recording time (from the first chunk), plus the last, partial one.
    assert len(arrays) == span // period + (1 if span % period else 0)
    assert windows == len(analysis.records)
    assert all(len(a.statuses) == 1 and a.statuses[0].name == "squeal_monitor: squeal" for a in arrays)
    levels = [a.statuses[0].level for a in arrays]
    assert Level.WARN in levels  # the recording squeals for ~3 s
    stamps = [a.stamp_ns for a in arrays]
    assert np.allclose(np.diff(stamps)[:-1], config.diagnostics_period * SECOND)


def test_pipeline_configuration_carries_the_status_parameters():
    config = MonitorConfig.from_parameters({"hardware_id": "wheel 3", "diagnostics_period": 0.5})
    assert (config.hardware_id, config.diagnostics_period) == ("wheel 3", 0.5)
    with pytest.raises(ValueError, match="diagnostics_period"):
        MonitorConfig.from_parameters({"diagnostics_period": 0.0})
    MonitorPipeline(config)  # the pipeline accepts it
