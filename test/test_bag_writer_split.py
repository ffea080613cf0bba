"""BagWriter split by duration and by size (``ros2 bag record -d`` / ``-b``): complete files, every message once
and in order, metadata.yaml listing them, custom_data in every file, and what a killed writer leaves."""

from __future__ import annotations

import itertools
import shutil

import pytest
import yaml

from frictiondamper_ros.bag import cdr
from frictiondamper_ros.bag.reader import BagError, BagReader
from frictiondamper_ros.bag.writer import MIN_SPLIT_SIZE, BagWriter

T0 = 1_772_439_300_000_000_000
SECOND = 1_000_000_000
STEP = 100_000_000  # 10 Hz


def write_stream(writer: BagWriter, count: int, step_ns: int = STEP) -> list[tuple[str, int, int, bytes]]:
    """``count`` values on /x and a Boolean on /flag every ``step_ns``; what was written, in order."""
    writer.add_topic("/x", "std_msgs/msg/Float64")
    writer.add_topic("/flag", "std_msgs/msg/Bool")
    written = []
    for i in range(count):
        t = T0 + i * step_ns
        for topic, data in (("/x", cdr.float64(float(i))), ("/flag", cdr.boolean(i % 2 == 0))):
            writer.write(topic, data, t, t - 5)
            written.append((topic, t, t - 5, data))
    return written


def stored(bag, **options) -> list[tuple[str, int, int, bytes]]:
    return [(m.topic, m.log_time_ns, m.publish_time_ns, bytes(m.data))
            for m in BagReader(bag, **options).messages(deserialize=False)]


def test_a_duration_limit_gives_complete_files_holding_every_message_in_order(tmp_path):
    bag = tmp_path / "long"
    calls = []
    with BagWriter(bag, max_bagfile_duration_ns=SECOND, custom_data={"k": "v"},
                   before_split=lambda: calls.append(writer.file_name)) as writer:
        written = write_stream(writer, 35)  # 3.4 s of log time
    names = [f"long_{i}.mcap" for i in range(4)]
    assert sorted(p.name for p in bag.iterdir()) == sorted([*names, "metadata.yaml"])
    assert calls == names[:3]  # once per file closed early, before it closed
    assert stored(bag) == written
    # Each file on its own: complete (read through its summary, no recover), both topics, the bag's custom_data.
    per_file = []
    for name in names:
        reader = BagReader(bag / name)
        assert [info.reading for info in reader.file_info] == ["seeking"]
        assert set(reader.topics) == {"/x", "/flag"} and reader.custom_data == {"k": "v"}
        per_file.append(stored(bag / name))
    assert [m for file in per_file for m in file] == written
    # rosbag2's rule: a file spans at most the limit; the next opens with the first message more than it later.
    for previous, file in itertools.pairwise(per_file):
        assert previous[-1][1] - previous[0][1] <= SECOND < file[0][1] - previous[0][1]
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["relative_file_paths"] == names and info["message_count"] == len(written) == 70
    assert [f["path"] for f in info["files"]] == names
    assert [f["message_count"] for f in info["files"]] == [len(file) for file in per_file]
    assert [f["starting_time"]["nanoseconds_since_epoch"] for f in info["files"]] == [f[0][1] for f in per_file]
    assert [f["duration"]["nanoseconds"] for f in info["files"]] == [f[-1][1] - f[0][1] for f in per_file]
    assert info["duration"]["nanoseconds"] == written[-1][1] - T0


def test_a_size_limit_splits_once_a_file_holds_that_many_bytes(tmp_path):
    bag = tmp_path / "big"
    sizes_at_split = []  # the file on disk is what was written of it: finished chunks go straight to the OS
    with BagWriter(bag, max_bagfile_size=MIN_SPLIT_SIZE, chunk_size=256, compression="none",
                   before_split=lambda: sizes_at_split.append(writer.file_path.stat().st_size)) as writer:
        written = write_stream(writer, 40)
    assert len(BagReader(bag).files) == len(sizes_at_split) + 1 > 2
    assert stored(bag) == written
    assert all(size >= MIN_SPLIT_SIZE for size in sizes_at_split)


def test_the_unsplit_default_is_one_file_as_before(tmp_path):
    with BagWriter(tmp_path / "one") as writer:
        write_stream(writer, 35)
    assert sorted(p.name for p in (tmp_path / "one").iterdir()) == ["metadata.yaml", "one_0.mcap"]


def test_a_killed_writer_leaves_every_closed_file_intact(tmp_path):
    bag = tmp_path / "killed"
    writer = BagWriter(bag, max_bagfile_duration_ns=SECOND, chunk_duration_ns=SECOND // 2)
    written = write_stream(writer, 40)  # the last file 3.3-3.9 s: one chunk ended, 3.9 s in the open one
    writer.abort()  # as a SIGKILL leaves it: the last file without summary, its open chunk lost
    names = [f"killed_{i}.mcap" for i in range(4)]
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["relative_file_paths"] == names  # written at each split: the open file is listed too
    closed = [m for name in names[:3] for m in stored(bag / name)]  # no recover needed
    assert closed == written[:len(closed)]
    with pytest.raises(BagError, match=r"killed_3\.mcap"):
        list(BagReader(bag).messages())
    recovered = stored(bag, recover=True)
    assert recovered == written[:len(recovered)] and len(recovered) > len(closed)  # the last file's ended chunks
    assert written[-1][1] - recovered[-1][1] <= SECOND // 2  # what was lost: the chunk being filled

    cut = tmp_path / "cut"
    shutil.copytree(bag, cut)
    last = cut / names[-1]
    last.write_bytes(last.read_bytes()[: last.stat().st_size // 2])
    assert [m for name in names[:3] for m in stored(cut / name)] == closed
    assert stored(cut, recover=True)[: len(closed)] == closed


@pytest.mark.parametrize(("options", "message"), [
    ({"max_bagfile_size": MIN_SPLIT_SIZE - 1}, r"max_bagfile_size must be 0 \(no split\) or >= 1024 bytes"),
    ({"max_bagfile_size": -1}, "max_bagfile_size must be"),
    ({"max_bagfile_duration_ns": -1}, "max_bagfile_duration_ns must be"),
    ({"max_bagfile_duration_ns": SECOND, "staged": True}, "a staged bag is not split"),
])
def test_bad_split_limits_are_refused_before_anything_is_written(tmp_path, options, message):
    with pytest.raises(ValueError, match=message):
        BagWriter(tmp_path / "bad", **options)
    assert not (tmp_path / "bad").exists()
