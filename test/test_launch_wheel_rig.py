"""launch/wheel_rig.launch.py against the stand-ins of test_launch.py: the rig alone, or with a monitor."""

from __future__ import annotations

import importlib.util

import pytest
from test_launch import (
    ROOT,
    SHARE,
    _nodes,
    launch_file,  # noqa: F401 -- the fixture that installs the stand-ins
)

LAUNCH_FILE = ROOT / "launch" / "wheel_rig.launch.py"


@pytest.fixture
def rig_launch(launch_file):  # noqa: F811
    spec = importlib.util.spec_from_file_location("wheel_rig_launch", LAUNCH_FILE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_default_is_the_rig_with_its_installed_parameters(rig_launch):
    (node,) = _nodes(rig_launch)
    assert (node["package"], node["executable"], node["name"]) == ("frictiondamper_ros", "wheel_rig", "wheel_rig")
    assert node["parameters"] == [f"{SHARE}/config/wheel_rig.yaml"]


def test_monitor_with_control(rig_launch):
    rig, monitor = _nodes(rig_launch, monitor="true", control="true", log_level="debug")
    assert monitor["executable"] == "squeal_monitor"
    assert monitor["parameters"] == [f"{SHARE}/config/squeal_monitor.yaml", {"control.enabled": True}]
    assert rig["ros_arguments"] == monitor["ros_arguments"] == ["--log-level", "debug"]


def test_a_missing_parameter_file_stops_the_launch(rig_launch, tmp_path):
    with pytest.raises(FileNotFoundError, match=r"params_file: .*nope.yaml: no such parameter file"):
        _nodes(rig_launch, params_file=str(tmp_path / "nope.yaml"))


def test_installed_by_colcon(colcon_install):
    assert (colcon_install / "share" / "frictiondamper_ros" / "launch" / LAUNCH_FILE.name).read_bytes() == \
        LAUNCH_FILE.read_bytes()
    assert (colcon_install / "lib" / "frictiondamper_ros" / "wheel_rig").exists()


