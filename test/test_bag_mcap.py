"""Reading any valid MCAP file right (every `mcap` Writer option), and every damaged one loudly."""

from __future__ import annotations

import itertools
import json
import logging
import random
import subprocess
import sys
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap.writer import CompressionType, IndexType, Writer

from frictiondamper_ros.bag.reader import BagError, BagReader

T0 = 1_772_439_300_000_000_000
FLOAT64 = b"float64 data\n"

#: The Writer options that change the file's layout. Compression only matters when chunked.
LAYOUTS = [
    dict(use_chunking=chunked, compression=compression, repeat_channels=channels, repeat_schemas=schemas,
         use_statistics=statistics, use_summary_offsets=offsets, index_types=index)
    for chunked, compression in [(False, CompressionType.NONE), (True, CompressionType.NONE),
                                 (True, CompressionType.ZSTD), (True, CompressionType.LZ4)]
    for channels, schemas, statistics, offsets in itertools.product([True, False], repeat=4)
    for index in [IndexType.ALL, IndexType.NONE, IndexType.CHUNK, IndexType.MESSAGE]
]


def layout_id(options: dict) -> str:
    return ",".join(f"{key}={getattr(value, 'name', value)}" for key, value in options.items())


def write_mcap(path: Path, options: dict, *, topics=("/vibration", "relative", "/x"), count: int = 90,
               shuffled: bool = True, chunk_size: int = 600) -> list[tuple[str, int, int, bytes]]:
    """An MCAP file written with the given Writer options; messages out of log-time order in the file when
    ``shuffled`` (with chunks overlapping in time). Returns (topic, log time, publish time, data) in file order."""
    order = list(range(count))
    if shuffled:
        random.Random(5).shuffle(order)
    written = []
    with open(path, "wb") as stream:
        writer = Writer(stream, chunk_size=chunk_size, **options)
        writer.start(profile="ros2", library="test")
        schema = writer.register_schema("std_msgs/msg/Float64", "ros2msg", FLOAT64)
        ids = {topic: writer.register_channel(topic, "cdr", schema, {"offered_qos_profiles": ""}) for topic in topics}
        writer.register_channel("/silent", "cdr", schema, {})  # a topic without messages
        for i in order:
            topic = topics[i % len(topics)]
            log_time = T0 + 1000 * (i // 2)  # ties: two messages per timestamp
            data = b"\x00\x01\x00\x00" + i.to_bytes(8, "little")
            writer.add_message(ids[topic], log_time, data, log_time - 7)
            written.append((topic, log_time, log_time - 7, data))
        writer.finish()
    return written


def expected_order(written):
    return sorted(written, key=lambda m: m[1])  # stable: ties in file order


def read_back(reader: BagReader, **kwargs):
    return [(m.topic, m.log_time_ns, m.publish_time_ns, bytes(m.data))
            for m in reader.messages(deserialize=False, **kwargs)]


@pytest.mark.parametrize("chunking", ["unchunked", "chunked-none", "chunked-zstd", "chunked-lz4"])
def test_every_writer_layout_reads_back_exactly(tmp_path, chunking):
    wrong = []
    layouts = [o for o in LAYOUTS if ("chunked-" + o["compression"].name.lower() if o["use_chunking"]
                                      else "unchunked") == chunking]
    for number, options in enumerate(layouts):
        path = tmp_path / f"{number}.mcap"
        written = write_mcap(path, options)
        for recover in (False, True):
            check_layout(BagReader(path, recover=recover), written, f"{layout_id(options)}, recover={recover}",
                         wrong)
    assert not wrong, f"{len(wrong)} of {2 * len(layouts)} layout readings wrong:\n" + "\n".join(wrong)


def check_layout(reader: BagReader, written, name: str, wrong: list[str]) -> None:
    """Append to ``wrong`` what ``reader`` reads otherwise than ``written`` (as write_mcap wrote it)."""
    got = {
        "topics": {topic: (info.type_name, info.message_count) for topic, info in reader.topics.items()},
        "count": reader.message_count, "start": reader.start_time_ns, "end": reader.end_time_ns,
        "messages": read_back(reader),
        "relative": read_back(reader, topics="relative"),
        "window": read_back(reader, topics=["/x", "vibration"], start=T0 + 10_000, end=T0 + 30_000),
    }
    want = {
        "topics": {"/vibration": ("std_msgs/msg/Float64", 30), "relative": ("std_msgs/msg/Float64", 30),
                   "/x": ("std_msgs/msg/Float64", 30), "/silent": ("std_msgs/msg/Float64", 0)},
        "count": 90, "start": T0, "end": T0 + 44_000,
        "messages": expected_order(written),
        "relative": [m for m in expected_order(written) if m[0] == "relative"],
        "window": [m for m in expected_order(written)
                   if m[0] in ("/x", "/vibration") and T0 + 10_000 <= m[1] < T0 + 30_000],
    }
    bad = [key for key in want if got[key] != want[key]]
    if bad or reader.damage:
        wrong.append(f"{name}: {', '.join(bad)} {reader.damaged}")


def test_topic_filter_matches_names_as_written(tmp_path):
    # Both spellings stored: each filter gets exactly its own; only one stored: either spelling finds it.
    path = tmp_path / "both.mcap"
    written = write_mcap(path, LAYOUTS[0] | {"use_chunking": True}, topics=("example", "/example", "AAA"))
    reader = BagReader(path)
    assert set(reader.topics) == {"example", "/example", "AAA", "/silent"}
    for name, stored in [("example", "example"), ("/example", "/example"), ("AAA", "AAA"), ("/AAA", "AAA"),
                         ("silent", "/silent")]:
        assert read_back(reader, topics=name) == [m for m in expected_order(written) if m[0] == stored], name
    assert read_back(reader, topics="nothing") == []


# -- damage ---------------------------------------------------------------------------------------------------------

def chunked_file(path: Path) -> list:
    return write_mcap(path, LAYOUTS[0] | {"use_chunking": True, "compression": CompressionType.ZSTD},
                      count=400, shuffled=False, chunk_size=2000)


def chunk_messages(path: Path, index) -> set[tuple[int, bytes]]:
    """(log time, data) of the messages in the chunk at ``index``, read with the mcap library."""
    from mcap.data_stream import ReadDataStream
    from mcap.records import Chunk, Message
    from mcap.stream_reader import breakup_chunk

    with open(path, "rb") as stream:
        stream.seek(index.chunk_start_offset + 9)
        chunk = Chunk.read(ReadDataStream(stream))
    return {(r.log_time, r.data) for r in breakup_chunk(chunk) if isinstance(r, Message)}


def flip_bit_in_chunk(path: Path, out: Path, which: int):
    with open(path, "rb") as stream:
        chunks = make_reader(stream).get_summary().chunk_indexes
    victim = chunks[which]
    data = bytearray(path.read_bytes())
    data[victim.chunk_start_offset + victim.chunk_length - 20] ^= 0x10  # in the compressed records
    out.write_bytes(bytes(data))
    return victim, len(chunks)


def test_recover_reports_a_damaged_chunk_of_a_file_with_intact_footer(tmp_path, caplog):
    written = chunked_file(tmp_path / "clean.mcap")
    broken = tmp_path / "broken.mcap"
    victim, _ = flip_bit_in_chunk(tmp_path / "clean.mcap", broken, 3)
    with caplog.at_level(logging.WARNING):
        reader = BagReader(broken, recover=True)
        read = read_back(reader)
    lost = [m for m in written if (m[1], m[3]) in chunk_messages(tmp_path / "clean.mcap", victim)]
    assert read == [m for m in expected_order(written) if m not in lost]
    (damage,) = reader.damage
    assert damage.file == broken and damage.kind == "corrupted chunk"
    assert (damage.start_time_ns, damage.end_time_ns) == (victim.message_start_time, victim.message_end_time)
    assert damage.messages_lost == len(lost)
    assert any("broken.mcap" in r.message and "corrupted chunk" in r.message for r in caplog.records)
    salvage = reader.salvage
    assert salvage is not None and salvage.messages_read == len(read) and salvage.messages_lost == len(lost)
    assert salvage.damage == (damage,) and f"{len(lost)} lost" in str(salvage)
    assert reader.message_count == len(read)
    # Without recover, the damage is an error when met; the record is kept.
    strict = BagReader(broken)
    with pytest.raises(BagError, match=rf"broken\.mcap: corrupted chunk at byte {victim.chunk_start_offset}"):
        read_back(strict)
    assert [d.offset for d in strict.damage] == [victim.chunk_start_offset]
    assert BagReader(tmp_path / "clean.mcap", recover=True).salvage is None


def test_a_damaged_file_without_summary_is_refused_or_salvaged(tmp_path, caplog):
    # No summary: the scan on open meets the damaged chunk; its message index tells how many are lost.
    clean = tmp_path / "clean.mcap"
    written = write_mcap(clean, LAYOUTS[0] | {"use_chunking": True, "use_summary_offsets": False}, count=400,
                         shuffled=False, chunk_size=2000)
    with open(clean, "rb") as stream:
        victim = make_reader(stream).get_summary().chunk_indexes[2]
    data = bytearray(clean.read_bytes())
    data[victim.chunk_start_offset + victim.chunk_length - 20] ^= 0x10
    footer = len(data) - 8 - 29  # the footer record (opcode 0x02, 20 bytes) before the closing magic
    assert data[footer] == 0x02
    data[footer + 9:footer + 17] = bytes(8)  # summary_start = 0: "no summary section"
    broken = tmp_path / "nosummary.mcap"
    broken.write_bytes(bytes(data))
    with pytest.raises(BagError, match=r"nosummary\.mcap: corrupted chunk at byte \d+ .*readable with recover"):
        BagReader(broken)
    reader = BagReader(broken, recover=True)
    (damage,) = reader.damage
    lost = chunk_messages(clean, victim)
    assert damage.messages_lost == len(lost) and damage.offset == victim.chunk_start_offset
    assert read_back(reader) == [m for m in expected_order(written) if (m[1], m[3]) not in lost]
    assert reader.salvage.messages_lost == len(lost)


def test_recover_goes_on_at_the_next_indexed_chunk(tmp_path):
    # A chunk whose record length is damaged stops a sequential reading; the summary's chunk index goes on.
    clean = tmp_path / "clean.mcap"
    written = chunked_file(clean)
    with open(clean, "rb") as stream:
        victim = make_reader(stream).get_summary().chunk_indexes[4]
    data = bytearray(clean.read_bytes())
    data[victim.chunk_start_offset + 8] ^= 0x40  # the length's high byte: the record runs past the end
    broken = tmp_path / "length.mcap"
    broken.write_bytes(bytes(data))
    reader = BagReader(broken, recover=True)
    (damage,) = reader.damage
    assert damage.kind == "corrupted record" and "next indexed chunk" in damage.description
    lost = chunk_messages(clean, victim)
    assert read_back(reader) == [m for m in expected_order(written) if (m[1], m[3]) not in lost]
    assert reader.salvage.messages_lost == len(lost)


@pytest.mark.parametrize("repeated", [True, False])
def test_messages_whose_channel_record_is_lost_are_counted(tmp_path, repeated):
    # The first chunk holds the channel records: the summary's copies serve, or the messages are lost, said so.
    clean = tmp_path / "clean.mcap"
    written = write_mcap(clean, LAYOUTS[0] | {"use_chunking": True, "repeat_channels": repeated}, count=400,
                         shuffled=False, chunk_size=2000)
    broken = tmp_path / "first.mcap"
    victim, _ = flip_bit_in_chunk(clean, broken, 0)
    reader = BagReader(broken, recover=True)
    lost = chunk_messages(clean, victim)
    read = read_back(reader)
    kept = [m for m in expected_order(written) if (m[1], m[3]) not in lost]
    if repeated:
        assert read == kept and [d.kind for d in reader.damage] == ["corrupted chunk"]
    else:
        assert read == [] and [d.kind for d in reader.damage] == ["corrupted chunk", "lost channel"]
        assert reader.damage[1].messages_lost == len(kept)
    assert reader.salvage.messages_lost == len(written) - len(read)
    assert reader.message_count == len(read)


def test_a_truncated_file_is_called_truncated_wherever_it_is_cut(tmp_path):
    # One big chunk (cut inside it) and many small ones: "truncated", never "corrupted".
    path = tmp_path / "whole.mcap"
    write_mcap(path, LAYOUTS[0] | {"use_chunking": True}, count=400, shuffled=False, chunk_size=100_000)
    chunked_file(tmp_path / "small.mcap")
    cut = tmp_path / "cut.mcap"
    for source in (path, tmp_path / "small.mcap"):
        data = source.read_bytes()
        for keep in (0.1, 0.5, 0.9, 0.999):
            cut.write_bytes(data[:int(len(data) * keep)])
            with pytest.raises(BagError, match=r"cut\.mcap: truncated at") as error:
                BagReader(cut)
            assert "corrupted" not in str(error.value)
            reader = BagReader(cut, recover=True)
            (damage,) = reader.damage
            assert damage.kind == "truncated" and "truncated" in str(reader.salvage)


def test_metadata_warnings_are_said_once(tmp_path, caplog):
    bag = tmp_path / "bag"
    bag.mkdir()
    chunked_file(bag / "bag_0.mcap")
    with caplog.at_level(logging.WARNING):
        reader = BagReader(bag)
        assert reader.metadata is None and reader.metadata is None
        _ = reader.topics, list(reader.messages(deserialize=False))
    said = [r.message for r in caplog.records if "metadata.yaml" in r.message]
    assert len(said) == 1 and "bag_0.mcap" in said[0]
    (bag / "metadata.yaml").write_text(": not [yaml")
    caplog.clear()
    with caplog.at_level(logging.WARNING):
        reader = BagReader(bag)
        assert reader.metadata is None and reader.metadata is None
    assert len([r for r in caplog.records if "metadata.yaml" in r.message]) == 1


def test_unknown_metadata_version_is_warned(tmp_path, caplog):
    from frictiondamper_ros.bag.writer import BagWriter

    with BagWriter(tmp_path / "bag") as bag:
        bag.add_topic("/x", "std_msgs/msg/Float64")
    metadata = tmp_path / "bag" / "metadata.yaml"
    metadata.write_text(metadata.read_text().replace("version: 9", "version: 99"))
    with caplog.at_level(logging.WARNING):
        BagReader(tmp_path / "bag")
    assert any("version 99" in r.message for r in caplog.records)


# -- frictiondamper info --------------------------------------------------------------------------------------------

def run_info(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "frictiondamper_ros.cli.main", "info", *args],
                          capture_output=True, text=True, timeout=120)


def test_info_of_a_bundled_bag_text_and_json():
    bag = Path(__file__).resolve().parents[1] / "bags" / "curve_squeal"
    text = run_info(str(bag))
    assert text.returncode == 0, text.stderr
    for expected in ("Files:", "curve_squeal_0.mcap", "Duration:", "Start:", "End:", "Messages:", "/vibration",
                     "std_msgs/msg/Float32MultiArray", "zstd", "Bag size:", "reliable"):
        assert expected in text.stdout, expected
    result = run_info(str(bag), "--json")
    assert result.returncode == 0, result.stderr
    info = json.loads(result.stdout)
    reader = BagReader(bag)
    assert info["message_count"] == reader.message_count
    assert (info["start_time_ns"], info["end_time_ns"]) == (reader.start_time_ns, reader.end_time_ns)
    assert {t["name"]: (t["type"], t["count"]) for t in info["topics"]} == {
        name: (t.type_name, t.message_count) for name, t in reader.topics.items()}


def test_info_of_files_of_any_layout_and_of_damage(tmp_path):
    path = tmp_path / "plain.mcap"
    write_mcap(path, LAYOUTS[0] | {"repeat_channels": False, "use_chunking": True})
    info = json.loads(run_info(str(path), "--json").stdout)
    assert info["message_count"] == 90 and {t["name"] for t in info["topics"]} >= {"relative", "/x"}
    data = path.read_bytes()
    path.write_bytes(data[:len(data) // 2])
    refused = run_info(str(path))
    assert refused.returncode == 1 and "truncated" in refused.stderr
    salvaged = run_info(str(path), "--recover", "--json")
    assert salvaged.returncode == 0, salvaged.stderr
    assert json.loads(salvaged.stdout)["damage"][0]["kind"] == "truncated"


@pytest.mark.slow
def test_a_damaged_message_index_loses_and_invents_nothing(tmp_path):
    # Selected topics are read through the message indexes, which no CRC covers: whichever byte of a chunk's
    # message index records is damaged, each entry is checked against its message and a chunk whose index
    # disagrees is read whole, so a reading gives exactly the messages as written.
    clean = tmp_path / "clean.mcap"
    written = chunked_file(clean)
    with open(clean, "rb") as stream:
        victim = make_reader(stream).get_summary().chunk_indexes[1]
    block = victim.chunk_start_offset + victim.chunk_length
    data = clean.read_bytes()
    relative = [m for m in expected_order(written) if m[0] == "relative"]
    window = [m for m in expected_order(written) if m[0] in ("/x", "/vibration") and T0 + 40_000 <= m[1] < T0 + 90_000]
    wrong = []
    for position in range(block, block + victim.message_index_length):
        for flip in (0x01, 0x80):
            damaged = bytearray(data)
            damaged[position] ^= flip
            path = tmp_path / "index.mcap"
            path.write_bytes(bytes(damaged))
            reader = BagReader(path)
            if (read_back(reader, topics="relative") != relative
                    or read_back(reader, topics=["/x", "vibration"], start=T0 + 40_000, end=T0 + 90_000) != window):
                wrong.append(f"byte {position - block} ^ {flip:#04x}")
    assert not wrong, wrong
