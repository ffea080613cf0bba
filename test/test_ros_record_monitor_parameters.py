"""`frictiondamper record` writes the running squeal monitor's parameters into the bag's metadata (over DDS), so
that `analyse` without --config replays the recording with them (issue 22 item 2, a monitor started first)."""

from __future__ import annotations

import signal
import subprocess
import sys
import threading
from pathlib import Path

import pytest
import yaml

rclpy = pytest.importorskip("rclpy", reason="needs ROS 2 Jazzy (the ros extra)")

from frictiondamper_ros.analysis import read_diagnostics  # noqa: E402
from frictiondamper_ros.analysis.recording import analyse_recording  # noqa: E402
from frictiondamper_ros.bag.reader import BagReader  # noqa: E402
from frictiondamper_ros.monitor import record_keys as keys  # noqa: E402
from frictiondamper_ros.monitor.recorded_parameters import RecordedParameters  # noqa: E402
from frictiondamper_ros.monitor.topics import NODE_NAME  # noqa: E402

from ros_harness import set_parameters, spinning_probe, tone_chunks, wait_for  # noqa: E402

pytestmark = pytest.mark.ros

#: Not the defaults (51.2 kHz, 1500 N): a bag analysed with the defaults reads a 2 kHz tone as 4 kHz.
SAMPLE_RATE = 25600.0
NORMAL_FORCE = 1234.0
CHANGED_FORCE = 1750.0
FREQUENCY = 2000.0  # Hz, on a bin of the 4096-sample window at 25.6 kHz (6.25 Hz bins)


class Lines:
    """A process's stderr, collected line by line by a thread (so a test can wait for one)."""

    def __init__(self, process: subprocess.Popen) -> None:
        self.lines: list[str] = []
        self._thread = threading.Thread(target=self._read, args=(process.stderr,), daemon=True)
        self._thread.start()

    def _read(self, stream) -> None:
        for line in stream:
            self.lines.append(line.rstrip("\n"))

    def has(self, text: str) -> bool:
        return any(text in line for line in list(self.lines))

    def text(self) -> str:
        self._thread.join(timeout=10)
        return "\n".join(self.lines)


@pytest.fixture
def probe():
    with spinning_probe() as node:
        yield node


def _start(arguments: list[str]) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", *arguments], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)


def _stop(process: subprocess.Popen) -> int:
    process.send_signal(signal.SIGINT)
    try:
        return process.wait(timeout=30)
    except subprocess.TimeoutExpired:
        process.kill()
        raise


def test_record_carries_the_monitor_parameters_and_analyse_uses_them(tmp_path: Path, probe, node_processes):
    parameters = tmp_path / "monitor.yaml"
    parameters.write_text(yaml.safe_dump({"/**": {"ros__parameters": {
        "sample_rate": SAMPLE_RATE, "sample_rate_tolerance": 0.0, "gap_tolerance": 10.0,
        "damper": {"normal_force": NORMAL_FORCE}}}}))
    monitor = _start(["frictiondamper_ros.ros.squeal_monitor", "--ros-args", "--params-file", str(parameters)])
    assert wait_for(lambda: probe.vibration.get_subscription_count() >= 1, timeout=30), "the monitor did not start"
    bag = tmp_path / "recorded"
    recorder = _start(["frictiondamper_ros.cli.main", "record", "-o", str(bag), "/vibration"])
    log = Lines(recorder)
    try:
        assert wait_for(lambda: probe.vibration.get_subscription_count() >= 2 and log.has("gave its"),
                        timeout=30), f"the recorder did not subscribe or get the parameters:\n{log.lines}"
        chunks = tone_chunks(FREQUENCY, 300.0, SAMPLE_RATE, 40)
        for chunk in chunks[:20]:
            probe.publish(chunk)
        # A change while recording (ros2 param set): the metadata carries it from its time on.
        (result,) = set_parameters(probe, damper__normal_force=CHANGED_FORCE)
        assert result.successful, result.reason
        for chunk in chunks[20:]:
            probe.publish(chunk)
        assert probe.vibration.wait_for_all_acked(rclpy.duration.Duration(seconds=30))
    finally:
        recorder_code = _stop(recorder)
        _stop(monitor)
    assert recorder_code == 0, log.text()
    assert f"recorded /{NODE_NAME}'s" in log.text()
    recorded = RecordedParameters.from_custom_data(BagReader(bag).custom_data)
    assert recorded is not None
    assert recorded.values["sample_rate"] == SAMPLE_RATE and recorded.values["damper.normal_force"] == NORMAL_FORCE
    assert [change.values for change in recorded.changes] == [{"damper.normal_force": CHANGED_FORCE}]

    analysis = analyse_recording(bag)  # no config: the recording's own parameters
    assert analysis.config.sample_rate == SAMPLE_RATE
    assert analysis.config.normal_force == CHANGED_FORCE  # the start-up value, then the change
    # The command line, without --config, the same: its output bag's window records.
    analysed = subprocess.run([sys.executable, "-m", "frictiondamper_ros.cli.main", "analyse", str(bag), "-o",
                               str(tmp_path / "analysed")], capture_output=True, text=True, timeout=120)
    assert analysed.returncode == 0, analysed.stderr
    strongest = keys.mode_key(0, keys.FREQUENCY)
    frequencies = [record.number(strongest) for record in read_diagnostics(tmp_path / "analysed")
                   if strongest in record.values]
    assert frequencies, "no window found the tone"
    # Within one bin (6.25 Hz) of the tone: read with the default 51.2 kHz it would be 4 kHz.
    assert all(abs(f - FREQUENCY) < SAMPLE_RATE / 4096 for f in frequencies)


def test_record_without_a_monitor_says_so_in_one_line(tmp_path: Path, probe, node_processes):
    bag = tmp_path / "recorded"
    recorder = _start(["frictiondamper_ros.cli.main", "record", "-o", str(bag), "/vibration"])
    log = Lines(recorder)
    assert wait_for(lambda: probe.vibration.get_subscription_count() >= 1, timeout=30), "no recorder"
    probe.publish(tone_chunks(FREQUENCY, 1.0, SAMPLE_RATE, 1)[0])
    assert probe.vibration.wait_for_all_acked(rclpy.duration.Duration(seconds=30))
    assert _stop(recorder) == 0, log.text()
    (line,) = [line for line in log.text().splitlines() if "monitor parameters" in line]
    assert f"no {NODE_NAME} on the graph" in line
    assert RecordedParameters.from_custom_data(BagReader(bag).custom_data) is None


class _Endpoint:
    def __init__(self, name: str, namespace: str) -> None:
        self.node_name, self.node_namespace = name, namespace


class _Client:
    def service_is_ready(self) -> bool:
        return False


class _Graph:
    """A node's view of a graph (no DDS): nodes, topics with their types, and each topic's publishers."""

    def __init__(self, nodes, topics) -> None:
        self.nodes, self.topics = nodes, topics

    def get_node_names_and_namespaces(self):
        return self.nodes

    def get_topic_names_and_types(self):
        return [(topic, types) for topic, (types, _) in self.topics.items()]

    def get_publishers_info_by_topic(self, topic):
        return [_Endpoint(*publisher) for publisher in self.topics[topic][1]]

    def create_subscription(self, *args):
        return object()

    def create_timer(self, *args):
        return object()

    def destroy_timer(self, timer) -> None:
        pass

    def create_client(self, *args):
        return _Client()


DIAGNOSTICS = ["diagnostic_msgs/msg/DiagnosticArray"]


def test_monitors_are_the_nodes_named_so_and_those_publishing_their_own_windows():
    from frictiondamper_ros.ros.monitor_parameters import monitor_nodes

    graph = _Graph([("squeal_monitor", "/"), ("left", "/wheels"), ("recorder", "/"), ("other", "/")], {
        "/wheels/left/windows": (DIAGNOSTICS, [("left", "/wheels")]),  # a renamed monitor
        "/other/windows": (["std_msgs/msg/String"], [("other", "/")]),  # not diagnostics
        "/shared/windows": (DIAGNOSTICS, [("recorder", "/")]),  # not its own private topic
    })
    assert monitor_nodes(graph) == ["/squeal_monitor", "/wheels/left"]


def test_several_monitors_are_named_in_one_line_and_the_bag_carries_none():
    from frictiondamper_ros.ros.monitor_parameters import MonitorParameterProbe

    class Writer:
        def __init__(self) -> None:
            self.custom_data: dict[str, str] = {}

        def add_custom_data(self, entries) -> None:
            self.custom_data = entries

    graph = _Graph([("squeal_monitor", "/a"), ("squeal_monitor", "/b")], {})
    writer = Writer()
    note = MonitorParameterProbe(graph).finish(writer)
    assert note == ("several squeal monitors on the graph (/a/squeal_monitor, /b/squeal_monitor): "
                    "the bag carries no monitor parameters")
    assert writer.custom_data == {}
