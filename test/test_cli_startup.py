"""Start-up: importing the package or the command line loads none of the heavy dependencies (issue 24).

Timings are benchmarks/bench_startup.py's; here only what is loaded, each check in a fresh interpreter.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from record_start import record_until_node

BAGS = Path(__file__).resolve().parents[1] / "bags"
#: What a bare start must not load: the optimizer (physics), ROS and the plotting library.
HEAVY = ("scipy.optimize", "rclpy", "matplotlib")

PROBE = """
import json, sys
{body}
print(json.dumps(sorted(sys.modules)))
"""
#: What ``frictiondamper record`` must not load before it records: the monitor's parameter probe needs the parameter
#: table, not the physics, the signal processing or the optimizer they import.
PHYSICS = ("scipy.optimize", "frictiondamper_ros.physics", "frictiondamper_ros.signals")


def loaded_after(body: str) -> set[str]:
    done = subprocess.run([sys.executable, "-c", PROBE.format(body=body)], capture_output=True, text=True,
                          timeout=120, check=True)
    return set(json.loads(done.stdout.strip().splitlines()[-1]))


def heavy(modules: set[str], kinds: tuple[str, ...] = HEAVY) -> list[str]:
    return sorted(m for m in modules if any(m == h or m.startswith(h + ".") for h in kinds))


@pytest.mark.parametrize("body", [
    "import frictiondamper_ros",
    "import frictiondamper_ros.cli.main",
    "import frictiondamper_ros.physics, frictiondamper_ros.physics.parameters, frictiondamper_ros.bag",
    # --help builds every subcommand's parser: their modules load, their work does not.
    "from frictiondamper_ros.cli.main import main\ntry:\n    main(['--help'])\nexcept SystemExit:\n    pass",
    "from frictiondamper_ros.cli.main import main\ntry:\n    main(['--version'])\nexcept SystemExit:\n    pass",
    f"from frictiondamper_ros.cli.main import main\nmain(['info', {str(BAGS / 'curve_squeal')!r}])",
], ids=["package", "cli-entry", "physics-and-bag", "help", "version", "info"])
def test_start_loads_no_optimizer_ros_or_plotting(body):
    assert heavy(loaded_after(body)) == []


def test_the_probe_sees_what_is_loaded():
    """The check fails where the heavy modules are loaded: the physics' top-level API on first use does load
    scipy.optimize, and the probe reports it."""
    assert "scipy.optimize" in heavy(loaded_after("from frictiondamper_ros.physics import solve_steady_state"))


def test_the_monitor_parameter_probe_loads_no_physics():
    """The recorder's probe reads the monitor's parameter table (names, types, ranges) and the recorded-parameters
    format; validating a whole configuration, which needs the physics, waits until a recording is finished."""
    body = "import frictiondamper_ros.ros.monitor_parameters, frictiondamper_ros.monitor.recorded_parameters"
    assert heavy(loaded_after(body), PHYSICS) == []


@pytest.mark.ros
def test_record_loads_no_physics_before_it_records(tmp_path):
    loaded = loaded_after(record_until_node(str(tmp_path / "never_written")))
    assert "frictiondamper_ros.ros.monitor_parameters" in loaded  # the probe was reached
    assert heavy(loaded, PHYSICS) == []
    assert not (tmp_path / "never_written").exists()


def test_the_probe_validates_a_monitors_values_once_and_says_why_they_are_invalid(monkeypatch):
    """A split recording asks the probe at every file it closes: the start-up values (which do not change) are
    validated as a configuration once, and an invalid one is named."""
    from frictiondamper_ros.monitor import config
    from frictiondamper_ros.ros.monitor_parameters import _Query

    calls = []
    validate = config.MonitorConfig.from_parameters
    monkeypatch.setattr(config.MonitorConfig, "from_parameters",
                        staticmethod(lambda values: calls.append(values) or validate(values)))
    good = _Query("/squeal_monitor", None, None, values={"sample_rate": 51200.0})
    assert [good.configuration_error() for _ in range(3)] == [None, None, None] and len(calls) == 1
    bad = _Query("/squeal_monitor", None, None, values={"sample_rate": -1.0})
    assert "sample_rate" in bad.configuration_error() and bad.configuration_error() and len(calls) == 2
