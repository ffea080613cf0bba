"""launch/squeal_monitor.launch.py: installed, parses, and starts the right nodes for its arguments.

``launch`` and ``launch_ros`` cannot be installed here, so the file is evaluated against the stand-ins of
launch_stand_ins.py (the signatures of the Jazzy API it uses). They record what the file builds; the test then checks
the executable, names, namespaces, parameters and ROS arguments. The same file was run under the real launch and
launch_ros (jazzy branches) in a scratch environment (see the note on issue 16).
"""

from __future__ import annotations

import pytest

from launch_stand_ins import ROOT, SHARE, launch_nodes, load_launch_file

LAUNCH_FILE = ROOT / "launch" / "squeal_monitor.launch.py"


@pytest.fixture
def launch_file(monkeypatch):
    """The launch file's module, imported against the stand-ins."""
    return load_launch_file(monkeypatch, LAUNCH_FILE, "squeal_monitor_launch")


def test_arguments_are_the_documented_ones(launch_file):
    (entities,) = launch_file.generate_launch_description().args
    names = [e.args[0] for e in entities if "default_value" in e.kwargs]
    assert names == ["params_file", "namespace", "wheels", "log_level"]


def test_default_is_one_monitor_with_the_installed_parameters(launch_file):
    (node,) = launch_nodes(launch_file)
    assert (node["package"], node["executable"], node["name"]) == ("frictiondamper_ros", "squeal_monitor",
                                                                  "squeal_monitor")
    assert node["namespace"] == ""
    assert node["parameters"] == [f"{SHARE}/config/squeal_monitor.yaml"]
    assert node["ros_arguments"] == ["--log-level", "info"]


def test_one_monitor_per_wheel_in_its_own_namespace(launch_file, tmp_path):
    mine = tmp_path / "mine.yaml"
    mine.write_text((ROOT / "config" / "squeal_monitor.yaml").read_text())
    nodes = launch_nodes(launch_file, wheels="[front_left, front_right]", namespace="/bogie1",
                         params_file=str(mine), log_level="debug")
    assert [n["namespace"] for n in nodes] == ["bogie1/front_left", "bogie1/front_right"]
    assert [n["parameters"] for n in nodes] == [[str(mine), {"hardware_id": "front_left"}],
                                                 [str(mine), {"hardware_id": "front_right"}]]
    assert all(n["executable"] == "squeal_monitor" for n in nodes)
    assert all(n["ros_arguments"] == ["--log-level", "debug"] for n in nodes)
    # No remapping: the relative `vibration` resolves in each wheel's namespace (bogie1/front_left/vibration).
    assert all("remappings" not in n for n in nodes)


@pytest.mark.parametrize("wheels", ["[1a]", "[a, a]", "[a/b]", "[{x: 1}]"])
def test_bad_wheel_names_are_refused(launch_file, wheels):
    with pytest.raises(ValueError, match="wheels"):
        launch_nodes(launch_file, wheels=wheels)


def test_a_missing_parameter_file_stops_the_launch(launch_file, tmp_path):
    # launch_ros would warn and start the monitor with its defaults; an exception in the OpaqueFunction makes launch
    # stop with the reason ("Caught exception in launch (see debug for traceback): params_file: ...").
    with pytest.raises(FileNotFoundError, match=r"params_file: .*nope.yaml: no such parameter file"):
        launch_nodes(launch_file, params_file=str(tmp_path / "nope.yaml"))


def test_installed_by_colcon(colcon_install):
    installed = colcon_install / "share" / "frictiondamper_ros" / "launch" / LAUNCH_FILE.name
    assert installed.read_bytes() == LAUNCH_FILE.read_bytes()
