"""``frictiondamper calibrate`` on the bundled rig run (truth in its metadata) and on bad input."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from frictiondamper_ros.bag.reader import BagReader
from frictiondamper_ros.cli.main import main
from frictiondamper_ros.scenario.rig_recording import rig_truth

BAGS = Path(__file__).resolve().parents[1] / "bags"
RUN = BAGS / "calibration"


@pytest.fixture(scope="module")
def truth():
    with BagReader(RUN) as reader:
        return rig_truth(reader.custom_data)


@pytest.fixture(scope="module")
def calibrated(tmp_path_factory):
    import contextlib
    import io

    folder = tmp_path_factory.mktemp("calibrate")
    output = folder / "calibrated.yaml"
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        status = main(["calibrate", str(RUN), "--config", str(RUN / "monitor.yaml"), "--json", "-o", str(output),
                       "--plot", str(folder / "plots")])
    return status, json.loads(out.getvalue()), output


def test_the_rig_run_is_calibrated_to_its_truth(calibrated, truth):
    """μs within 5 % and ζ_n within 10 % of the rig's (issue 23's targets), each error within 3 σ or 1 %."""
    status, result, _ = calibrated
    assert status == 0 and result["force_source"] == "/damper/applied_normal_force"
    for name, true in (("damper.static_friction_coefficient", truth["ring.static_friction_coefficient"]),
                       ("excitation.negative_damping_ratio", truth["excitation.negative_damping_ratio"])):
        entry = result["parameters"][name]
        assert entry["status"] == "identified", entry["reason"]
        error = abs(entry["value"] - true)
        assert error <= max(3 * entry["sigma"], 0.01 * true), (name, entry, true)
    mu_d = result["parameters"]["damper.dynamic_friction_coefficient"]
    assert mu_d["status"] == "held" and "configured ratio" in mu_d["reason"]
    # the balance weighs μd as well: μs identified with μd held says the ratio it rests on
    assert result["parameters"]["damper.static_friction_coefficient"]["reason"].endswith("μd/μs = 0.7 as configured")
    assert result["parameters"]["damper.static_friction_coefficient"]["configured"] == 0.5
    (event,) = result["events"]
    assert [p["applied_force"] for p in event["plateaus"]] == pytest.approx([100.0, 60.0], rel=1e-3)
    assert result["fit"]["status"] == "good"
    law = result["fit"]["friction_law"]  # the rig's Coulomb ring: its plateaus are scaled copies
    assert law["status"] == "consistent" and law["dof"] == 2 and law["chi2"] <= law["limit"], law
    assert result["predictions"]["residual_amplitude"] == pytest.approx(event["plateaus"][0]["amplitude"], rel=0.05)


def test_the_parameter_file_loads_into_the_monitor(calibrated):
    from frictiondamper_ros.monitor import MonitorConfig, load_parameter_file
    from frictiondamper_ros.monitor.calibration import monitor_parameters

    _, result, output = calibrated
    values = load_parameter_file(output)
    assert values["damper.static_friction_coefficient"] == result["parameters"][
        "damper.static_friction_coefficient"]["value"]
    config = MonitorConfig.from_parameters(monitor_parameters(values))
    assert config.damper.static_friction_coefficient == pytest.approx(0.3, rel=0.05)


def test_an_existing_output_is_bad_input(calibrated, capsys):
    _, _, output = calibrated
    assert main(["calibrate", str(RUN), "-o", str(output)]) == 2
    assert "exists" in capsys.readouterr().err


def test_the_configuration_the_numbers_rest_on_is_said(calibrated, capsys):
    """ζ_n is the growth plus the configured damping: without --config the defaults (here a ring damped at 1 %, the
    rig's at 0) give another ζ_n, so the output names its configuration and says when it is only assumed."""
    _, result, _ = calibrated
    assert result["configuration"].startswith(f"configuration: {RUN / 'monitor.yaml'} (wheel 20 kg, 3200 Hz")
    assert main(["calibrate", str(RUN)]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert first.startswith("configuration: the package defaults, no --config") and "assumed, not measured" in first


def test_no_squeal_exits_1_and_says_so(capsys):
    assert main(["calibrate", str(BAGS / "rolling_no_squeal"), "--json"]) == 1
    result = json.loads(capsys.readouterr().out)
    entry = result["parameters"]["damper.static_friction_coefficient"]
    assert entry["value"] is None and entry["status"] == "not identifiable" and "no squeal" in entry["reason"]


def test_a_modulated_squeal_is_nothing_identifiable(capsys):
    """bags/curve_squeal (a synthetic squeal with 15 % amplitude modulation, not the coupled model's): the onset fits
    poorly and the level never settles: exit 1, and the table says why."""
    assert main(["calibrate", str(BAGS / "curve_squeal")]) == 1
    out = capsys.readouterr().out
    assert "never settled" in out and "poor fit" in out
    assert "friction law not checked: no event with two plateaus" in out, out


@pytest.mark.parametrize("args", [["/nonexistent/bag"], [str(RUN), "--config", "/nonexistent.yaml"]],
                         ids=["missing-bag", "missing-config"])
def test_bad_input_exits_2_with_one_line(args, capsys):
    assert main(["calibrate", *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("frictiondamper calibrate: ") and err.count("\n") == 1


def test_plot_draws_the_fit_and_the_forces(calibrated):
    pytest.importorskip("matplotlib")
    _, _, output = calibrated
    pngs = sorted((output.parent / "plots").glob("*.png"))
    assert [p.name for p in pngs] == ["calibration_fit.png", "calibration_forces.png"]
    assert all(p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 10_000 for p in pngs)


def test_squeal_takes_the_calibrated_file(calibrated, capsys):
    """`squeal --params-file calibrated.yaml` at the recording's first force predicts its first plateau (the
    simulator's answer there: that residual sits on the break-away jump; 2 %: its ±1.5 % irregularity)."""
    _, result, output = calibrated
    plateau = result["events"][0]["plateaus"][0]
    capsys.readouterr()
    assert main(["squeal", "--normal-force", str(plateau["applied_force"]), "--params-file", str(output),
                 "--json"]) == 0
    point = json.loads(capsys.readouterr().out)["normal_forces"][0]
    assert point["residual_amplitude"] == pytest.approx(plateau["amplitude"], rel=0.02)


def test_a_clipping_accelerometer_is_found_in_the_recording(tmp_path, capsys):
    """bags/calibration re-written with its samples clipped at half the recording's peak (a saturating sensor):
    the plateau windows are flagged, μs is not identifiable and says why; ζ_n (the onset, below the clip) still is."""
    import numpy as np

    from frictiondamper_ros.bag import cdr
    from frictiondamper_ros.bag.writer import BagWriter

    with BagReader(RUN) as reader:
        items = list(reader.messages(topics=["/vibration", "/damper/applied_normal_force"], deserialize=False))
    peak = max(float(np.abs(cdr.decode_float32_multi_array(m.data).data).max()) for m in items
               if m.topic == "/vibration")
    clipped = tmp_path / "clipped"
    with BagWriter(clipped) as bag:
        bag.add_topic("/vibration", "std_msgs/msg/Float32MultiArray")
        bag.add_topic("/damper/applied_normal_force", "std_msgs/msg/Float64")
        for m in items:
            data = m.data
            if m.topic == "/vibration":
                samples = np.clip(cdr.decode_float32_multi_array(m.data).data, -0.5 * peak, 0.5 * peak)
                data = cdr.float32_multi_array(samples.astype(np.float32), "samples")
            bag.write(m.topic, data, m.log_time_ns, m.publish_time_ns)
    assert main(["calibrate", str(clipped), "--config", str(RUN / "monitor.yaml"), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    mu = result["parameters"]["damper.static_friction_coefficient"]
    assert mu["value"] is None and "saturating sensor" in mu["reason"]
    assert result["parameters"]["excitation.negative_damping_ratio"]["status"] == "identified"
