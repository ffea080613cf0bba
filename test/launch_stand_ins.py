"""Stand-ins for ``launch`` and ``launch_ros``, which cannot be installed here, to evaluate the package's launch files.

They have the signatures of the Jazzy API the files use (``LaunchDescription``, ``DeclareLaunchArgument``,
``OpaqueFunction``, ``LaunchConfiguration``, ``PathJoinSubstitution``, ``launch_ros.actions.Node``,
``FindPackageShare``) and record what a file builds, for test_launch.py and test_launch_wheel_rig.py to check.
"""

from __future__ import annotations

import importlib.util
import sys
import types
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: Where FindPackageShare("frictiondamper_ros") points.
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


def load_launch_file(monkeypatch, path: Path, name: str) -> types.ModuleType:
    """The launch file at ``path`` as module ``name``, imported against the stand-ins (undone after the test)."""
    stand_ins = {
        "launch": _module("launch", LaunchDescription=_Recorded),
        "launch.actions": _module("launch.actions", DeclareLaunchArgument=_Recorded, OpaqueFunction=_Recorded),
        "launch.substitutions": _module("launch.substitutions", LaunchConfiguration=_LaunchConfiguration,
                                        PathJoinSubstitution=_PathJoin),
        "launch_ros": _module("launch_ros"),
        "launch_ros.actions": _module("launch_ros.actions", Node=_Recorded),
        "launch_ros.substitutions": _module("launch_ros.substitutions", FindPackageShare=_FindPackageShare),
    }
    for module_name, module in stand_ins.items():
        monkeypatch.setitem(sys.modules, module_name, module)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def launch_nodes(launch_file, **arguments):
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
