"""Without ROS (a ``pip install`` without the ``ros`` extra): the offline commands work, the others say what to
install in one line. Every test here runs the command in a child process that cannot import ROS (test/no_ros.py),
so these hold in the ROS environment too."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from no_ros import run_without_ros

from frictiondamper_ros.bag import schema
from frictiondamper_ros.bag.reader import BagReader
from frictiondamper_ros.cli.main import main

from scenario_checks import SMALL

ROOT = Path(__file__).resolve().parents[1]
CURVE_SQUEAL = ROOT / "bags" / "curve_squeal"


def test_analyse_writes_the_same_output_bag_as_with_ros(tmp_path):
    done = run_without_ros(["analyse", str(CURVE_SQUEAL), "-o", "out", "-q"], cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    (here := tmp_path / "here").mkdir()
    assert main(["analyse", str(CURVE_SQUEAL), "-o", str(here / "out"), "-q"]) == 0
    assert (tmp_path / "out" / "out_0.mcap").read_bytes() == (here / "out" / "out_0.mcap").read_bytes()
    topics = BagReader(tmp_path / "out").topics
    assert all(topic.type_description_hash.startswith("RIHS01_") for topic in topics.values()), topics


def test_simulate_info_report_and_the_physics_run(tmp_path):
    (tmp_path / "small.yaml").write_text(yaml.safe_dump(SMALL))
    for arguments in (["simulate", "small.yaml", "-o", "small"], ["info", "small"], ["info", str(CURVE_SQUEAL)],
                      ["analyse", "small", "-o", "out", "-q"], ["report", "out", "--out", "charts", "--csv-only"],
                      ["squeal", "--normal-force", "100", "--minimum-force", "100", "--json"],
                      ["evaluate", "--friction", "0.5", "--gamma", "0.7", "--ratio", "0.5"]):
        done = run_without_ros(arguments, cwd=tmp_path)
        assert done.returncode == 0, (arguments, done.stderr)
    assert {topic.type_description_hash[:7] for topic in BagReader(tmp_path / "small").topics.values()} == {"RIHS01_"}
    assert (tmp_path / "charts" / "report_windows.csv").is_file()


@pytest.mark.parametrize("arguments", [["demo"], ["demo", "--closed-loop"], ["play", str(CURVE_SQUEAL)],
                                       ["record", "/vibration", "-o", "recorded"]], ids=" ".join)
def test_what_needs_ros_says_what_to_install_in_one_line_and_exits_2(tmp_path, arguments):
    done = run_without_ros(arguments, cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    (line,) = done.stderr.splitlines()  # one line: no progress line claiming to replay, no traceback
    assert line.startswith(f"frictiondamper {arguments[0]}: needs ROS 2 Jazzy (rclpy"), line
    assert "pip install" in line and "/opt/ros/jazzy/setup.bash" in line, line
    assert sorted(path.name for path in tmp_path.iterdir()) == ["no_ros_prefix"]  # nothing written


@pytest.mark.ros
def test_the_shipped_definitions_are_the_installed_jazzy_files():
    pytest.importorskip("std_msgs")
    shipped = sorted(path for path in schema.SHIPPED_INTERFACES.rglob("*") if path.parent.name == "msg")
    assert len(shipped) == 22  # 11 types (.msg + .json) the package writes, their dependencies included
    for path in shipped:
        package = path.parent.parent.name
        installed = schema.package_share_directory(package) / "msg" / path.name
        assert installed.read_bytes() == path.read_bytes(), path
