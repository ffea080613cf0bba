"""Every bundled recording through the monitor, offline and live: squeal intervals and estimates vs ground truth."""

from __future__ import annotations

import csv
import re

import pytest

from frictiondamper_ros.analysis import analyse_recording, read_diagnostics
from frictiondamper_ros.monitor import MonitorConfig, load_parameter_file
from frictiondamper_ros.ros.live_replay import replay_live

from replay_checks import (
    BAGS,
    ROOT,
    check_estimates,
    check_intervals,
    chunks_missed_at_start,
    load_truth,
    offline_records,
    on_recording_clock,
)

CONFIG_FILE = ROOT / "config" / "squeal_monitor.yaml"


@pytest.mark.parametrize("name", BAGS)
def test_offline_analysis_matches_ground_truth(name, tmp_path):
    config = MonitorConfig()
    analysis = analyse_recording(ROOT / "bags" / name, config, output=tmp_path / "out",
                                 csv_path=tmp_path / "summary.csv")
    summary = analysis.summary
    records = read_diagnostics(tmp_path / "out")
    assert list(analysis.records) == records  # what it returns is what it wrote
    truth = load_truth(ROOT / "bags" / name)
    check_intervals(records, truth, config)
    checked = check_estimates(records, truth, config)
    assert (checked > 20) == bool(truth.intervals()), checked  # the squeal bags are really checked
    assert len(summary.intervals) == len(truth.intervals())
    with open(tmp_path / "summary.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == len(records)
    assert sum(row["level"] == "WARN" for row in rows) == summary.levels.get(1, 0)


def test_offline_analysis_reports_the_dropout_as_a_gap():
    analysis = analyse_recording(ROOT / "bags" / "two_modes_drift")  # no output bag: the summary alone
    assert analysis.summary.gaps == 1 and analysis.output is None


@pytest.mark.slow
@pytest.mark.ros
@pytest.mark.parametrize("name", BAGS)
def test_dds_replay_into_the_node_matches_ground_truth(name, tmp_path):
    # The node as users run it (its own process, the bundled parameter file), the bag played over loopback DDS at
    # the recorded pace, the outputs recorded. The node times the chunks as they arrive, so the timing tolerances
    # are those of a loaded CI machine: gap tolerance 0.15 s (scheduling hiccups are not dropouts, while the
    # recordings' real dropout, 0.2 s, still is one) and timing jitter 20 ms (with the default 4 ms, a chunk 8.1 ms
    # late, seen 1 in 4 runs with both CPUs busy beside the test, was a timing error that broke a squeal interval).
    config = MonitorConfig.from_parameters({**load_parameter_file(CONFIG_FILE), "gap_tolerance": 0.15,
                                            "timing_jitter": 0.02})
    live = replay_live(ROOT / "bags" / name, tmp_path / "out", CONFIG_FILE,
                       node_arguments=["-p", "gap_tolerance:=0.15", "-p", "timing_jitter:=0.02"])
    assert live.node_returncode == 0
    truth = load_truth(ROOT / "bags" / name)
    assert live.messages_published == truth.chunk_end_ns.size
    live_records = read_diagnostics(tmp_path / "out")
    # The node may miss the first chunk(s) while its subscription still matches the player (best effort): its
    # windows then start later, and the offline reference leaves the same chunks out.
    missed = chunks_missed_at_start(live_records)
    assert 0 <= missed <= 5, missed
    offline = offline_records(ROOT / "bags" / name, config, skip_chunks=missed)
    records = on_recording_clock(live_records, truth, offline)
    windows = [r for r in records if r.values.get("kind") == "window"]
    # Same chunks, same pipeline: until the live stream first restarts (a scheduling hiccup taken for a gap, which
    # shifts the windows after it), every live window is bit-identical to the offline one ending at the same chunk.
    unbroken = [r for r in windows if r.values["stream_restarts"] == "0" and r.values["gaps"] == "0"]
    assert unbroken
    assert all(r.values.get("matches_offline") == "true" for r in unbroken)
    check_intervals(records, truth, config)
    checked = check_estimates(records, truth, config)
    assert (checked > 20) == bool(truth.intervals()), checked


@pytest.mark.ros
def test_dds_replay_into_an_output_that_cannot_be_written_stops_the_node(tmp_path, node_processes):
    from frictiondamper_ros.bag.writer import BagWriterError

    output = tmp_path / "a_file"
    output.write_text("")
    with pytest.raises(BagWriterError, match=rf"^{re.escape(str(output))}: exists and is not a directory$"):
        replay_live(ROOT / "bags" / "curve_squeal", output, CONFIG_FILE)
    assert len(node_processes) == 1 and node_processes[0].poll() is not None


@pytest.mark.ros
def test_dds_replay_with_a_failing_recorder_stops_the_node_and_shuts_rclpy_down(tmp_path, node_processes,
                                                                                failing_recorder):
    nodes = failing_recorder
    with pytest.raises(RuntimeError, match=r"^no recorder today$"):
        replay_live(ROOT / "bags" / "curve_squeal", tmp_path / "out", CONFIG_FILE)
    assert len(node_processes) == 1 and node_processes[0].poll() is not None
    (node,) = nodes
    assert not node.context.ok()  # the node destroyed, its context shut down


def test_a_node_that_missed_the_first_chunks_is_compared_with_the_same_chunks_offline():
    # As a live node that subscribed late: chunks from the second on, with the player's sequence numbers (one chunk
    # is half a hop: the windows end at other chunks than the whole recording's).
    from frictiondamper_ros.analysis import vibration_chunks
    from frictiondamper_ros.analysis.diagnostics import record_of
    from frictiondamper_ros.monitor import MonitorPipeline

    bag, config = ROOT / "bags" / "curve_squeal", MonitorConfig()
    pipeline = MonitorPipeline(config)
    late = []
    for sequence, chunk in enumerate(vibration_chunks(bag), start=1):
        if sequence > 1:
            late += [record_of(r) for r in pipeline.process_chunk(*chunk, sequence_number=sequence)]
    assert chunks_missed_at_start(late) == 1
    reference = offline_records(bag, config, skip_chunks=1)
    matched = on_recording_clock(late, load_truth(bag), reference)
    windows = [r for r in matched if r.values.get("kind") == "window"]
    assert len(windows) > 100 and all(r.values.get("matches_offline") == "true" for r in windows)
    # Compared with the whole recording instead, no window has a twin: the windows end at other chunks.
    unmatched = on_recording_clock(late, load_truth(bag), offline_records(bag, config))
    assert not any(r.values.get("matches_offline") == "true" for r in unmatched)


@pytest.mark.parametrize("name", [*BAGS, "closed_loop"])
def test_every_bundled_recording_carries_the_monitor_parameters_it_needs(name):
    # bags/closed_loop is a 25.6 kHz recording while the defaults are 51.2 kHz: analyse must not need --config.
    from frictiondamper_ros.bag.reader import BagReader
    from frictiondamper_ros.monitor.recorded_parameters import RecordedParameters

    bag = ROOT / "bags" / name
    with BagReader(bag) as reader:
        recorded = RecordedParameters.from_custom_data(reader.custom_data)
    assert recorded is not None
    scenario = (bag / "scenario.yaml").read_text()
    assert f"sample_rate: {recorded.config().sample_rate}" in scenario
    analysis = analyse_recording(bag)
    assert analysis.parameters_recorded and analysis.config.sample_rate == recorded.config().sample_rate
    assert analysis.summary.levels.get(2, 0) < analysis.summary.windows / 2  # mostly analysed, not rejected
