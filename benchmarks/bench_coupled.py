"""Coupled wheel + ring simulator: simulated seconds per wall-clock second for the reference wheel.

Run: ``.venv/bin/python benchmarks/bench_coupled.py``. The reference wheel (3.2 kHz, M/m = 10, ζ_w = 0.1 %, net
negative damping 0.3 %, v_s = 50 mm/s) and the configuration's 2 kg ring (ζ = 0), streamed as the wheel-rig node
would: ``advance(0.01 s, 51 200 Hz)`` repeatedly, 32 integration steps per wheel period (2 per sample). Each step
is pure-Python scalar arithmetic: an exact 2 × 2 closed-form propagator of the phase's linear part (computed once
per step length), two exact half kicks of the cubic van der Pol term (Strang splitting), a sign test of the event
function; a switch is located by an Illinois iteration on the sub-step map. Target: ≥ 2 simulated s per wall s.
"""

from __future__ import annotations

import time

from frictiondamper_ros.physics.coupled import REFERENCE_EXCITATION, REFERENCE_WHEEL, CoupledSimulator, CoupledSystem
from frictiondamper_ros.physics.dimensional import Damper

RING = Damper(2.0, 800.0, 0.0, 0.5, 0.35)
#: Normal forces [N] spanning the regimes at the bare-wheel squeal: sliding, stick-slip, stuck.
FORCES = {"sliding (100 N, saturated squeal)": 100.0, "stick-slip (1000 N, residual)": 1000.0,
          "stuck (5000 N)": 5000.0}


def speed(normal_force: float, seconds: float = 2.0, steps_per_cycle: int = 32) -> float:
    """Simulated s per wall s over ``seconds`` after a 0.5 s warm-up from a 1 mm/s kick."""
    simulator = CoupledSimulator(CoupledSystem(REFERENCE_WHEEL, REFERENCE_EXCITATION, RING, normal_force),
                                 steps_per_cycle=steps_per_cycle, wheel_velocity=1e-3)
    for _ in range(50):
        simulator.advance(0.01, 51200)
    start = time.perf_counter()
    for _ in range(round(seconds / 0.01)):
        simulator.advance(0.01, 51200)
    return seconds / (time.perf_counter() - start)


def main() -> None:
    print(f"{'regime':40s} {'steps/period':>12s} {'sim s / wall s':>15s}")
    for name, force in FORCES.items():
        for steps in (16, 32):
            print(f"{name:40s} {steps:12d} {speed(force, steps_per_cycle=steps):15.2f}")


if __name__ == "__main__":
    main()
