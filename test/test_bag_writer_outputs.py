"""BagWriter: staged outputs (complete or absent), chunks bounded in log time, the existing-bag error."""

from __future__ import annotations

import pytest
from mcap.reader import make_reader

from frictiondamper_ros.bag import cdr
from frictiondamper_ros.bag.reader import BagReader
from frictiondamper_ros.bag.writer import BagExistsError, BagWriter

T0 = 1_772_439_300_000_000_000


def fail_midway(writer: BagWriter, count: int) -> None:
    with writer:
        write_values(writer, count)
        raise RuntimeError("input failed")


def write_values(writer: BagWriter, count: int, step_ns: int = 100_000_000) -> None:
    writer.add_topic("/x", "std_msgs/msg/Float64")
    for i in range(count):
        writer.write("/x", cdr.float64(float(i)), T0 + i * step_ns)


def test_a_staged_bag_has_its_name_only_once_complete(tmp_path):
    bag = tmp_path / "out"
    writer = BagWriter(bag, staged=True)
    write_values(writer, 5)
    assert sorted(p.name for p in bag.iterdir()) == [".out_0.mcap.partial"]  # no bag to find yet
    writer.close()
    assert sorted(p.name for p in bag.iterdir()) == ["metadata.yaml", "out_0.mcap"]
    assert BagReader(bag).message_count == 5


def test_a_failed_staged_run_leaves_nothing_and_an_existing_bag_untouched(tmp_path):
    bag = tmp_path / "out"
    with pytest.raises(RuntimeError, match="input failed"):
        fail_midway(BagWriter(bag, staged=True), 5)
    assert not bag.exists()
    with BagWriter(bag) as writer:
        write_values(writer, 3)
    before = {p.name: p.read_bytes() for p in bag.iterdir()}
    with pytest.raises(RuntimeError, match="input failed"):
        fail_midway(BagWriter(bag, staged=True, overwrite=True), 7)
    assert {p.name: p.read_bytes() for p in bag.iterdir()} == before
    with BagWriter(bag, staged=True, overwrite=True) as writer:
        write_values(writer, 7)
    assert BagReader(bag).message_count == 7 and sorted(p.name for p in bag.iterdir()) == [
        "metadata.yaml", "out_0.mcap"]


def test_chunks_end_by_log_time_as_well_as_by_size(tmp_path):
    bag = tmp_path / "timed"
    with BagWriter(bag, chunk_duration_ns=1_000_000_000) as writer:
        write_values(writer, 35)  # 3.5 s at 10 Hz, a few hundred bytes: one chunk by size alone
    with open(bag / "timed_0.mcap", "rb") as stream:
        chunks = make_reader(stream).get_summary().chunk_indexes
    assert len(chunks) == 4
    assert all(c.message_end_time - c.message_start_time <= 1_000_000_000 for c in chunks)
    with BagWriter(tmp_path / "quiet") as writer:
        write_values(writer, 3)
        # The first message is 0.2 s old at T0 + 0.2 s: not older than T0, so the chunk stays open; then it goes.
        assert not writer.end_chunk(older_than_ns=T0)
        assert writer.end_chunk(older_than_ns=T0 + 1) and not writer.end_chunk()
        assert (tmp_path / "quiet" / "quiet_0.mcap").stat().st_size > 200  # the chunk is in the file


def test_the_existing_bag_error_names_no_python_argument(tmp_path):
    with BagWriter(tmp_path / "bag") as writer:
        write_values(writer, 1)
    with pytest.raises(BagExistsError, match="a bag already exists there") as caught:
        BagWriter(tmp_path / "bag")
    assert "overwrite=True" not in str(caught.value)


def test_chunk_count_is_the_number_of_chunk_indexes_in_the_summary(tmp_path):
    """``chunk_count`` counts chunks ended by size, by log time and by ``end_chunk`` (what the writer's memory
    grows with), and the open chunk once ``close`` writes it."""
    from mcap.reader import make_reader

    from frictiondamper_ros.bag import cdr
    from frictiondamper_ros.bag.writer import BagWriter

    writer = BagWriter(tmp_path / "bag", chunk_size=4096, chunk_duration_ns=10)
    writer.add_topic("/v", "std_msgs/msg/Float64")
    for k in range(300):  # ~40-byte message records, all at one log time: 4 kB chunks end by size ...
        writer.write("/v", cdr.float64(float(k)), log_time_ns=1)
    for k in range(4):  # ... these by log time (each message 10 ns after the open chunk's first ends it) ...
        writer.write("/v", cdr.float64(float(k)), log_time_ns=100 + 10 * k)
    by_size_and_time = writer.chunk_count
    writer.write("/v", cdr.float64(0.0), log_time_ns=135)  # opens a chunk (130 ended the last) ...
    assert writer.end_chunk()  # ... that ends by hand
    ended = writer.chunk_count
    writer.write("/v", cdr.float64(0.0), log_time_ns=300)  # left open: close writes it
    writer.close()
    with open(writer.file_path, "rb") as stream:
        chunk_indexes = make_reader(stream).get_summary().chunk_indexes
    assert by_size_and_time >= 4  # at least 2 by size (300 x ~40 B > 8 kB) and 2 by log time
    assert ended == by_size_and_time + 1 == len(chunk_indexes) - 1
