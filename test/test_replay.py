"""Replay of every bundled recording through the monitor: squeal intervals and estimates against ground truth."""

from __future__ import annotations

import csv

import pytest

from frictiondamper_ros.monitor import MonitorConfig
from frictiondamper_ros.replay import read_diagnostics, replay_offline

from replay_checks import BAGS, ROOT, check_estimates, check_intervals, load_truth


@pytest.mark.parametrize("name", BAGS)
def test_offline_replay_matches_ground_truth(name, tmp_path):
    config = MonitorConfig()
    summary = replay_offline(ROOT / "bags" / name, tmp_path / "out", config, csv_path=tmp_path / "summary.csv")
    records = read_diagnostics(tmp_path / "out")
    truth = load_truth(ROOT / "bags" / name)
    check_intervals(records, truth, config)
    checked = check_estimates(records, truth, config)
    assert (checked > 20) == bool(truth.intervals()), checked  # the squeal bags are really checked
    assert len(summary.intervals) == len(truth.intervals())
    with open(tmp_path / "summary.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == len(records)
    assert sum(row["level"] == "WARN" for row in rows) == summary.levels.get(1, 0)


def test_offline_replay_reports_the_dropout_as_a_gap(tmp_path):
    summary = replay_offline(ROOT / "bags" / "two_modes_drift", tmp_path / "out")
    assert summary.gaps == 1
