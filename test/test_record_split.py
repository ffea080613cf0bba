"""`frictiondamper record --max-bag-size/--max-bag-duration`: bad values refused in one line (exit 2) before anything
starts, and a split recording over loopback DDS that `info` reads as one bag."""

from __future__ import annotations

import importlib.util
import json
import signal
import subprocess
import sys
import threading
import time

import pytest

from frictiondamper_ros.cli.main import main

needs_rclpy = pytest.mark.skipif(importlib.util.find_spec("rclpy") is None, reason="record needs ROS 2 (rclpy)")


@needs_rclpy
@pytest.mark.parametrize(("option", "value", "message"), [
    ("--max-bag-size", "1023", "--max-bag-size must be 0 (no split) or >= 1024 bytes, got 1023"),
    ("-b", "-5", "--max-bag-size must be 0 (no split) or >= 1024 bytes, got -5"),
    ("--max-bag-duration", "-1", "--max-bag-duration must be 0 (no split) or > 0 s, got -1.0"),
    ("-d", "nan", "--max-bag-duration must be 0 (no split) or > 0 s, got nan"),
    ("-d", "inf", "--max-bag-duration must be 0 (no split) or > 0 s, got inf"),
])
def test_a_bad_split_limit_is_one_line_and_exit_2(tmp_path, capsys, option, value, message):
    bag = tmp_path / "bag"
    assert main(["record", "-o", str(bag), "/x", option, value]) == 2
    assert capsys.readouterr().err.splitlines() == [f"frictiondamper record: {message}"]
    assert not bag.exists()  # refused before the node or the bag


@needs_rclpy
def test_a_split_limit_that_is_not_a_number_is_a_usage_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as exited:
        main(["record", "-o", str(tmp_path / "bag"), "/x", "--max-bag-size", "1k"])
    assert exited.value.code == 2 and "--max-bag-size: invalid int value: '1k'" in capsys.readouterr().err


def test_help_names_the_split_options_with_their_units(capsys):
    with pytest.raises(SystemExit):
        main(["record", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "-b BYTES, --max-bag-size BYTES" in text and "-d SECONDS, --max-bag-duration SECONDS" in text


@pytest.mark.ros
def test_record_with_a_duration_limit_over_dds_gives_a_split_bag_info_reads(tmp_path, capsys):
    rclpy = pytest.importorskip("rclpy")
    from rclpy.duration import Duration
    from rclpy.qos import QoSProfile
    from std_msgs.msg import Float64

    from frictiondamper_ros.bag.reader import BagReader

    bag = tmp_path / "split"
    process = subprocess.Popen([sys.executable, "-m", "frictiondamper_ros.cli.main", "record", "-o", str(bag),
                                "/split/value", "-d", "0.5", "--chunk-duration", "0.25"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node("split_source", context=context)
        publisher = node.create_publisher(Float64, "/split/value", QoSProfile(depth=100))
        deadline = time.monotonic() + 60
        while not publisher.get_subscription_count():
            assert process.poll() is None and time.monotonic() < deadline, process.communicate()
            time.sleep(0.05)
        time.sleep(0.5)  # the recorder's reader matched ours
        for i in range(40):  # 2 s at 20 Hz: four files of 0.5 s at least
            publisher.publish(Float64(data=float(i)))
            time.sleep(0.05)
        assert publisher.wait_for_all_acked(Duration(seconds=30))
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
        rclpy.try_shutdown(context=context)
    assert process.returncode == 0, err
    capsys.readouterr()
    assert main(["info", str(bag), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    names = [f"split_{i}.mcap" for i in range(len(info["files"]))]
    assert len(names) >= 3 and [p.split("/")[-1] for p in (f["path"] for f in info["files"])] == names
    assert info["message_count"] == 40 and [t["count"] for t in info["topics"]] == [40]
    assert all(f["reading"] == "seeking" for f in info["files"])  # every file complete and indexed
    values = [m.message.data for m in BagReader(bag).messages()]
    assert values == [float(i) for i in range(40)]
    assert f"recorded 40 messages into {bag} ({len(names)} files, /split/value 40)" in err


@pytest.mark.ros
def test_every_file_of_a_split_recording_carries_the_monitor_parameters(tmp_path):
    """Each file closed at a split gets the parameters known then; the last one and metadata.yaml the change."""
    pytest.importorskip("rclpy")
    from rclpy.duration import Duration

    from frictiondamper_ros.bag.reader import BagReader
    from frictiondamper_ros.monitor.recorded_parameters import RecordedParameters

    from ros_harness import running_monitor, set_parameters, tone_chunks, wait_for

    bag = tmp_path / "split"
    with running_monitor() as start:
        _, probe = start()
        recorder = subprocess.Popen([sys.executable, "-m", "frictiondamper_ros.cli.main", "record", "-o", str(bag),
                                     "/vibration", "-d", "0.3"], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                    stderr=subprocess.PIPE, text=True)
        try:
            assert wait_for(lambda: probe.vibration.get_subscription_count() >= 2, timeout=30)
            time.sleep(1.0)  # the probe's parameter answers arrive (the last file is checked for them anyway)
            chunks = tone_chunks(2000.0, 300.0, 51200.0, 12)
            for burst in range(3):  # three bursts 0.5 s apart: a file each
                if burst == 2:
                    (result,) = set_parameters(probe, damper__normal_force=1750.0)
                    assert result.successful, result.reason
                for chunk in chunks[4 * burst:4 * burst + 4]:
                    probe.publish(chunk)
                time.sleep(0.5)
            assert probe.vibration.wait_for_all_acked(Duration(seconds=30))
        finally:
            recorder.send_signal(signal.SIGINT)
            _, err = recorder.communicate(timeout=60)
    assert recorder.returncode == 0, err
    files = BagReader(bag).files
    assert len(files) == 3, err
    alone = [RecordedParameters.from_custom_data(BagReader(path).custom_data) for path in files]
    assert all(recorded is not None for recorded in alone), err
    final = RecordedParameters.from_custom_data(BagReader(bag).custom_data)
    assert alone[-1] == final and [change.values for change in final.changes] == [{"damper.normal_force": 1750.0}]
    assert alone[0].values == final.values and not alone[0].changes  # closed before the change



@pytest.mark.ros
def test_play_publishes_a_split_bag_as_the_unsplit_one(tmp_path):
    """``frictiondamper play``'s BagPlayer over loopback: the same messages, per topic in order, and the same
    schedule, from the split bag as from the unsplit one."""
    rclpy = pytest.importorskip("rclpy")
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile
    from std_msgs.msg import Bool, Float64

    from frictiondamper_ros.bag import cdr
    from frictiondamper_ros.bag.reader import BagReader
    from frictiondamper_ros.bag.writer import BagWriter
    from frictiondamper_ros.ros.player import BagPlayer

    def write(bag, **split):
        with BagWriter(bag, **split) as writer:
            writer.add_topic("/play_split/x", "std_msgs/msg/Float64")
            writer.add_topic("/play_split/flag", "std_msgs/msg/Bool")
            for i in range(60):  # 1.2 s at 50 Hz: six files of 0.2 s
                t = 1_772_439_300_000_000_000 + i * 20_000_000
                writer.write("/play_split/x", cdr.float64(float(i)), t)
                writer.write("/play_split/flag", cdr.boolean(i % 3 == 0), t + 1)
        return bag

    bags = [write(tmp_path / "whole"), write(tmp_path / "split", max_bagfile_duration_ns=200_000_000)]
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node("play_split_source", context=context)
        listener = rclpy.create_node("play_split_listener", context=context)
        received: list[tuple[str, bytes]] = []
        for topic, kind in (("/play_split/x", Float64), ("/play_split/flag", Bool)):
            listener.create_subscription(kind, topic, lambda data, t=topic: received.append((t, bytes(data))),
                                         QoSProfile(depth=1000), raw=True)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(listener)
        played = []
        for bag in bags:
            received.clear()
            player = BagPlayer(bag, node, rate=4.0, record_timing=True)
            assert player.wait_for_subscribers(30.0)
            results = []
            thread = threading.Thread(target=lambda: results.append(player.play()))  # noqa: B023 - joined below
            thread.start()
            deadline = time.monotonic() + 30
            while (thread.is_alive() or len(received) < 120) and time.monotonic() < deadline:
                executor.spin_once(timeout_sec=0.02)
            thread.join()
            (result,) = results
            played.append((sorted(received, key=lambda m: m[0]), [(t.topic, t.log_time_ns) for t in result.timings]))
        executor.shutdown(timeout_sec=0)
    finally:
        rclpy.try_shutdown(context=context)
    assert len(BagReader(bags[1]).files) == 6
    (whole_messages, whole_schedule), (split_messages, split_schedule) = played
    assert len(whole_messages) == 120 and split_messages == whole_messages  # sorted by topic: per topic in order
    assert split_schedule == whole_schedule

