"""``frictiondamper evaluate`` and ``frictiondamper optimum``: JSON keys, tables, and one-line input errors."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from frictiondamper_ros.cli.main import main
from frictiondamper_ros.physics.parameters import OperatingPoint
from frictiondamper_ros.physics.simulation.periodic_orbits import periodic_orbit

REPO = Path(__file__).resolve().parents[1]
CONFIG = REPO / "config" / "squeal_monitor.yaml"


def run(capsys, *argv: str) -> tuple[int, str, str]:
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def run_json(capsys, *argv: str) -> dict:
    status, out, err = run(capsys, *argv, "--json")
    assert status == 0, err
    assert err == ""
    return json.loads(out)


def test_evaluate_json_keys_and_values(capsys):
    data = run_json(capsys, "evaluate", "--friction", "0.7", "--ratio", "0.5", "--damping-ratio", "0.1")
    for key in ("regime", "e_d", "friction_threshold", "floquet_multipliers", "stable", "tau1", "tau2",
                "lockups_per_period", "method"):
        assert key in data
    assert data["regime"] == "stick-slip"
    assert data["e_d"] == pytest.approx(periodic_orbit(OperatingPoint(0.7, 1.0, 0.5, 0.1)).e_d, rel=1e-9)
    assert all(len(pair) == 2 and all(isinstance(v, float) for v in pair) for pair in data["floquet_multipliers"])
    assert data["stable"] is True


def test_evaluate_uncertain_has_both_branches(capsys):
    data = run_json(capsys, "evaluate", "--friction", "0.7", "--gamma", "0.7")
    assert data["regime"] == "uncertain"
    assert data["branches"]["sliding"]["regime"] == "sliding"
    assert data["branches"]["stick_slip"]["regime"] == "stick-slip"
    assert data["branches"]["sliding"]["e_d"] > data["e_d"]


def test_evaluate_dimensional(capsys):
    data = run_json(capsys, "evaluate", "--mass", "2", "--natural-frequency", "800", "--damping-ratio", "0.01",
                    "--friction-coefficient", "0.5", "--dynamic-friction-coefficient", "0.35", "--normal-force",
                    "300", "--frequency", "2000", "--acceleration-amplitude", "300")
    for key in ("regime", "e_d", "energy_per_cycle", "power", "optimal_normal_force", "max_power",
                "sliding_onset_normal_force", "full_stick_normal_force", "floquet_multipliers", "stable"):
        assert key in data
    assert data["power"] == pytest.approx(data["energy_per_cycle"] * 2000)
    assert data["r"] == pytest.approx(0.4)
    # Same through the other amplitude forms.
    w = 2 * math.pi * 2000
    for flag, value in (("--displacement-amplitude", 300 / w**2), ("--velocity-amplitude", 300 / w)):
        other = run_json(capsys, "evaluate", "--mass", "2", "--natural-frequency", "800", "--damping-ratio", "0.01",
                         "--friction-coefficient", "0.5", "--dynamic-friction-coefficient", "0.35",
                         "--normal-force", "300", "--frequency", "2000", flag, repr(value))
        assert other["energy_per_cycle"] == pytest.approx(data["energy_per_cycle"], rel=1e-12)


def test_evaluate_with_config_file_and_override(capsys, tmp_path):
    base = run_json(capsys, "evaluate", "--config", str(CONFIG), "--frequency", "2000", "--acceleration-amplitude",
                    "300")
    explicit = run_json(capsys, "evaluate", "--mass", "2", "--natural-frequency", "800", "--damping-ratio", "0.01",
                        "--friction-coefficient", "0.5", "--dynamic-friction-coefficient", "0.35",
                        "--normal-force", "1500", "--frequency", "2000", "--acceleration-amplitude", "300")
    assert base == explicit
    override = run_json(capsys, "evaluate", "--config", str(CONFIG), "--normal-force", "300", "--frequency", "2000",
                        "--acceleration-amplitude", "300")
    assert override["normal_force"] == 300.0
    bad = tmp_path / "bad.yaml"
    bad.write_text("squeal_monitor:\n  ros__parameters:\n    damper:\n      mass: -2\n")
    status, _, err = run(capsys, "evaluate", "--config", str(bad), "--natural-frequency", "800", "--damping-ratio",
                         "0", "--friction-coefficient", "0.5", "--normal-force", "10", "--frequency", "2000",
                         "--acceleration-amplitude", "300")
    assert status == 2
    assert err.strip() == "frictiondamper evaluate: --mass must be in (0, inf) kg, got '-2'"
    status, _, err = run(capsys, "evaluate", "--config", str(tmp_path / "missing.yaml"), "--frequency", "2000")
    assert status == 2
    assert err.count("\n") == 1 and "--config cannot be read" in err


def test_optimum_json_keys_and_values(capsys):
    data = run_json(capsys, "optimum")
    assert {"friction_opt", "e_d_max", "regime"} <= set(data)
    assert (data["friction_opt"], data["e_d_max"]) == pytest.approx((math.sqrt(2) / math.pi, 4 / math.pi))
    data = run_json(capsys, "optimum", "--gamma", "0.5")
    assert data["ambiguous"] is True
    assert data["sliding_branch"]["e_d_max"] == pytest.approx(4 / math.pi)
    data = run_json(capsys, "optimum", "--ratio", "0.95", "--damping-ratio", "0.7")
    assert data["method"] == "numerical (stick-slip)"
    data = run_json(capsys, "optimum", "--config", str(CONFIG), "--frequency", "2000", "--velocity-amplitude", "0.02")
    assert {"optimal_normal_force", "max_power", "max_energy_per_cycle"} <= set(data)


def test_tables_without_json(capsys):
    status, out, _ = run(capsys, "evaluate", "--friction", "0.3")
    assert status == 0
    assert out.splitlines()[0].split() == ["regime", "sliding"]
    status, out, _ = run(capsys, "optimum", "--config", str(CONFIG), "--frequency", "2000", "--velocity-amplitude",
                         "0.02")
    assert status == 0
    assert any(line.startswith("optimal_normal_force") and line.endswith(" N") for line in out.splitlines())


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["evaluate", "--friction", "0"], "--friction must be in (0, inf), got '0'"),
        (["evaluate", "--friction", "-0.5"], "--friction must be in (0, inf), got '-0.5'"),
        (["evaluate", "--friction", "0.3", "--damping-ratio", "1"], "--damping-ratio must be in [0, 1), got '1'"),
        (["evaluate", "--friction", "0.3", "--ratio", "-1"], "--ratio must be in [0, inf), got '-1'"),
        (["evaluate", "--friction", "0.3", "--gamma", "0"], "--gamma must be in (0, 1], got '0'"),
        (["evaluate", "--friction", "0.3", "--gamma", "1.5"], "--gamma must be in (0, 1], got '1.5'"),
        (["evaluate", "--friction", "nan"], "--friction must be in (0, inf), got 'nan'"),
        (["evaluate", "--friction", "0.3", "--ratio", "NaN"], "--ratio must be in [0, inf), got 'NaN'"),
        (["evaluate", "--friction", "abc"], "--friction must be a number in (0, inf), got 'abc'"),
        (["evaluate"], "--friction is required: a number in (0, inf)"),
        (["evaluate", "--mass", "2", "--natural-frequency", "800", "--damping-ratio", "0.01",
          "--friction-coefficient", "0.5", "--normal-force", "100", "--frequency", "2000"],
         "an amplitude is required: --displacement-amplitude M, --velocity-amplitude M_S or "
         "--acceleration-amplitude M_S2, in (0, inf)"),
        (["evaluate", "--mass", "2", "--natural-frequency", "800", "--damping-ratio", "0.01",
          "--friction-coefficient", "0.5", "--dynamic-friction-coefficient", "0.6", "--normal-force", "100",
          "--frequency", "2000", "--velocity-amplitude", "0.01"],
         "--dynamic-friction-coefficient must be in (0, 0.5], got '0.6'"),
        (["evaluate", "--mass", "2", "--natural-frequency", "800", "--damping-ratio", "0.01",
          "--friction-coefficient", "0.5", "--normal-force", "-1", "--frequency", "2000",
          "--velocity-amplitude", "0.01"], "--normal-force must be in (0, inf) N, got '-1'"),
        (["optimum", "--damping-ratio", "1.0"], "--damping-ratio must be in [0, 1), got '1.0'"),
        (["optimum", "--gamma", "nan"], "--gamma must be in (0, 1], got 'nan'"),
        (["optimum", "--ratio", "-0.1"], "--ratio must be in [0, inf), got '-0.1'"),
        (["optimum", "--mass", "2", "--natural-frequency", "800", "--damping-ratio", "0.01",
          "--friction-coefficient", "0.5", "--frequency", "2000"],
         "an amplitude is required: --displacement-amplitude M, --velocity-amplitude M_S or "
         "--acceleration-amplitude M_S2, in (0, inf)"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, argv, message):
    status, out, err = run(capsys, *argv, "--json")
    assert status == 2
    assert out == ""
    command = argv[0]
    assert err == f"frictiondamper {command}: {message}\n"


def test_installed_entry_point_runs():
    env = dict(os.environ, ROS_DOMAIN_ID=os.environ.get("ROS_DOMAIN_ID", "42"))
    done = subprocess.run([sys.executable, "-m", "frictiondamper_ros.cli.main", "evaluate", "--friction", "-1"],
                          capture_output=True, text=True, env=env, timeout=120, check=False)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1
    assert "Traceback" not in done.stderr
    done = subprocess.run([sys.executable, "-m", "frictiondamper_ros.cli.main", "optimum", "--json"],
                          capture_output=True, text=True, env=env, timeout=120, check=True)
    assert json.loads(done.stdout)["regime"] == "sliding"
