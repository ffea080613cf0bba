"""Exact simulator vs brute-force integration: time per call and speed ratio.

Run: ``.venv/bin/python benchmarks/bench_simulator.py``. Prints, for a few operating points, the time of -
``simulate_motion`` over 20 base periods vs ``reference_simulate`` (solve_ivp DOP853, rtol = atol = 1e-12, events) over
the
  same 20 periods, and
- ``periodic_orbit`` (cold: from rest; warm: Newton from a guess 1e-3 off) vs ``reference_steady_state`` (brute force
  run until e_d settles to 1e-11),
with the e_d agreement, so that the ratios compare computations of the same accuracy.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from frictiondamper_ros.physics.parameters import OperatingPoint
from frictiondamper_ros.physics.simulation import periodic_orbit, simulate_motion

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "test"))  # the test oracle, test/reference.py
from reference import reference_simulate, reference_steady_state

POINTS = {
    "sliding r=0": OperatingPoint(0.3),
    "stick-slip r=0": OperatingPoint(0.7),
    "gamma<1 r=0": OperatingPoint(0.7, gamma=0.7),
    "sliding r=0.5 z=0.1": OperatingPoint(0.4, r=0.5, zeta=0.1),
    "stick-slip r=0.3 z=0.95": OperatingPoint(0.8, r=0.3, zeta=0.95),
    "gamma<1 r=0.7 z=0.3": OperatingPoint(0.62, gamma=0.8, r=0.7, zeta=0.3),
    "r>=1 r=1.5 z=0.05": OperatingPoint(0.8, r=1.5, zeta=0.05),
    "r>=1 4 lock-ups r=5": OperatingPoint(0.2, r=5.0, zeta=0.0),
}


def best_time(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def main() -> None:
    header = (
        f"{'point':26s} {'sim 20T':>9s} {'ref 20T':>9s} {'ratio':>7s} | {'orbit cold':>10s} {'warm':>8s} "
        f"{'ref steady':>10s} {'ratio cold':>10s} {'ratio warm':>10s} {'|de_d|/e_d':>10s}"
    )
    print(header)
    for name, point in POINTS.items():
        t_sim = best_time(lambda point=point: simulate_motion(point, x0=0.3, v0=-0.5, periods=20), 5)
        t_ref = best_time(lambda point=point: reference_simulate(point, x0=0.3, v0=-0.5, periods=20), 1)
        orbit = periodic_orbit(point)
        t_cold = best_time(lambda point=point: periodic_orbit(point), 10)
        guess = {"x0": orbit.x_section + 1e-3, "v0": orbit.v_section - 1e-3, "tau0": orbit.tau_section}
        t_warm = best_time(lambda point=point, guess=guess: periodic_orbit(point, **guess), 10)
        start = time.perf_counter()
        steady = reference_steady_state(point, stuck=True)
        t_steady = time.perf_counter() - start
        error = abs(orbit.e_d - steady) / steady
        print(
            f"{name:26s} {t_sim * 1e3:7.2f}ms {t_ref * 1e3:7.1f}ms {t_ref / t_sim:7.0f} | {t_cold * 1e3:8.2f}ms "
            f"{t_warm * 1e3:6.2f}ms {t_steady * 1e3:8.0f}ms {t_steady / t_cold:10.0f} {t_steady / t_warm:10.0f} "
            f"{error:10.1e}"
        )


if __name__ == "__main__":
    main()
