"""A split bag gives what the unsplit recording of the same messages gives: `info`, `analyse` (the offline replay
through the monitor, and the records it writes) and `calibrate`; any one of its files reads alone."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from frictiondamper_ros.bag.reader import BagReader
from frictiondamper_ros.bag.writer import BagWriter
from frictiondamper_ros.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
SQUEAL, CALIBRATION = ROOT / "bags" / "curve_squeal", ROOT / "bags" / "calibration"


def rewrite(source: Path, output: Path, **split) -> Path:
    """``source``'s messages, topics, custom_data and side files (scenario.yaml, monitor.yaml) written again by
    BagWriter, split as asked; the bag directory."""
    reader = BagReader(source)
    with BagWriter(output, custom_data=reader.custom_data or None, **split) as writer:
        for name, topic in reader.topics.items():
            writer.add_topic(name, topic.type_name, topic.offered_qos_profiles,
                             type_hash=topic.type_description_hash or None)
        for message in reader.messages(deserialize=False):
            writer.write(message.topic, message.data, message.log_time_ns, message.publish_time_ns)
    for side in source.glob("*.yaml"):
        if side.name != "metadata.yaml":
            shutil.copy(side, output / side.name)
    return output


def json_of(capsys, *args: str) -> tuple[int, object]:
    capsys.readouterr()
    status = main([*args, "--json"])
    return status, json.loads(capsys.readouterr().out)


def messages(bag: Path) -> list[tuple[str, int, int, bytes]]:
    return [(m.topic, m.log_time_ns, m.publish_time_ns, bytes(m.data))
            for m in BagReader(bag).messages(deserialize=False)]


@pytest.fixture(scope="module")
def squeal_both_ways(tmp_path_factory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("split")
    whole = rewrite(SQUEAL, folder / "whole")
    split = rewrite(SQUEAL, folder / "split", max_bagfile_duration_ns=2_000_000_000)
    return whole, split


def test_info_is_the_same_but_for_the_files(squeal_both_ways, capsys):
    whole, split = squeal_both_ways
    infos = [json_of(capsys, "info", str(bag)) for bag in (whole, split)]
    assert [status for status, _ in infos] == [0, 0]
    (_, one), (_, several) = infos
    assert len(one["files"]) == 1 and len(several["files"]) == 3  # 5.98 s in files of at most 2 s
    assert sum(f["message_count"] for f in several["files"]) == one["message_count"] == 2100
    assert several["files"][0]["start_time_ns"] == one["start_time_ns"]
    assert several["files"][-1]["end_time_ns"] == one["end_time_ns"]
    differ = {"path", "files", "size"}
    assert {k: v for k, v in several.items() if k not in differ} == {k: v for k, v in one.items() if k not in differ}
    assert messages(split) == messages(whole) == messages(SQUEAL)


def test_analyse_replays_a_split_bag_to_the_same_results_and_records(squeal_both_ways, tmp_path, capsys):
    whole, split = squeal_both_ways
    results = [json_of(capsys, "analyse", str(bag), "-o", str(tmp_path / bag.name)) for bag in (whole, split)]
    assert [status for status, _ in results] == [0, 0]
    (_, [one]), (_, [several]) = results
    paths = {"bag", "output"}
    assert {k: v for k, v in several.items() if k not in paths} == {k: v for k, v in one.items() if k not in paths}
    assert one["squeal"] > 0  # a replay that found something, not two empty ones
    assert messages(tmp_path / "split") == messages(tmp_path / "whole")


def test_calibrate_gives_the_same_parameters_from_a_bag_split_by_size(tmp_path, capsys):
    whole = rewrite(CALIBRATION, tmp_path / "whole")
    split = rewrite(CALIBRATION, tmp_path / "split", max_bagfile_size=200_000, chunk_size=65_536)
    assert len(BagReader(split).files) > 2
    config = str(CALIBRATION / "monitor.yaml")
    results = [json_of(capsys, "calibrate", str(bag), "--config", config) for bag in (whole, split)]
    assert [status for status, _ in results] == [0, 0]
    (_, one), (_, several) = results
    assert one.pop("bags") == [str(whole)] and several.pop("bags") == [str(split)]
    assert several == one and one["parameters"]


def test_each_file_of_a_split_bag_reads_alone_with_the_bag_custom_data(squeal_both_ways):
    _, split = squeal_both_ways
    bag_data = BagReader(split).custom_data
    assert bag_data  # the simulator's scenario and monitor entries
    alone = [BagReader(path) for path in BagReader(split).files]
    assert all(reader.custom_data == bag_data for reader in alone)
    assert [m for reader in alone for m in reader.messages(deserialize=False)] and sum(
        reader.message_count for reader in alone) == 2100
