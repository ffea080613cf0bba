"""launch/wheel_rig.launch.py against the stand-ins of launch_stand_ins.py: the rig alone, or with a monitor."""

from __future__ import annotations

import pytest

from launch_stand_ins import ROOT, SHARE, launch_nodes, load_launch_file

LAUNCH_FILE = ROOT / "launch" / "wheel_rig.launch.py"


@pytest.fixture
def rig_launch(monkeypatch):
    return load_launch_file(monkeypatch, LAUNCH_FILE, "wheel_rig_launch")


def test_default_is_the_rig_with_its_installed_parameters(rig_launch):
    (node,) = launch_nodes(rig_launch)
    assert (node["package"], node["executable"], node["name"]) == ("frictiondamper_ros", "wheel_rig", "wheel_rig")
    assert node["parameters"] == [f"{SHARE}/config/wheel_rig.yaml"]


def test_monitor_with_control(rig_launch):
    rig, monitor = launch_nodes(rig_launch, monitor="true", control="true", log_level="debug")
    assert monitor["executable"] == "squeal_monitor"
    assert monitor["parameters"] == [f"{SHARE}/config/squeal_monitor.yaml", {"control.enabled": True}]
    assert rig["ros_arguments"] == monitor["ros_arguments"] == ["--log-level", "debug"]


def test_a_missing_parameter_file_stops_the_launch(rig_launch, tmp_path):
    with pytest.raises(FileNotFoundError, match=r"params_file: .*nope.yaml: no such parameter file"):
        launch_nodes(rig_launch, params_file=str(tmp_path / "nope.yaml"))


def test_installed_by_colcon(colcon_install):
    assert (colcon_install / "share" / "frictiondamper_ros" / "launch" / LAUNCH_FILE.name).read_bytes() == \
        LAUNCH_FILE.read_bytes()
    assert (colcon_install / "lib" / "frictiondamper_ros" / "wheel_rig").exists()


