"""Offline analysis refuses what it cannot analyse, says damage, and leaves outputs complete or absent."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

from frictiondamper_ros.analysis import (
    NothingToAnalyseError,
    NoVibrationTopicError,
    analyse_recording,
    partial_reason,
)
from frictiondamper_ros.bag import cdr
from frictiondamper_ros.bag.reader import BagError, BagReader
from frictiondamper_ros.bag.writer import BagWriter

ROOT = Path(__file__).resolve().parents[1]
SQUEAL = ROOT / "bags" / "curve_squeal"
T0 = 1_772_439_300_000_000_000


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "frictiondamper_ros.cli.main", *args], capture_output=True,
                          text=True, timeout=120)


def flip_bit_in_chunk(bag: Path, which: int) -> None:
    """One flipped bit in the compressed records of chunk ``which`` of the bag's file (its summary intact)."""
    (path,) = bag.glob("*.mcap")
    with open(path, "rb") as stream:
        chunk = make_reader(stream).get_summary().chunk_indexes[which]
    data = bytearray(path.read_bytes())
    data[chunk.chunk_start_offset + chunk.chunk_length - 20] ^= 0x10
    path.write_bytes(bytes(data))


@pytest.fixture
def damaged(tmp_path) -> Path:
    """curve_squeal with one flipped bit in its second (last) chunk."""
    bag = tmp_path / "damaged"
    shutil.copytree(SQUEAL, bag)
    flip_bit_in_chunk(bag, 1)
    return bag


def test_a_damaged_recording_is_an_error_without_recover(damaged, tmp_path):
    out, table = tmp_path / "out", tmp_path / "out.csv"
    done = run_cli("analyse", str(damaged), "-o", str(out), "--csv", str(table))
    assert done.returncode == 1
    assert "corrupted chunk" in done.stderr and "--recover" in done.stderr and "recover=True" not in done.stderr
    # It failed midway (the first chunk was analysed): no output bag, no CSV, not even a directory.
    assert not out.exists() and not table.exists() and not list(tmp_path.glob(".*"))


def test_recover_gives_a_partial_analysis_said_everywhere(damaged, tmp_path):
    out = tmp_path / "out"
    done = run_cli("analyse", str(damaged), "--recover", "-o", str(out))
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("PARTIAL recording (salvaged ") and "corrupted chunk" in done.stdout
    assert "corrupted chunk" in done.stderr  # the reader's warning
    (summary,) = json.loads(run_cli("analyse", str(damaged), "--recover", "--json").stdout)
    assert summary["partial"] is True and "lost" in summary["salvage"]
    reason = partial_reason(out)
    assert reason is not None and "corrupted chunk" in reason
    assert BagReader(out).custom_data["frictiondamper.partial"] == "true"
    # report refuses the partial output unless told, and says so when told.
    refused = run_cli("report", str(out), "--out", str(tmp_path / "report"), "--csv-only")
    assert refused.returncode == 2 and "partial" in refused.stderr and not (tmp_path / "report").exists()
    told = run_cli("report", str(out), "--out", str(tmp_path / "report"), "--csv-only", "--partial")
    assert told.returncode == 0 and told.stdout.startswith("PARTIAL analysis")
    # A whole recording's analysis is not partial.
    whole = analyse_recording(SQUEAL, output=tmp_path / "whole")
    assert not whole.partial and partial_reason(tmp_path / "whole") is None
    assert not whole.format().startswith("PARTIAL")


def test_a_failed_rerun_keeps_the_earlier_output_and_a_good_one_replaces_it(damaged, tmp_path):
    out = tmp_path / "out"
    analyse_recording(SQUEAL, output=out)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    with pytest.raises(BagError, match="corrupted chunk"):
        analyse_recording(damaged, output=out, overwrite=True)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    partial = analyse_recording(damaged, output=out, overwrite=True, recover=True)
    assert partial.partial and partial_reason(out) is not None


def small_bag(path: Path, topics: dict[str, str], vibration_chunks: int = 0) -> Path:
    with BagWriter(path) as bag:
        for name, type_name in topics.items():
            bag.add_topic(name, type_name)
        for i in range(vibration_chunks):
            samples = np.random.default_rng(i).standard_normal(1024).astype(np.float32)
            bag.write("/vibration", cdr.float32_multi_array(samples, "samples"), T0 + i * 20_000_000)
    return path


def test_no_vibration_topic_is_exit_2_naming_the_topics(tmp_path):
    bag = small_bag(tmp_path / "other", {"/speed": "std_msgs/msg/Float64", "/flag": "std_msgs/msg/Bool"})
    with pytest.raises(NoVibrationTopicError) as caught:
        analyse_recording(bag, output=tmp_path / "out")
    assert caught.value.topics == {"/speed": "std_msgs/msg/Float64", "/flag": "std_msgs/msg/Bool"}
    done = run_cli("analyse", str(bag), "-o", str(tmp_path / "out"))
    assert done.returncode == 2
    assert "no topic /vibration" in done.stderr and "/speed (std_msgs/msg/Float64), /flag" in done.stderr
    assert not (tmp_path / "out").exists()


def test_zero_messages_or_nothing_salvaged_is_an_error_with_no_output(tmp_path):
    empty = small_bag(tmp_path / "empty", {"/vibration": "std_msgs/msg/Float32MultiArray"})
    done = run_cli("analyse", str(empty), "-o", str(tmp_path / "out"))
    assert done.returncode == 1 and "no messages on /vibration" in done.stderr
    assert not (tmp_path / "out").exists()
    # One chunk, damaged: --recover salvages none of it.
    lost = small_bag(tmp_path / "lost", {"/vibration": "std_msgs/msg/Float32MultiArray"}, vibration_chunks=20)
    flip_bit_in_chunk(lost, 0)
    with pytest.raises(NothingToAnalyseError, match="nothing on /vibration salvaged"):
        analyse_recording(lost, output=tmp_path / "out", recover=True)
    done = run_cli("analyse", str(lost), "--recover", "-o", str(tmp_path / "out"))
    assert done.returncode == 1 and "nothing on /vibration salvaged" in done.stderr
    assert not (tmp_path / "out").exists()


def test_the_existing_output_error_names_the_flag(tmp_path):
    analyse_recording(SQUEAL, output=tmp_path / "out")
    done = run_cli("analyse", str(SQUEAL), "-o", str(tmp_path / "out"))
    assert done.returncode == 2 and "a bag already exists there (--overwrite replaces it)" in done.stderr
    assert "overwrite=True" not in done.stderr
