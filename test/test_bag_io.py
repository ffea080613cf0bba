"""Bag I/O: rosbag2 compatibility (schema text, metadata, QoS), round trip through third-party readers, damage."""

from __future__ import annotations

import array
import logging
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap.writer import Writer
from rosbags.highlevel import AnyReader

try:  # message objects, in the tests marked ros (deselected, or skipped by conftest, without ROS)
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from rclpy.serialization import serialize_message
    from std_msgs.msg import Float32MultiArray, Float64, MultiArrayDimension, String
except ImportError:
    pass

from frictiondamper_ros.bag import schema, yaml_text
from frictiondamper_ros.bag.qos import (
    DURATION_INFINITE_NS,
    QosProfile,
    adapt_offer_to_recorded_offers,
    dump_qos_profiles,
    parse_qos_profiles,
)
from frictiondamper_ros.bag.reader import BagError, BagReader
from frictiondamper_ros.bag.writer import BagWriter, BagWriterError

T0 = 1_772_439_300_000_000_000  # 2026-03-02T08:15:00Z [ns]
RULE = "=" * 80 + "\n"


def msg_text(package: str, name: str) -> str:
    """The installed .msg file (the shipped copy without ROS, see test_without_ros.py), byte for byte."""
    return (schema.package_share_directory(package) / "msg" / f"{name}.msg").read_bytes().decode("utf-8")


# -- schema text ----------------------------------------------------------------------------------------------------
# rosbag2 (rosbag2_cpp LocalMessageDefinitionSource::get_full_text, Jazzy) stores: the root .msg verbatim, then for
# every dependency not met before (depth first, dependencies of one file sorted by name as in a std::set), "\n",
# 80 '=', "\nMSG: " + the name as written in the field type (package prepended when it has none) + "\n", and the
# dependency's own expanded text. The expected strings below are written out by hand in that order from reading the
# .msg files (not computed by the code under test).

def test_schema_float32_multi_array_is_rosbag2_text():
    # Float32MultiArray -> MultiArrayLayout (field "MultiArrayLayout layout") -> MultiArrayDimension.
    expected = (msg_text("std_msgs", "Float32MultiArray")
                + "\n" + RULE + "MSG: std_msgs/MultiArrayLayout\n" + msg_text("std_msgs", "MultiArrayLayout")
                + "\n" + RULE + "MSG: std_msgs/MultiArrayDimension\n" + msg_text("std_msgs", "MultiArrayDimension"))
    definition = schema.message_definition("std_msgs/msg/Float32MultiArray")
    assert definition.encoding == "ros2msg"
    assert definition.text == expected


@pytest.mark.parametrize("name", ["Float64", "String", "Bool"])
def test_schema_of_primitive_only_messages_is_the_file(name):
    # Only primitive fields: no delimiter at all, the text is the .msg file.
    assert schema.message_definition(f"std_msgs/msg/{name}").text == msg_text("std_msgs", name)


def test_schema_diagnostic_array_is_rosbag2_text():
    # DiagnosticArray depends on {diagnostic_msgs/DiagnosticStatus, std_msgs/Header} (sorted: 'd' < 's');
    # DiagnosticStatus on diagnostic_msgs/KeyValue ("byte OK=0" constants are primitive); Header on
    # builtin_interfaces/Time. Depth first: Status, KeyValue, Header, Time.
    status = msg_text("diagnostic_msgs", "DiagnosticStatus")
    expected = (msg_text("diagnostic_msgs", "DiagnosticArray")
                + "\n" + RULE + "MSG: diagnostic_msgs/DiagnosticStatus\n" + status
                + "\n" + RULE + "MSG: diagnostic_msgs/KeyValue\n" + msg_text("diagnostic_msgs", "KeyValue")
                + "\n" + RULE + "MSG: std_msgs/Header\n" + msg_text("std_msgs", "Header")
                + "\n" + RULE + "MSG: builtin_interfaces/Time\n" + msg_text("builtin_interfaces", "Time"))
    assert schema.message_definition("diagnostic_msgs/msg/DiagnosticArray").text == expected
    short_name = schema.message_definition("diagnostic_msgs/DiagnosticArray")
    assert short_name.type_name == "diagnostic_msgs/msg/DiagnosticArray"


@pytest.fixture
def fake_share(tmp_path, monkeypatch):
    """A share tree with rosbag2's own test message definitions (rosbag2_test_msgdefs)."""
    files = {
        "rosbag2_test_msgdefs/msg/BasicMsg.msg": "float32 c\n",
        "rosbag2_test_msgdefs/msg/ComplexMsg.msg": "rosbag2_test_msgdefs/BasicMsg b\n",
        "rosbag2_test_msgdefs/msg/BasicIdl.idl": "module rosbag2_test_msgdefs {\n  module msg {\n    struct BasicIdl {"
                                                 "\n        float x;\n    };\n  };\n};\n",
        "rosbag2_test_msgdefs/msg/ComplexIdl.idl": '#include "rosbag2_test_msgdefs/msg/BasicIdl.idl"\n\nmodule '
                                                   "rosbag2_test_msgdefs {\n  module msg {\n    struct ComplexIdl {\n"
                                                   "      rosbag2_test_msgdefs::msg::BasicIdl a;\n    };\n  };\n};\n",
    }
    for relative, text in files.items():
        (tmp_path / relative).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / relative).write_text(text)
    monkeypatch.setattr(schema, "package_share_directory", lambda package: tmp_path / package)
    for cached in (schema.message_definition, schema._read_interface_file):
        cached.cache_clear()
    yield
    for cached in (schema.message_definition, schema._read_interface_file):
        cached.cache_clear()


def test_schema_matches_rosbag2_unit_tests(fake_share):
    # The expected strings of rosbag2_cpp/test/rosbag2_cpp/test_local_message_definition_source.cpp.
    complex_msg = schema.message_definition("rosbag2_test_msgdefs/ComplexMsg")
    assert complex_msg.encoding == "ros2msg"
    assert complex_msg.text == ("rosbag2_test_msgdefs/BasicMsg b\n\n" + RULE + "MSG: rosbag2_test_msgdefs/BasicMsg\n"
                                "float32 c\n")
    complex_idl = schema.message_definition("rosbag2_test_msgdefs/msg/ComplexIdl")
    assert complex_idl.encoding == "ros2idl"
    assert complex_idl.text == (
        RULE + "IDL: rosbag2_test_msgdefs/msg/ComplexIdl\n"
        '#include "rosbag2_test_msgdefs/msg/BasicIdl.idl"\n\nmodule rosbag2_test_msgdefs {\n  module msg {\n'
        "    struct ComplexIdl {\n      rosbag2_test_msgdefs::msg::BasicIdl a;\n    };\n  };\n};\n"
        "\n" + RULE + "IDL: rosbag2_test_msgdefs/msg/BasicIdl\n"
        "module rosbag2_test_msgdefs {\n  module msg {\n    struct BasicIdl {\n        float x;\n    };\n  };\n};\n")


def test_schema_of_unknown_type_raises():
    with pytest.raises(schema.DefinitionNotFoundError, match="no_such_msgs/msg/Thing"):
        schema.message_definition("no_such_msgs/msg/Thing")
    with pytest.raises(ValueError, match="type_name"):
        schema.message_definition("not a type")


# -- QoS ------------------------------------------------------------------------------------------------------------

def test_qos_profiles_text_reads_and_reads_as_rosbag2s():
    # What rosbag2 Jazzy's serialize_rclcpp_qos_vector (YAML::Dump) gives for one default publisher on the graph.
    rosbag2_text = ("- history: unknown\n  depth: 0\n  reliability: reliable\n  durability: volatile\n"
                "  deadline:\n    sec: 9223372036\n    nsec: 854775807\n"
                "  lifespan:\n    sec: 9223372036\n    nsec: 854775807\n"
                "  liveliness: automatic\n"
                "  liveliness_lease_duration:\n    sec: 9223372036\n    nsec: 854775807\n"
                "  avoid_ros_namespace_conventions: false")
    assert parse_qos_profiles(rosbag2_text) == (QosProfile(),)
    # Ours is PyYAML's block layout: the same YAML document (what yaml-cpp in rosbag2 reads), byte-stable.
    ours = dump_qos_profiles([QosProfile()])
    assert yaml.safe_load(ours) == yaml.safe_load(rosbag2_text)
    assert ours == dump_qos_profiles([QosProfile()]) and parse_qos_profiles(ours) == (QosProfile(),)
    assert dump_qos_profiles([]) == "[]"


def test_qos_parses_legacy_integer_codes_and_foxy_infinity():
    # metadata version <= 8 stored rmw enum values; Fast DDS in Foxy reported infinity as {2^31-1, 2^32-1}.
    text = ("- history: 1\n  depth: 5\n  reliability: 2\n  durability: 1\n  deadline: {sec: 2147483647, "
            "nsec: 4294967295}\n  lifespan: {sec: 0, nsec: 0}\n  liveliness: 1\n  liveliness_lease_duration: "
            "{sec: 1, nsec: 500}\n  avoid_ros_namespace_conventions: false\n")
    (profile,) = parse_qos_profiles(text)
    assert profile == QosProfile("keep_last", 5, "best_effort", "transient_local", DURATION_INFINITE_NS, 0,
                                 "automatic", 1_000_000_500, False)


def test_qos_player_offer_follows_rosbag2():
    reliable = QosProfile()
    best_effort = QosProfile(reliability="best_effort")
    assert adapt_offer_to_recorded_offers([reliable, reliable]).reliability == "reliable"
    assert adapt_offer_to_recorded_offers([reliable, reliable]).history == "keep_last"
    # Mixed offers: rclcpp's default.
    assert adapt_offer_to_recorded_offers([reliable, best_effort]).deadline_ns == 0
    with pytest.raises(ValueError, match="reliability"):
        QosProfile(reliability="sometimes")


# -- round trip -----------------------------------------------------------------------------------------------------

def sample_messages():
    """(topic, message, log time, publish time) covering the four types the project writes."""
    out = []
    for i in range(40):
        chunk = Float32MultiArray()
        chunk.layout.dim = [MultiArrayDimension(label="samples", size=256, stride=256)]
        chunk.data = array.array("f", np.random.default_rng(i).standard_normal(256).astype(np.float32).tobytes())
        out.append(("/vibration", chunk, T0 + i * 20_000_000 + 7, T0 + i * 20_000_000))
        out.append(("/truth/frequency", Float64(data=3200.0 + i / 7), T0 + i * 20_000_000 + 7, T0 + i * 20_000_000 - 3))
        if i % 10 == 0:
            out.append(("/log", String(data=f"message {i} \N{DEGREE SIGN}"), T0 + i * 20_000_000 + 9,
                        T0 + i * 20_000_000 + 9))
            status = DiagnosticStatus(level=DiagnosticStatus.WARN, name="squeal_monitor", message="ok",
                                      hardware_id="/vibration", values=[KeyValue(key="k", value=str(i))])
            diag = DiagnosticArray(status=[status])
            diag.header.stamp.sec, diag.header.stamp.nanosec = 1_772_439_300 + i, 5
            out.append(("/diagnostics", diag, T0 + i * 20_000_000 + 11, T0 + i * 20_000_000 + 10))
    return out


TYPES = {"/vibration": "std_msgs/msg/Float32MultiArray", "/truth/frequency": "std_msgs/msg/Float64",
         "/log": "std_msgs/msg/String", "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray"}


def write_sample_bag(path: Path, **options) -> list:
    messages = sample_messages()
    with BagWriter(path, **options) as bag:
        for topic, type_name in TYPES.items():
            bag.add_topic(topic.lstrip("/") if topic == "/log" else topic, type_name)  # both spellings accepted
        for topic, message, log_time, publish_time in messages:
            bag.write(topic, message, log_time, publish_time)
    return messages


def assert_same_message(actual, expected):
    for name in expected.get_fields_and_field_types():
        a, e = getattr(actual, name), getattr(expected, name)
        if hasattr(e, "get_fields_and_field_types"):
            assert_same_message(a, e)
        elif isinstance(e, list | tuple) and e and hasattr(e[0], "get_fields_and_field_types"):
            assert len(a) == len(e)
            for x, y in zip(a, e, strict=True):
                assert_same_message(x, y)
        elif isinstance(e, array.array):
            assert list(a) == list(e)
        elif isinstance(e, bytes) and len(e) == 1:  # a ROS byte: bytes in rclpy, int in rosbags
            assert (a[0] if isinstance(a, bytes) else int(a)) == e[0]
        else:
            assert a == e, name


@pytest.mark.ros
def test_rosbags_reads_back_what_bagwriter_wrote(tmp_path):
    bag = tmp_path / "round_trip"
    messages = write_sample_bag(bag)
    with AnyReader([bag]) as reader:
        assert {c.topic: c.msgtype for c in reader.connections} == TYPES
        read = [(c.topic, t, reader.deserialize(raw, c.msgtype)) for c, t, raw in reader.messages()]
    assert [(topic, t) for topic, t, _ in read] == [(topic, log_time) for topic, _, log_time, _ in messages]
    for (_, _, actual), (_, expected, _, _) in zip(read, messages, strict=True):
        assert_same_message(actual, expected)


@pytest.mark.ros
def test_bagreader_reads_back_bytes_times_and_messages(tmp_path):
    bag = tmp_path / "round_trip"
    messages = write_sample_bag(bag)
    reader = BagReader(bag)
    read = list(reader.messages())
    assert [(m.topic, m.log_time_ns, m.publish_time_ns) for m in read] == [
        (topic, log_time, publish_time) for topic, _, log_time, publish_time in messages]
    with open(bag / "round_trip_0.mcap", "rb") as stream:  # the stored bytes, through the mcap library itself
        stored = [m.data for _, _, m in make_reader(stream).iter_messages(log_time_order=False)]
    for item, data, (_, expected, _, _) in zip(read, stored, messages, strict=True):
        assert item.data == data
        assert_same_message(item.message, expected)
    assert {name: info.message_count for name, info in reader.topics.items()} == {"/vibration": 40,
                                                                                  "/truth/frequency": 40,
                                                                                  "/log": 4, "/diagnostics": 4}
    window = list(reader.messages(topics="vibration", start=T0 + 20_000_000, end=T0 + 60_000_000, deserialize=False))
    assert [m.log_time_ns for m in window] == [T0 + 20_000_007, T0 + 40_000_007]
    assert all(m.message is None for m in window)


@pytest.mark.ros
def test_mcap_file_is_rosbag2_shaped(tmp_path):
    bag = tmp_path / "shape"
    write_sample_bag(bag)
    with open(bag / "shape_0.mcap", "rb") as stream:
        reader = make_reader(stream)
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        assert summary.statistics.message_count == len(sample_messages())
        assert summary.chunk_indexes and all(c.compression == "zstd" for c in summary.chunk_indexes)
        assert all(c.message_index_length > 0 for c in summary.chunk_indexes)
        assert {s.name: s.encoding for s in summary.schemas.values()} == {t: "ros2msg" for t in TYPES.values()}
        for s in summary.schemas.values():
            assert s.data.decode() == schema.message_definition(s.name).text
        for channel in summary.channels.values():
            assert channel.message_encoding == "cdr"
            assert parse_qos_profiles(channel.metadata["offered_qos_profiles"]) == (QosProfile(),)
            assert channel.metadata["topic_type_hash"].startswith("RIHS01_")
        (rosbag2_record,) = [m for m in reader.iter_metadata() if m.name == "rosbag2"]
        serialized = yaml.safe_load(rosbag2_record.metadata["serialized_metadata"])
        assert serialized["message_count"] == len(sample_messages())
        publish_times = [m.publish_time for _, _, m in reader.iter_messages(log_time_order=False)]
    assert publish_times == [p for _, _, _, p in sample_messages()]


@pytest.mark.ros
def test_metadata_yaml_parses_and_counts_match(tmp_path):
    bag = tmp_path / "meta"
    messages = write_sample_bag(bag)
    text = (bag / "metadata.yaml").read_text()
    info = yaml.safe_load(text)["rosbag2_bagfile_information"]
    assert text == yaml_text.dump({"rosbag2_bagfile_information": info})  # deterministic: exact text
    log_times = [log_time for _, _, log_time, _ in messages]
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    assert info["message_count"] == len(messages)
    assert info["starting_time"]["nanoseconds_since_epoch"] == min(log_times)
    assert info["duration"]["nanoseconds"] == max(log_times) - min(log_times)
    assert info["relative_file_paths"] == ["meta_0.mcap"]
    assert info["files"][0]["message_count"] == len(messages)
    counts = {t["topic_metadata"]["name"]: t["message_count"] for t in info["topics_with_message_count"]}
    assert counts == {topic: sum(1 for m in messages if m[0] == topic) for topic in TYPES}
    for entry in info["topics_with_message_count"]:
        metadata = entry["topic_metadata"]
        assert metadata["type"] == TYPES[metadata["name"]]
        assert metadata["serialization_format"] == "cdr"
        assert parse_qos_profiles(metadata["offered_qos_profiles"]) == (QosProfile(),)
    # rosbags' own rosbag2 reader parses metadata.yaml v9 and agrees.
    from rosbags.rosbag2 import Reader

    with Reader(bag) as reader:
        assert reader.message_count == len(messages)
        assert reader.duration == max(log_times) - min(log_times) + 1  # rosbags counts the end inclusively


@pytest.mark.ros
def test_file_list_is_read_from_the_yaml(tmp_path):
    # The reader takes the file list from the parsed metadata.yaml, whatever its YAML layout.
    bag = tmp_path / "meta"
    write_sample_bag(bag)
    text = (bag / "metadata.yaml").read_text()
    for metadata in [bag / "metadata.yaml", *sorted((Path(__file__).parents[1] / "bags").glob("*/metadata.yaml"))]:
        info = yaml.safe_load(metadata.read_text())["rosbag2_bagfile_information"]
        assert [f.name for f in BagReader(metadata.parent).files] == info["relative_file_paths"]
    # Two files, listed in flow style with a quoted name: not rosbag2's layout, so the YAML parser reads it.
    (bag / "meta_0.mcap").rename(bag / "part 1.mcap")
    shutil.copyfile(bag / "part 1.mcap", bag / "part_2.mcap")
    flow = text.replace("relative_file_paths:\n  - meta_0.mcap", "relative_file_paths: ['part 1.mcap', part_2.mcap]")
    assert flow != text
    (bag / "metadata.yaml").write_text(flow)
    reader = BagReader(bag)
    assert [f.name for f in reader.files] == ["part 1.mcap", "part_2.mcap"]
    assert reader.metadata["relative_file_paths"] == ["part 1.mcap", "part_2.mcap"]
    assert reader.message_count == 2 * BagReader(bag / "part_2.mcap").message_count
    # A listed file that is missing is an error either way; another storage plugin is refused.
    (bag / "part_2.mcap").unlink()
    with pytest.raises(BagError, match="missing file"):
        BagReader(bag)
    (bag / "metadata.yaml").write_text(text.replace("storage_identifier: mcap", "storage_identifier: sqlite3"))
    with pytest.raises(BagError, match="storage 'sqlite3' is not mcap"):
        BagReader(bag)


def test_empty_bag_metadata_is_like_rosbag2(tmp_path):
    with BagWriter(tmp_path / "empty") as bag:
        bag.add_topic("/x", "std_msgs/msg/Float64")
    info = yaml.safe_load((tmp_path / "empty" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["message_count"] == 0 and info["duration"]["nanoseconds"] == 0
    assert info["starting_time"]["nanoseconds_since_epoch"] == 2**63 - 1  # time_point::max(), as rosbag2
    reader = BagReader(tmp_path / "empty")
    assert reader.message_count == 0 and reader.start_time_ns is None and list(reader.messages(deserialize=False)) == []


@pytest.mark.ros
def test_same_writes_give_the_same_bytes(tmp_path):
    # The same bytes written twice give the same files. (Messages are serialized once: serialize_message leaves
    # CDR alignment padding uninitialised, e.g. after DiagnosticStatus.level, so its output can differ.)
    payloads = [(topic, serialize_message(message), log, publish) for topic, message, log, publish in sample_messages()]
    for name in ("a", "b"):
        with BagWriter(tmp_path / name / "bag") as bag:
            for topic, type_name in TYPES.items():
                bag.add_topic(topic, type_name)
            for topic, data, log_time, publish_time in payloads:
                bag.write(topic, data, log_time, publish_time)
    for name in ("bag_0.mcap", "metadata.yaml"):
        assert (tmp_path / "a" / "bag" / name).read_bytes() == (tmp_path / "b" / "bag" / name).read_bytes()


@pytest.mark.ros
def test_writer_refuses_bad_use(tmp_path):
    bag = tmp_path / "bag"
    write_sample_bag(bag)
    (bag / "scenario.yaml").write_text("kept")
    with pytest.raises(BagWriterError, match="already exists"):
        BagWriter(bag)
    with BagWriter(bag, overwrite=True) as writer:
        writer.add_topic("/x", "std_msgs/msg/Float64")
        with pytest.raises(BagWriterError, match="unknown topic /y"):
            writer.write("/y", b"", T0)
        with pytest.raises(TypeError, match="std_msgs/msg/Float64"):
            writer.write("/x", String(data="no"), T0)
        with pytest.raises(ValueError, match="log_time_ns"):
            writer.write("/x", Float64(), -1)
        for bad in (True, 2**64, np.int64(5), 1.0):
            with pytest.raises(ValueError, match="publish_time_ns"):
                writer.write("/x", Float64(), T0, bad)
        writer.write("x", bytearray(serialize_message(Float64(data=2.0))), T0, T0 + 1)  # name and bytes normalised
        with pytest.raises(BagWriterError, match="already has type"):
            writer.add_topic("/x", "std_msgs/msg/String")
    assert (bag / "scenario.yaml").read_text() == "kept"
    assert sorted(p.name for p in bag.iterdir()) == ["bag_0.mcap", "metadata.yaml", "scenario.yaml"]
    with pytest.raises(BagWriterError, match="closed"):
        writer.write("/x", Float64(), T0)
    (m,) = BagReader(bag).messages()
    assert (m.topic, m.log_time_ns, m.publish_time_ns, m.message.data) == ("/x", T0, T0 + 1, 2.0)


# -- damage ---------------------------------------------------------------------------------------------------------

@pytest.fixture
def chunked_bag(tmp_path) -> tuple[Path, list]:
    """A bag of 40 small chunks (4 kB each) so that damage hits one chunk among many."""
    bag = tmp_path / "chunked"
    return bag, write_sample_bag(bag, chunk_size=4096)



@pytest.mark.ros
def test_each_message_is_its_own_bytes(chunked_bag):
    # 40 chunks through the mcap readers: each message is its own bytes object, the same on every read.
    bag, _ = chunked_bag
    first = list(BagReader(bag).messages(deserialize=False))
    second = list(BagReader(bag).messages(deserialize=False))
    assert all(type(m.data) is bytes for m in first + second)
    assert [(m.topic, m.log_time_ns, m.data) for m in second] == [(m.topic, m.log_time_ns, m.data) for m in first]


@pytest.mark.ros
@pytest.mark.parametrize("keep", [0.3, 0.6, 0.995])
def test_truncated_file_error_names_file_and_recover_reads_a_prefix(chunked_bag, tmp_path, keep, caplog):
    bag, messages = chunked_bag
    data = (bag / "chunked_0.mcap").read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[:int(len(data) * keep)])
    with pytest.raises(BagError, match=r"cut\.mcap: truncated at .* \(no footer\); \d+ messages readable with "
                                       r"recover=True"):
        BagReader(cut)
    with caplog.at_level(logging.WARNING):
        reader = BagReader(cut, recover=True)
    assert any("cut.mcap" in r.message and "truncated" in r.message for r in caplog.records)
    read = list(reader.messages())
    # Cut in the data section, part of the messages is lost; cut in the summary (0.995), none is.
    assert 0 < len(read) < len(messages) if keep < 0.9 else len(read) == len(messages)
    # The intact part is a prefix, message for message (the writer wrote in log-time order).
    assert [(m.topic, m.log_time_ns, m.publish_time_ns) for m in read] == [
        (t, lt, pt) for t, _, lt, pt in messages[:len(read)]]
    assert reader.message_count == len(read)


@pytest.mark.ros
def test_corrupted_chunk_error_and_recovery(chunked_bag, tmp_path, caplog):
    bag, messages = chunked_bag
    path = bag / "chunked_0.mcap"
    with open(path, "rb") as stream:
        chunks = make_reader(stream).get_summary().chunk_indexes
    victim = chunks[len(chunks) // 2]
    data = bytearray(path.read_bytes())
    middle = victim.chunk_start_offset + victim.chunk_length // 2  # inside the compressed records
    data[middle:middle + 8] = bytes(b ^ 0x5A for b in data[middle:middle + 8])
    broken = tmp_path / "broken.mcap"
    broken.write_bytes(bytes(data))
    reader = BagReader(broken)  # summary intact: opens
    with pytest.raises(BagError, match=r"broken\.mcap: corrupted chunk .*recover=True"):
        list(reader.messages())
    with pytest.raises(BagError, match=r"broken\.mcap: corrupted chunk"):
        reader.verify()
    with caplog.at_level(logging.WARNING):
        read = list(BagReader(broken, recover=True).messages())
    lost = {(m[0], m[2]) for m in messages} - {(m.topic, m.log_time_ns) for m in read}
    # Only messages of the damaged chunk are missing; everything else comes through intact.
    assert lost and all(victim.message_start_time <= t <= victim.message_end_time for _, t in lost)
    assert len(read) + len(lost) == len(messages)


@pytest.mark.parametrize(("content", "match"), [(b"", "empty file"), (b"PK\x03\x04 not mcap at all",
                                                                      "not an MCAP file")])
def test_not_mcap_is_a_clear_error(tmp_path, content, match):
    path = tmp_path / "x.mcap"
    path.write_bytes(content)
    with pytest.raises(BagError, match=rf"x\.mcap: {match}"):
        BagReader(path)
    with pytest.raises(BagError, match="no such bag"):
        BagReader(tmp_path / "missing")
    (tmp_path / "emptydir").mkdir()
    with pytest.raises(BagError, match=r"emptydir: no \.mcap file"):
        BagReader(tmp_path / "emptydir")


@pytest.mark.ros
def test_unknown_message_type_is_skipped_with_a_warning(tmp_path, caplog):
    path = tmp_path / "unknown.mcap"
    with open(path, "wb") as stream:
        writer = Writer(stream)
        writer.start(profile="ros2", library="test")
        unknown = writer.register_schema("no_such_msgs/msg/Thing", "ros2msg", b"int32 x\n")
        known = writer.register_schema("std_msgs/msg/Float64", "ros2msg", msg_text("std_msgs", "Float64").encode())
        thing = writer.register_channel("/thing", "cdr", unknown, {"offered_qos_profiles": "[]"})
        value = writer.register_channel("/value", "cdr", known, {"offered_qos_profiles": "[]"})
        for i in range(3):
            writer.add_message(thing, T0 + i, b"\x00\x01\x00\x00\x01\x00\x00\x00", T0 + i)
            writer.add_message(value, T0 + i, serialize_message(Float64(data=float(i))), T0 + i)
        writer.finish()
    reader = BagReader(path)
    assert reader.topics["/thing"].type_name == "no_such_msgs/msg/Thing"
    with caplog.at_level(logging.WARNING):
        read = list(reader.messages())
    assert [(m.topic, m.message.data) for m in read] == [("/value", 0.0), ("/value", 1.0), ("/value", 2.0)]
    warnings = [r.message for r in caplog.records if "/thing" in r.message]
    assert len(warnings) == 1 and "no_such_msgs" in warnings[0]
    assert len(list(reader.messages(deserialize=False))) == 6  # as bytes, every topic comes through


@pytest.mark.ros
def test_random_damage_gives_bag_errors_only(chunked_bag, tmp_path):
    # Fuzz: flipped bytes and cuts anywhere must end in BagError or a successful read, never another exception;
    # recover=True reads every file whose header survived. (Seeded: the same 120 damaged files every run.)
    import random

    bag, _ = chunked_bag
    data = (bag / "chunked_0.mcap").read_bytes()
    rng = random.Random(6)
    path = tmp_path / "fuzz.mcap"
    for _ in range(120):
        damaged = bytearray(data)
        for _ in range(rng.choice([1, 4, 16])):
            damaged[rng.randrange(len(damaged))] = rng.randrange(256)
        if rng.random() < 0.3:
            damaged = damaged[:rng.randrange(len(damaged))]
        path.write_bytes(bytes(damaged))
        for recover in (False, True):
            message = ""
            try:
                reader = BagReader(path, recover=recover)
                sum(1 for _ in reader.messages())
            except BagError as error:
                message = str(error)
            assert not message or "fuzz.mcap" in message
            assert not (message and recover) or damaged[:8] != data[:8] or "deserialize" in message


@pytest.mark.ros
@pytest.mark.parametrize("shuffle", [False, True])
def test_messages_come_in_log_time_order(tmp_path, shuffle):
    # In order (chunks follow each other: read chunk by chunk) and shuffled (chunks overlap in time: merged by the
    # mcap library); either way log-time order, ties in write order, nothing lost.
    import random

    times = [T0 + 1000 * (i // 3) for i in range(600)]  # three messages per timestamp
    order = list(range(600))
    if shuffle:
        random.Random(3).shuffle(order)
    with BagWriter(tmp_path / "order", chunk_size=2048) as bag:
        bag.add_topic("/x", "std_msgs/msg/Float64")
        bag.add_topic("/y", "std_msgs/msg/Float64")
        for i in order:
            bag.write("/x" if i % 2 else "/y", serialize_message(Float64(data=float(i))), times[i])
    read = list(BagReader(tmp_path / "order").messages())
    assert [m.log_time_ns for m in read] == sorted(times)
    assert sorted(m.message.data for m in read) == [float(i) for i in range(600)]
    if not shuffle:
        assert [m.message.data for m in read] == [float(i) for i in range(600)]
    only_x = list(BagReader(tmp_path / "order").messages(topics=["/x"], start=T0 + 50_000, end=T0 + 100_000))
    assert [m.log_time_ns for m in only_x] == sorted(t for i, t in enumerate(times)
                                                     if i % 2 and T0 + 50_000 <= t < T0 + 100_000)


@pytest.mark.ros
@pytest.mark.parametrize("dims", [[], [("samples", 5, 5)], [("chan", 2, 6), ("samples", 3, 1)], [("é", 0, 0)]])
def test_float32_multi_array_decoder_agrees_with_rclpy(dims):
    from frictiondamper_ros.bag.cdr import decode_float32_multi_array

    message = Float32MultiArray()
    message.layout.dim = [MultiArrayDimension(label=label, size=size, stride=stride) for label, size, stride in dims]
    message.layout.data_offset = 1
    message.data = array.array("f", [1.5, -2.0, 3.25, 0.0, 7.0, 8.5])
    payload = serialize_message(message)
    decoded = decode_float32_multi_array(payload)
    assert decoded.dims == tuple(dims) and decoded.data_offset == 1
    assert decoded.data.tolist() == list(message.data)
    with pytest.raises(ValueError, match=r"truncated|fewer than"):
        decode_float32_multi_array(payload[:-4])
    with pytest.raises(ValueError, match="little-endian CDR"):
        decode_float32_multi_array(b"\x00\x00" + payload[2:])
