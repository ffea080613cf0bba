"""Coupled wheel + ring simulator: simulated seconds per wall-clock second for the reference wheel.

Run: ``.venv/bin/python benchmarks/bench_coupled.py [--baseline REV]``. The reference wheel (3.2 kHz, M/m = 10,
ζ_w = 0.1 %, net negative damping 0.3 %, v_s = 50 mm/s) and the configuration's 2 kg ring (ζ = 0), streamed as the
wheel-rig node would: ``advance(0.01 s, 51 200 Hz)`` repeatedly, 32 integration steps per wheel period (2 per
sample), in each ring state after a 0.5 s warm-up: sliding (the saturated squeal at 100 N, kicked above the catch
amplitude), stick-slip (the residual squeal at 1000 N) and stuck (5000 N). Each step is pure-Python scalar
arithmetic (an exact 2 × 2 propagator of the phase's linear part, two exact half kicks of the cubic van der Pol
term); a switch is located by Newton from the root of the event function's cubic Hermite interpolant; samples are
recorded by the stepping loop and their accelerations computed in bulk. Target: ≥ 2 simulated s per wall s.

``--baseline REV`` also times ``frictiondamper_ros/physics/coupled/simulation.py`` as of git revision REV (e.g.
3ef371e, before the speed-up), loaded by path in the same run.
"""

from __future__ import annotations

import argparse
import importlib.util
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from frictiondamper_ros.physics.coupled import REFERENCE_EXCITATION, REFERENCE_RING, REFERENCE_WHEEL, CoupledSystem
from frictiondamper_ros.physics.coupled.simulation import CoupledSimulator

ROOT = Path(__file__).resolve().parents[1]
#: Ring state → (normal force [N], initial wheel velocity [m/s]).
STATES = {"sliding (100 N, saturated squeal)": (100.0, 0.045), "stick-slip (1000 N, residual)": (1000.0, 1e-3),
          "stuck (5000 N)": (5000.0, 1e-3)}


def speed(simulator_class, normal_force: float, wheel_velocity: float, seconds: float = 2.0) -> tuple[float, str]:
    """(simulated s per wall s over ``seconds`` after a 0.5 s warm-up, share of samples stuck)."""
    system = CoupledSystem(REFERENCE_WHEEL, REFERENCE_EXCITATION, REFERENCE_RING, normal_force)
    simulator = simulator_class(system, steps_per_cycle=32, wheel_velocity=wheel_velocity)
    for _ in range(50):
        simulator.advance(0.01, 51200)
    phases = []
    start = time.perf_counter()
    for _ in range(round(seconds / 0.01)):
        phases.append(simulator.advance(0.01, 51200).phase)
    elapsed = time.perf_counter() - start
    return seconds / elapsed, f"{float(np.mean(np.concatenate(phases) == 0)):.0%} stuck"


def load_simulator(revision: str):
    """CoupledSimulator of simulation.py at git ``revision``, imported by path from a temporary file."""
    source = subprocess.run(["git", "-C", str(ROOT), "show", f"{revision}:frictiondamper_ros/physics/coupled/"
                             "simulation.py"], check=True, capture_output=True, text=True).stdout
    path = Path(tempfile.mkdtemp()) / "baseline_simulation.py"
    path.write_text(source)
    spec = importlib.util.spec_from_file_location("baseline_simulation", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module.CoupledSimulator


def main() -> None:
    parser = argparse.ArgumentParser(description="coupled simulator: simulated s per wall s, per ring state")
    parser.add_argument("--baseline", metavar="REV", help="also time simulation.py as of this git revision")
    args = parser.parse_args()
    baseline = load_simulator(args.baseline) if args.baseline else None
    header = f"{'ring state':36s} {'samples':>10s} {'sim s / wall s':>15s}"
    print(header + (f" {'at ' + args.baseline:>15s}" if baseline else ""))
    for name, (force, velocity) in STATES.items():
        factor, share = speed(CoupledSimulator, force, velocity)
        line = f"{name:36s} {share:>10s} {factor:15.2f}"
        if baseline is not None:
            line += f" {speed(baseline, force, velocity)[0]:15.2f}"
        print(line)


if __name__ == "__main__":
    main()
