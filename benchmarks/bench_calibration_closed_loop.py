"""Closed loop with live calibration (issue 23 item 4): the monitor configured with the ring's μs 40 % above the
rig's (0.42 against 0.30), calibration on and applied, against the same monitor uncalibrated and against a
correctly configured one (μs 0.30, no calibration).

The run (:mod:`frictiondamper_ros.scenario.calibrated_loop`): reference wheel, 2 kg / 800 Hz ring (μs 0.30,
μd 0.21), 3 m/s² RMS noise; a first event at 100 N with control off (ζ_n 0.0014: onset, plateau), the
self-excitation stopped at 2.5 s (the squeal dies, the event ends, its calibration comes 2 s later), then from
5.5 s the self-excitation back, at 100 N, and from 6.5 s (that squeal established) control on (gain 1,
5–3000 N, 3000 N/s), for 3.5 s. Two second squeals:

- ζ_n 0.01, which the ring kills: time from control on to the amplitude below the monitor's detection amplitude;
- ζ_n 0.03, which it cannot (van der Pol saturated): the command settles at the optimum for the held amplitude,
  N_opt ∝ 1/μs, so the steady force (mean of the last second) shows the calibration (target: within 5 % of the
  correctly configured monitor's).

    python benchmarks/bench_calibration_closed_loop.py
"""

from __future__ import annotations

from frictiondamper_ros.monitor import MonitorConfig
from frictiondamper_ros.scenario.calibrated_loop import run_calibrated_loop
from frictiondamper_ros.scenario.closed_loop import detection_amplitude

RIG = {"seed": 11, "initial_amplitude": 1e-10, "excitation.negative_damping_ratio": 0.0014,
       "ring.static_friction_coefficient": 0.3, "ring.dynamic_friction_coefficient": 0.21,
       "actuator.initial_force": 100.0, "noise.sensor_rms": 3.0}
CONTROL = {"damper.damping_ratio": 0.0, "damper.normal_force": 100.0, "control.min_force": 5.0,
           "control.max_force": 3000.0, "control.max_rate": 3000.0}
MONITORS = {  # name: (configured μs, calibration on and applied)
    "correct (μs 0.30)": (0.30, False),
    "40 % off, calibrated": (0.42, True),
    "40 % off, uncalibrated": (0.42, False),
}


def monitor(mu_s: float, calibrate: bool) -> dict:
    return {**CONTROL, "damper.static_friction_coefficient": mu_s, "damper.dynamic_friction_coefficient": 0.7 * mu_s,
            "calibration.enabled": calibrate, "calibration.apply": calibrate}


def run(mu_s: float, calibrate: bool, zeta_n: float):
    return run_calibrated_loop(RIG, monitor(mu_s, calibrate), event_end=2.5, loop_start=5.5,
                               loop_negative_damping=zeta_n, control_start=6.5, duration=10.0)


def main() -> None:
    detection = detection_amplitude(MonitorConfig.from_parameters(CONTROL), 3060.0, RIG["noise.sensor_rms"])
    reference = None
    for name, (mu_s, calibrate) in MONITORS.items():
        killed, held = run(mu_s, calibrate, 0.01), run(mu_s, calibrate, 0.03)
        steady = held.steady_force()
        reference = steady if reference is None else reference
        print(f"{name}: time to suppression (ζ_n 0.01) {killed.suppression_time(detection):.2f} s, "
              f"steady force (ζ_n 0.03) {steady:.1f} N ({steady / reference - 1.0:+.2%} against correct), "
              f"held amplitude {held.amplitude[-1]:.3g} m; calibration records at "
              + (", ".join(f"{t:.2f} s" for t in held.calibration_times) or "none"))
    print(f"detection amplitude {detection:.3g} m")


if __name__ == "__main__":
    main()
