"""launch/squeal_monitor.launch.py: installed, parses, and starts the right nodes for its arguments.

``launch`` and ``launch_ros`` cannot be installed here, so the file is evaluated against small stand-ins with the
signatures of the Jazzy API it uses (``LaunchDescription``, ``DeclareLaunchArgument``, ``OpaqueFunction``,
``LaunchConfiguration``, ``PathJoinSubstitution``, ``launch_ros.actions.Node``, ``FindPackageShare``). They record
what the file builds; the test then checks the executable, names, namespaces, parameters and ROS arguments. The
same file was run under the real launch and launch_ros (jazzy branches) in a scratch environment (see the note on
issue 16).
"""

from __future__ import annotations

import importlib.util
import sys
import types
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LAUNCH_FILE = ROOT / "launch" / "squeal_monitor.launch.py"
SHARE = str(ROOT)  # the checkout holds config/ as the installed share directory does: the files the launch checks


class _Recorded:
    """An action or substitution that keeps its constructor arguments."""

    def __init__(self, *args, **kwargs) -> None:
        self.args, self.kwargs = args, kwargs


class _LaunchConfiguration(_Recorded):
    def perform(self, context) -> str:
        return context.launch_configurations[self.args[0]]


class _PathJoin(_Recorded):
    def perform(self, context) -> str:
        return "/".join(part if isinstance(part, str) else part.perform(context) for part in self.args[0])


class _FindPackageShare(_Recorded):
    def perform(self, context) -> str:
        assert self.args[0] == "frictiondamper_ros"
        return SHARE


class _Context:
    def __init__(self, configurations: dict[str, str]) -> None:
        self.launch_configurations = configurations


def _module(name: str, **attributes) -> types.ModuleType:
    module = types.ModuleType(name)
    module.__dict__.update(attributes)
    return module


@pytest.fixture
def launch_file(monkeypatch):
    """The launch file's module, imported against the stand-ins."""
    stand_ins = {
        "launch": _module("launch", LaunchDescription=_Recorded),
        "launch.actions": _module("launch.actions", DeclareLaunchArgument=_Recorded, OpaqueFunction=_Recorded),
        "launch.substitutions": _module("launch.substitutions", LaunchConfiguration=_LaunchConfiguration,
                                        PathJoinSubstitution=_PathJoin),
        "launch_ros": _module("launch_ros"),
        "launch_ros.actions": _module("launch_ros.actions", Node=_Recorded),
        "launch_ros.substitutions": _module("launch_ros.substitutions", FindPackageShare=_FindPackageShare),
    }
    for name, module in stand_ins.items():
        monkeypatch.setitem(sys.modules, name, module)
    spec = importlib.util.spec_from_file_location("squeal_monitor_launch", LAUNCH_FILE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _nodes(launch_file, **arguments):
    """Declare the arguments as ``ros2 launch`` does (defaults, then the command line) and run the OpaqueFunction."""
    description = launch_file.generate_launch_description()
    (entities,) = description.args
    declared = [e for e in entities if "default_value" in e.kwargs]
    opaque = [e for e in entities if "function" in e.kwargs]
    context = _Context({})
    for argument in declared:
        default = argument.kwargs["default_value"]
        context.launch_configurations[argument.args[0]] = default if isinstance(default, str) else default.perform(
            context)
    context.launch_configurations.update(arguments)
    (function,) = opaque
    return [node.kwargs for node in function.kwargs["function"](context)]


def test_arguments_are_the_documented_ones(launch_file):
    (entities,) = launch_file.generate_launch_description().args
    names = [e.args[0] for e in entities if "default_value" in e.kwargs]
    assert names == ["params_file", "namespace", "wheels", "log_level"]


def test_default_is_one_monitor_with_the_installed_parameters(launch_file):
    (node,) = _nodes(launch_file)
    assert (node["package"], node["executable"], node["name"]) == ("frictiondamper_ros", "squeal_monitor",
                                                                  "squeal_monitor")
    assert node["namespace"] == ""
    assert node["parameters"] == [f"{SHARE}/config/squeal_monitor.yaml"]
    assert node["ros_arguments"] == ["--log-level", "info"]


def test_one_monitor_per_wheel_in_its_own_namespace(launch_file, tmp_path):
    mine = tmp_path / "mine.yaml"
    mine.write_text((ROOT / "config" / "squeal_monitor.yaml").read_text())
    nodes = _nodes(launch_file, wheels="[front_left, front_right]", namespace="/bogie1",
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
        _nodes(launch_file, wheels=wheels)


def test_a_missing_parameter_file_stops_the_launch(launch_file, tmp_path):
    # launch_ros would warn and start the monitor with its defaults; an exception in the OpaqueFunction makes launch
    # stop with the reason ("Caught exception in launch (see debug for traceback): params_file: ...").
    with pytest.raises(FileNotFoundError, match=r"params_file: .*nope.yaml: no such parameter file"):
        _nodes(launch_file, params_file=str(tmp_path / "nope.yaml"))


def test_installed_by_colcon(colcon_install):
    installed = colcon_install / "share" / "frictiondamper_ros" / "launch" / LAUNCH_FILE.name
    assert installed.read_bytes() == LAUNCH_FILE.read_bytes()
