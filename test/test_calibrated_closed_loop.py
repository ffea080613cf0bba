"""Closed loop with live calibration (issue 23 item 4): the monitor's μs 40 % above the rig's; the first event's
calibration brings the steady command of a held squeal to the correctly configured monitor's.

Tolerance: 5 % (the issue's). The steady force is N_opt at the held amplitude, ∝ 1/μs, so the calibrated μs's
error (0.3 ± 1 % here, test_physics_calibration) is what separates the two; uncalibrated, the 40 % error moves it by
~20 % (the held amplitude moves too), which the test also checks, so that it can fail.
"""

from __future__ import annotations

import pytest

from frictiondamper_ros.scenario.calibrated_loop import run_calibrated_loop

RIG = {"seed": 11, "initial_amplitude": 1e-10, "excitation.negative_damping_ratio": 0.0014,
       "ring.static_friction_coefficient": 0.3, "ring.dynamic_friction_coefficient": 0.21,
       "actuator.initial_force": 100.0, "noise.sensor_rms": 3.0}


def steady_force(mu_s: float, calibrate: bool) -> tuple[float, tuple[float, ...]]:
    monitor = {"damper.damping_ratio": 0.0, "damper.normal_force": 100.0, "control.min_force": 5.0,
               "control.max_force": 3000.0, "control.max_rate": 3000.0,
               "damper.static_friction_coefficient": mu_s, "damper.dynamic_friction_coefficient": 0.7 * mu_s,
               "calibration.enabled": calibrate, "calibration.apply": calibrate}
    run = run_calibrated_loop(RIG, monitor, event_end=2.5, loop_start=5.5, loop_negative_damping=0.03,
                              control_start=6.5, duration=9.0)
    return run.steady_force(), run.calibration_times


@pytest.mark.slow
def test_the_calibrated_monitor_holds_the_squeal_at_the_correct_monitors_force():
    correct, _ = steady_force(0.30, False)
    calibrated, records = steady_force(0.42, True)
    uncalibrated, _ = steady_force(0.42, False)
    assert len(records) == 1 and records[0] < 5.5  # the first event calibrated before the loop starts
    assert calibrated == pytest.approx(correct, rel=0.05)
    assert abs(uncalibrated / correct - 1.0) > 0.10
