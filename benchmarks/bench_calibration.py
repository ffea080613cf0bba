"""Calibration on rig-simulated wheels whose ring friction and self-excitation the monitor is not told.

Each wheel: the wheel rig (reference wheel, 2 kg / 800 Hz ring, 3 m/s² RMS sensor noise) from onset at a first
force, the force changed halfway, written to a bag; the monitor configured with μs = 0.5, μd = 0.35 (γ = 0.7).
Printed per wheel: μs and ζ_n against the rig's (targets: within 5 % and 10 %, |error| ≤ 3σ or ≤ 1 %), the fit's
and the friction-law check's status (an honest wheel must be 'good' and 'consistent'), the
predicted residual amplitude at two forces the recording never applied against the rig's settled squeal from
onset there (target within 10 %), and the CPU and wall time of calibrating the recording (pipeline + identification,
target ≤ 2 s for 10 s of recording).

Then the live stage's per-window cost (issue 24 item 1: a window's model work p99 ≤ 2 ms, max ≤ 10 ms):
bags/calibration and 3 s of sensor noise fed to a MonitorSession at real time (each chunk at its stamp), calibration
on, the calibration stage's ``process`` timed per window. Once with the identification in the window that ends the
event (an executor that runs it at once: the former behaviour), once on the background worker applied
``calibration.delay`` later; printed: p50/p99/max of each, the ratio of the worker's max to the former in-window
max, and whether the due window had to wait. The whole window (process_chunk) is timed as well, since the worker
thread shares the interpreter with the window path.

    python benchmarks/bench_calibration.py [--duration 10] [--live-only]
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from concurrent.futures import Executor, Future
from pathlib import Path

import numpy as np

from frictiondamper_ros.analysis.calibration import calibrate_recordings
from frictiondamper_ros.monitor import MonitorConfig
from frictiondamper_ros.monitor.calibration import CalibrationWindowStage, known_parameters, monitor_parameters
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
    ok &= calibration.fit.friction_law.status == "consistent"  # the rig's friction is rate-independent
    mu_err, zeta_err = mu.value / mu_s - 1.0, zeta.value / zeta_n - 1.0
    ok &= abs(mu_err) <= 0.05 and abs(zeta_err) <= 0.10
    ok &= covered(mu.value - mu_s, mu.sigma, mu_s) and covered(zeta.value - zeta_n, zeta.sigma, zeta_n)
    print(f"wheel {index}: μs {mu.value:.4f} ± {mu.sigma:.2g} (rig {mu_s}, {mu_err:+.2%}, "
          f"{abs(mu.value - mu_s) / mu.sigma:.1f} σ) [{mu.status}]; ζ_n {zeta.value:.5f} ± {zeta.sigma:.2g} "
          f"(rig {zeta_n}, {zeta_err:+.2%}, {abs(zeta.value - zeta_n) / zeta.sigma:.1f} σ) [{zeta.status}]; "
          f"fit {calibration.fit.status}; friction law {calibration.fit.friction_law.status} "
          f"(χ² {calibration.fit.friction_law.chi2:.3g}, limit {calibration.fit.friction_law.limit:.3g})")
    print(f"         calibrating {duration:g} s of recording: {wall:.2f} s wall, {cpu:.2f} s CPU")
    for force in unapplied:
        predicted = calibrated_predictions(calibration, known, force, math.nan).residual_amplitude
        truth = rig_residual(mu_s, mu_d, zeta_n, force)
        error = predicted / truth - 1.0 if predicted else math.nan
        ok &= abs(error) <= 0.10
        print(f"         residual at {force:g} N (never applied): predicted {predicted:.4g} m, rig {truth:.4g} m "
              f"({error:+.2%})")
    return bool(ok)


BAG = Path(__file__).resolve().parents[1] / "bags" / "calibration"


class InWindowExecutor(Executor):
    """The former stage: the identification runs inside :meth:`submit`, i.e. in the window that ends the event."""

    def submit(self, fn, /, *args, **kwargs):
        future = Future()
        future.set_result(fn(*args, **kwargs))
        return future


class TimedCalibration(CalibrationWindowStage):
    """The monitor's calibration stage, its ``process`` timed per window [s]."""

    def __init__(self, config, executor=None) -> None:
        super().__init__(config, executor)
        self.costs: list[float] = []
        self.waits: list[float] = []

    def process(self, context) -> None:
        start = time.perf_counter()
        super().process(context)
        self.costs.append(time.perf_counter() - start)
        if self.stage.last_record is not None and len(self.waits) < self.stage.last_record.event:
            self.waits.append(self.stage.last_wait)


def live_inputs() -> list:
    """bags/calibration's force changes and chunks in log order, then 3 s of 3 m/s² sensor noise."""
    from frictiondamper_ros.bag.cdr import decode_float32_multi_array, decode_float64
    from frictiondamper_ros.bag.reader import BagReader

    with BagReader(BAG) as reader:
        items = list(reader.messages(topics=["/vibration", "/damper/applied_normal_force"], deserialize=False))
    inputs = [("force", m.log_time_ns, decode_float64(m.data)) if m.topic != "/vibration"
              else ("chunk", m.log_time_ns, np.array(decode_float32_multi_array(m.data).data)) for m in items]
    rng = np.random.default_rng(0)
    last = [item for item in inputs if item[0] == "chunk"][-1]
    chunk = last[2].size
    period = round(chunk / 51200.0 * 1e9)
    return inputs + [("chunk", last[1] + k * period, (3.0 * rng.standard_normal(chunk)).astype(np.float32))
                     for k in range(1, round(3.0e9 / period) + 1)]


def live_run(executor) -> tuple[TimedCalibration, list[float]]:
    """The inputs through a MonitorSession at real time; the timed stage and each process_chunk's cost [s]."""
    from frictiondamper_ros.monitor import load_parameter_file
    from frictiondamper_ros.monitor.session import MonitorSession

    values = monitor_parameters(load_parameter_file(BAG / "monitor.yaml"))
    config = MonitorConfig.from_parameters({**values, "calibration.enabled": True, "calibration.apply": True})
    inputs = live_inputs()
    stage = TimedCalibration(config, executor)
    session = MonitorSession(config, start_ns=inputs[0][1], calibration=stage)
    origin, first = time.perf_counter(), inputs[0][1]
    windows = []
    for kind, stamp, value in inputs:
        time.sleep(max(0.0, (stamp - first) / 1e9 - (time.perf_counter() - origin)))
        if kind == "force":
            session.apply_normal_force(value)
            continue
        start = time.perf_counter()
        session.process_chunk(value, stamp)
        windows.append(time.perf_counter() - start)
    return stage, windows


def percentiles(costs: list[float]) -> str:
    ms = 1e3 * np.asarray(costs)
    return f"p50 {np.percentile(ms, 50):.3f} ms, p99 {np.percentile(ms, 99):.3f} ms, max {ms.max():.2f} ms"


def bench_live() -> None:
    former, former_windows = live_run(InWindowExecutor())
    worker, worker_windows = live_run(None)
    print(f"calibration stage per window, identification in the window ({len(former.costs)} windows): "
          f"{percentiles(former.costs)}")
    print(f"calibration stage per window, on the worker, applied calibration.delay later: "
          f"{percentiles(worker.costs)}; waited at the due window: "
          + ", ".join(f"{w:.3g} s" for w in worker.waits))
    print(f"  ratio worker/in-window: max {max(worker.costs) / max(former.costs):.4f}, "
          f"p99 {np.percentile(worker.costs, 99) / np.percentile(former.costs, 99):.3f}")
    print(f"whole window (process_chunk): in-window {percentiles(former_windows)}; "
          f"worker {percentiles(worker_windows)}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="recording length [s] (default 10)")
    parser.add_argument("--live-only", action="store_true", help="only the live stage's per-window cost")
    args = parser.parse_args()
    bench_live()
    if args.live_only:
        return
    with tempfile.TemporaryDirectory() as folder:
        results = [bench_wheel(k, wheel, args.duration, Path(folder)) for k, wheel in enumerate(WHEELS)]
    print(f"targets met on {sum(results)} of {len(results)} wheels")


if __name__ == "__main__":
    main()
