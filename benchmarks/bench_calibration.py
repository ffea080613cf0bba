"""Calibration on rig-simulated wheels whose ring friction and self-excitation the monitor is not told.

Each wheel: the wheel rig (reference wheel, 2 kg / 800 Hz ring, 3 m/s² RMS sensor noise) from onset at a first
force, the force changed halfway, written to a bag; the monitor configured with μs = 0.5, μd = 0.35 (γ = 0.7).
Printed per wheel: μs and ζ_n against the rig's (targets: within 5 % and 10 %, |error| ≤ 3σ or ≤ 1 %), the
predicted residual amplitude at two forces the recording never applied against the rig's settled squeal from
onset there (target within 10 %), and the CPU and wall time of calibrating the recording (pipeline + identification,
target ≤ 2 s for 10 s of recording).

    python benchmarks/bench_calibration.py [--duration 10]
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path

from frictiondamper_ros.analysis.calibration import calibrate_recordings
from frictiondamper_ros.monitor import MonitorConfig
from frictiondamper_ros.monitor.calibration import known_parameters
from frictiondamper_ros.physics.coupled import (
    CoupledSystem,
    SelfExcitation,
    Wheel,
    calibrated_predictions,
    simulate_limit_cycle,
)
from frictiondamper_ros.physics.dimensional import Damper
from frictiondamper_ros.scenario.rig_recording import record_rig_run

#: (μs, μd, ζ_n, first force [N], second force [N], forces never applied [N])
WHEELS = (
    (0.30, 0.21, 0.0014, 100.0, 60.0, (40.0, 150.0)),
    (0.45, 0.36, 0.0016, 80.0, 140.0, (50.0, 200.0)),
    (0.25, 0.15, 0.0013, 120.0, 70.0, (45.0, 180.0)),
    (0.60, 0.45, 0.0015, 60.0, 100.0, (30.0, 160.0)),
)


def covered(error: float, sigma: float, value: float) -> bool:
    return abs(error) <= max(3.0 * sigma, 0.01 * abs(value))


def rig_residual(mu_s: float, mu_d: float, zeta_n: float, force: float) -> float:
    """The rig's squeal settled from onset at ``force`` (noise-free coupled simulation)."""
    system = CoupledSystem(Wheel(20.0, 3200.0, 0.001), SelfExcitation(zeta_n, 0.05),
                           Damper(2.0, 800.0, 0.0, mu_s, mu_d), force)
    return simulate_limit_cycle(system, 1e-10, steps_per_cycle=16, tolerance=1e-5).amplitude


def bench_wheel(index: int, wheel: tuple, duration: float, folder: Path) -> bool:
    mu_s, mu_d, zeta_n, first, second, unapplied = wheel
    params = {"seed": 20 + index, "initial_amplitude": 1e-10, "excitation.negative_damping_ratio": zeta_n,
              "ring.static_friction_coefficient": mu_s, "ring.dynamic_friction_coefficient": mu_d,
              "actuator.initial_force": first}
    bag = folder / f"wheel{index}"
    record_rig_run(params, [(0.5 * duration, second)], duration, bag)
    config = MonitorConfig.from_parameters({"damper.damping_ratio": 0.0, "damper.normal_force": first})
    known = known_parameters(config)
    wall, cpu = time.perf_counter(), time.process_time()
    calibration = calibrate_recordings([bag], config, known).calibration
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    mu, zeta = calibration.static_friction, calibration.negative_damping
    ok = mu.status == "identified" and zeta.status == "identified"
    mu_err, zeta_err = mu.value / mu_s - 1.0, zeta.value / zeta_n - 1.0
    ok &= abs(mu_err) <= 0.05 and abs(zeta_err) <= 0.10
    ok &= covered(mu.value - mu_s, mu.sigma, mu_s) and covered(zeta.value - zeta_n, zeta.sigma, zeta_n)
    print(f"wheel {index}: μs {mu.value:.4f} ± {mu.sigma:.2g} (rig {mu_s}, {mu_err:+.2%}, "
          f"{abs(mu.value - mu_s) / mu.sigma:.1f} σ) [{mu.status}]; ζ_n {zeta.value:.5f} ± {zeta.sigma:.2g} "
          f"(rig {zeta_n}, {zeta_err:+.2%}, {abs(zeta.value - zeta_n) / zeta.sigma:.1f} σ) [{zeta.status}]; "
          f"fit {calibration.fit.status}")
    print(f"         calibrating {duration:g} s of recording: {wall:.2f} s wall, {cpu:.2f} s CPU")
    for force in unapplied:
        predicted = calibrated_predictions(calibration, known, force, math.nan).residual_amplitude
        truth = rig_residual(mu_s, mu_d, zeta_n, force)
        error = predicted / truth - 1.0 if predicted else math.nan
        ok &= abs(error) <= 0.10
        print(f"         residual at {force:g} N (never applied): predicted {predicted:.4g} m, rig {truth:.4g} m "
              f"({error:+.2%})")
    return bool(ok)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="recording length [s] (default 10)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        results = [bench_wheel(k, wheel, args.duration, Path(folder)) for k, wheel in enumerate(WHEELS)]
    print(f"targets met on {sum(results)} of {len(results)} wheels")


if __name__ == "__main__":
    main()
