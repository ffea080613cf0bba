"""Benchmark of the physics model (issue 3): solve_steady_state() and optimal_friction() against brute-force
integration.

For each operating point: the median time of ``solve_steady_state`` (closed forms where they hold, shooting elsewhere)
and of the brute-force baseline, :func:`reference.reference_steady_state` (scipy ``solve_ivp`` DOP853 with event
location, rtol = atol = 1e-9, run until consecutive periods agree to 1e-11), the agreement of the two e_d and the speed
ratio. Then the time per optimum search (cache bypassed) against a brute-force optimum: bounded Brent on the brute-force
e_d(f_s); and ``predict`` (the node's call) per analysis window. Times are thread CPU time (``time.thread_time``), so
other processes on a shared machine do not inflate them (wall time is the same on an idle machine).

Baseline tolerances: the step of the baseline is capped at 1/64 of the fastest period (so that events are not
stepped over), and with that cap rtol = atol anywhere from 1e-12 to 1e-8 gives the same e_d, within ~1e-13 of the
exact simulator on every case below, in the same time (measured); 1e-9 is used. The settling test (consecutive
periods within 1e-11) is what limits the slowly converging case (multiplier 0.91): it leaves 3e-11 there
(absolute; e_d = 4e-5 there), 1e-9 would leave 3.5e-9. The |de_d| column shows the agreement reached.

Run: ``.venv/bin/python benchmarks/bench_model.py [--quick]``. Targets: every evaluation ≥ 1000× faster than brute
force; optimum search ≤ 5 ms. ``--worst``: the per-window cost over the configurable range (issue 24); with
``--baseline PATH`` its seeded cold grid here and on another checkout (e.g. ``/work/main``) window by window in turn,
for before/after ratios under the same load; ``--repeats N`` takes each window's least of N cold runs (a shared
machine's bursts of load otherwise decide the tail).
"""

from __future__ import annotations

import argparse
import contextlib
import math
import statistics
import sys
import time
from pathlib import Path

from scipy.optimize import minimize_scalar

from frictiondamper_ros.physics import solve_steady_state
from frictiondamper_ros.physics.closed_forms import sliding
from frictiondamper_ros.physics.dimensional import Damper, Excitation, predict, predict_with_uncertainty
from frictiondamper_ros.physics.dimensional import damper as dimensional
from frictiondamper_ros.physics.optimum import maximum_dissipation
from frictiondamper_ros.physics.parameters import OperatingPoint
from frictiondamper_ros.physics.steady_state import regimes

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "test"))  # the test oracle, test/reference.py
from reference import reference_steady_state

P = OperatingPoint
#: solve_ivp tolerances of the baseline (see the module docstring for why these, not tighter ones).
BRUTE_RTOL = BRUTE_ATOL = 1e-9

EVALUATIONS = [
    ("sliding, r = 0", P(0.3)),
    ("stick-slip, r = 0", P(0.7)),
    ("sliding, r = 0.5", P(0.3, 1.0, 0.5, 0.1)),
    ("stick-slip, r = 0.5", P(0.7, 1.0, 0.5, 0.1)),
    ("stick-slip, r = 0.95 zeta = 0.7", P(0.8, 1.0, 0.95, 0.7)),
    ("stick-slip, f_s = 1.2 > 1, r = 0.99 zeta = 0.9", P(1.2, 1.0, 0.99, 0.9)),
    ("gamma < 1 stick-slip", P(0.8, 0.7, 0.5, 0.3)),
    ("gamma < 1 uncertain (both branches)", P(0.7, 0.7, 0.3, 0.1)),
    ("r >= 1 sliding", P(0.3, 1.0, 1.2, 0.01)),
    ("r >= 1 stick-slip (transient + closed form)", P(0.7, 1.0, 1.3, 0.05)),
    ("r >= 1 stick-slip gamma < 1 (transient + c.f.)", P(0.9, 0.7, 1.2, 0.5)),
]

OPTIMA = [
    ("closed form, r = 0", (1.0, 0.0, 0.0)),
    ("closed form (Eq. 35)", (1.0, 0.5, 0.1)),
    ("numerical stick-slip, r = 0.95 zeta = 0.7", (1.0, 0.95, 0.7)),
    ("numerical stick-slip, r = 0.9 zeta = 0.7", (1.0, 0.9, 0.7)),
    ("stick-slip above f_s = 1, gamma = 0.5 r = 0.9 zeta = 0.9", (0.5, 0.9, 0.9)),
    ("sliding up to full stick, gamma = 0.3 r = 0.6", (0.3, 0.6, 0.0)),
    ("gamma = 0.5 < 2/pi, r = 0 (ambiguous)", (0.5, 0.0, 0.0)),
    ("gamma = 0.5, r = 0.5 (ambiguous, numerical)", (0.5, 0.5, 0.1)),
    ("r >= 1: r = 1.5 zeta = 0.1", (1.0, 1.5, 0.1)),
    ("r >= 1: r = 3 zeta = 0.1", (1.0, 3.0, 0.1)),
    ("r >= 1: gamma = 0.6 r = 2 zeta = 0.5", (0.6, 2.0, 0.5)),
    ("r >= 1: config ring at 700 Hz (0.7, 1.14, 0.01)", (0.7, 800.0 / 700.0, 0.01)),
    ("r >= 1: config ring at 533 Hz (0.7, 1.5, 0.01)", (0.7, 1.5, 0.01)),
    ("r >= 1: config ring at 400 Hz (0.7, 2, 0.01)", (0.7, 2.0, 0.01)),
    ("r = 5.5 (from-rest scan: coexisting orbits)", (1.0, 5.5, 0.05)),
]


def median_time(fn, repeats: int, inner: int = 1) -> float:
    """Median over ``repeats`` of the thread CPU time per call (mean of ``inner`` calls)."""
    samples = []
    for _ in range(repeats):
        start = time.thread_time()
        for _ in range(inner):
            fn()
        samples.append((time.thread_time() - start) / inner)
    return statistics.median(samples)


def brute_force_optimum(gamma: float, r: float, zeta: float, low: float, high: float) -> tuple[float, float]:
    result = minimize_scalar(lambda f: -reference_steady_state(P(f, gamma, r, zeta), rtol=BRUTE_RTOL,
                                                                atol=BRUTE_ATOL), bounds=(low, high),
                             method="bounded", options={"xatol": 1e-6})
    return float(result.x), float(-result.fun)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats, no brute-force optimum")
    parser.add_argument("--uncertainty-only", action="store_true", help="only the predict_with_uncertainty section")
    parser.add_argument("--worst", action="store_true",
                        help="only the per-window cost over the configurable range (cold grid and slow sweep)")
    parser.add_argument("--points", type=int, default=1500, help="cold grid size for --worst")
    parser.add_argument("--repeats", type=int, default=1,
                        help="--worst: each window's cost is the least of this many cold runs of it (1: one run)")
    parser.add_argument("--baseline", metavar="PATH",
                        help="--worst: only the seeded cold grid, here and on the package at PATH (e.g. a checkout of "
                             "main) in a worker process, window by window in turn, so both see the same load")
    parser.add_argument("--serve-windows", action="store_true", help=argparse.SUPPRESS)  # the --baseline worker
    args = parser.parse_args()
    repeats = 3 if args.quick else 7
    if args.serve_windows:
        serve_windows(args.points, args.repeats)
        return
    if args.worst and args.baseline:
        bench_against_baseline(args.points, args.repeats, args.baseline)
        return
    if args.worst:
        bench_worst(args.points, args.repeats)
        return
    if args.uncertainty_only:
        bench_uncertainty(repeats)
        return

    print(f"solve_steady_state() vs brute force (solve_ivp DOP853 + events, rtol = {BRUTE_RTOL:g}, "
          f"atol = {BRUTE_ATOL:g}), median times")
    print(f"{'case':48s} {'regime':11s} {'method':12s} {'evaluate':>11s} {'brute':>10s} {'ratio':>9s} {'|de_d|':>8s}")
    ratios = []
    for name, point in EVALUATIONS:
        result = solve_steady_state(point)  # warm the f_s1 cache like a repeated operating point would
        t_fast = median_time(lambda point=point: solve_steady_state(point), repeats, inner=20)
        t_cold = median_time(lambda point=point: solve_steady_state(point, stick_slip_threshold=False), repeats, 20)
        brute = []
        e_ref = None
        for _ in range(max(1, repeats // 3)):
            start = time.thread_time()
            e_ref = reference_steady_state(point, rtol=BRUTE_RTOL, atol=BRUTE_ATOL)
            brute.append(time.thread_time() - start)
        t_brute = statistics.median(brute)
        t_eval = max(t_fast, t_cold)
        ratios.append(t_brute / t_eval)
        print(f"{name:48s} {result.regime:11s} {result.method:12s} {t_eval * 1e6:9.1f}us {t_brute * 1e3:8.1f}ms "
              f"{t_brute / t_eval:8.0f}x {abs(result.e_d - e_ref):8.1e}")
    print(f"minimum speed ratio {min(ratios):.0f}x (target >= 1000x)")

    print("\noptimum() search (cache bypassed), median times")
    search = maximum_dissipation.search_optimal_friction  # the uncached search
    slowest, slowest_name = 0.0, ""
    for name, (gamma, r, zeta) in OPTIMA:
        opt = search(gamma, r, zeta)
        t_opt = median_time(lambda g=gamma, r=r, z=zeta: search(g, r, z), repeats if r < 1 else 3)
        if t_opt > slowest:
            slowest, slowest_name = t_opt, name
        flag = "" if t_opt <= 5e-3 else "  (above the 5 ms target)"
        print(f"{name:58s} f_opt={opt.friction_opt:9.6f} e_d_max={opt.e_d_max:9.6f} {opt.method:64s} "
              f"{t_opt * 1e3:7.2f} ms{flag}")
    print(f"slowest optimum search (all cases): {slowest * 1e3:.2f} ms, {slowest_name} (target <= 5 ms)")
    if not args.quick:
        print("\nbrute-force optimum (bounded Brent on the solve_ivp e_d, xatol 1e-6) for comparison")
        for name, (gamma, r, zeta), bounds in (
            ("closed form (Eq. 35)", (1.0, 0.5, 0.1), (0.2, 0.42)),
            ("numerical stick-slip, r = 0.95 zeta = 0.7", (1.0, 0.95, 0.7), (0.4, 0.8)),
            ("r >= 1: r = 1.5 zeta = 0.1", (1.0, 1.5, 0.1), (0.6, 1.0)),
        ):
            start = time.thread_time()
            f_b, e_b = brute_force_optimum(gamma, r, zeta, *bounds)
            t_b = time.thread_time() - start
            t_opt = median_time(lambda g=gamma, r=r, z=zeta: search(g, r, z), repeats)
            opt = search(gamma, r, zeta)
            print(f"{name:46s} brute f_opt={f_b:.6f} e_d_max={e_b:.9f} in {t_b:6.1f} s; model e_d_max="
                  f"{opt.e_d_max:.9f}: ratio {t_b / t_opt:.0f}x")

    print("\npredict() (SI, the ROS node's call; optimum cached per (gamma, r, zeta) after the first call)")
    print("  the former per-window scheme of the monitor (it now calls predict_with_uncertainty, below): three calls,")
    print("  at the tone, at frequency + sigma (a new r) and at amplitude + sigma (the tone's r), forward differences")
    ring = Damper(2.0, 800.0, 0.01, 0.5, 0.35)
    for frequency in (2000.0, 1000.0, 700.0, 533.0, 400.0):
        excitation = Excitation.from_acceleration_amplitude(frequency, 300.0)
        predict(ring, excitation, 300.0)
        t_pred = median_time(lambda e=excitation: predict(ring, e, 300.0), repeats, inner=20)

        def window(f=frequency) -> None:  # new (γ, r, ζ) as in a new window: both optimum caches emptied first
            maximum_dissipation._optimum_cached.cache_clear()
            dimensional._optimum.cache_clear()
            predict(ring, Excitation.from_acceleration_amplitude(f, 300.0), 300.0)
            predict(ring, Excitation.from_acceleration_amplitude(f * (1 + 1e-4), 300.0), 300.0)
            predict(ring, Excitation.from_acceleration_amplitude(f, 300.0 * (1 + 1e-2)), 300.0)

        t_window = median_time(window, 3)
        result = predict(ring, excitation, 300.0)
        print(f"  {frequency:6.0f} Hz (r = {result.r:.2f}, {result.regime:10s}): {t_pred * 1e6:8.1f} us cached, "
              f"{t_window * 1e3:7.2f} ms per analysis window (three calls, two new optimum searches)")

    bench_uncertainty(repeats)


def bench_uncertainty(repeats: int) -> None:
    print("\npredict_with_uncertainty() per analysis window (the monitor's default damper, N = 1500 N,")
    print("  sigma_f = 0.05 Hz, sigma_X = 0.2 % of X0; every cache emptied first, as for a new tone), against the")
    print("  former three predict() calls with forward differences; |dsigma|: largest relative difference of a sigma")
    ring, force = Damper(2.0, 800.0, 0.01, 0.5, 0.35), 1500.0
    worst_new = 0.0
    for frequency, f_s in ((3000.0, 0.3), (3000.0, 0.55), (5000.0, 0.7), (3000.0, 0.7), (2000.0, 0.62),
                           (3000.0, 0.8), (5000.0, 0.95), (2000.0, 0.9), (4000.0, 40.0)):
        w = 2.0 * math.pi * frequency
        excitation = Excitation(frequency, ring.static_friction_coefficient * force / (ring.mass * w * w * f_s))
        sigma_f, sigma_x = 0.05, 2e-3 * excitation.displacement_amplitude

        def clear() -> None:
            maximum_dissipation._optimum_cached.cache_clear()
            dimensional._optimum.cache_clear()
            sliding._half_cycle_constants.cache_clear()
            regimes._cached_regime_thresholds.cache_clear()
            regimes._stick_slip_threshold_cached.cache_clear()

        def old(e=excitation, s_f=sigma_f, s_x=sigma_x):
            clear()
            base = predict(ring, e, force)
            return dimensional._secant_uncertainty(ring, e, force, base, s_f, s_x)

        def new(e=excitation, s_f=sigma_f, s_x=sigma_x):
            clear()
            return predict_with_uncertainty(ring, e, force, s_f, s_x)

        t_old = median_time(old, repeats, inner=10)
        t_new = median_time(new, repeats, inner=10)
        worst_new = max(worst_new, t_new)
        prediction, u_new = new()
        u_old = old()
        diff = max(abs(a - b) / b for a, b in zip(vars(u_new).values(), vars(u_old).values(), strict=True) if b > 0)
        print(f"  {frequency:6.0f} Hz f_s = {f_s:5.2f} ({prediction.regime:10s}): old {t_old * 1e6:7.1f} us, "
              f"new {t_new * 1e6:6.1f} us, ratio {t_old / t_new:4.1f}x, |dsigma| {diff:.1e}")
    print(f"  slowest predict_with_uncertainty window: {worst_new * 1e6:.1f} us (target <= 60 us)")


#: The configurable range of issue 24 (SI): (low, high, log-uniform?) per quantity.
CONFIGURABLE_RANGE = {
    "frequency": (400.0, 10000.0, True),  # squeal frequency [Hz]
    "displacement_amplitude": (1e-8, 1e-4, True),  # [m]
    "normal_force": (1.0, 5000.0, True),  # [N]
    "gamma": (0.5, 1.0, False),  # mu_d / mu_s [-]
    "damping_ratio": (0.0, 0.1, False),  # [-]
    "natural_frequency": (200.0, 2000.0, True),  # ring [Hz]
    "mass": (0.5, 5.0, True),  # ring [kg]
    "static_friction_coefficient": (0.2, 0.8, False),  # [-]
}


@contextlib.contextmanager
def former_model_path():
    """The model as before issue 24, for before/after ratios in one run: every r >= 1 optimum searched afresh (no
    continuation from the previous window nor across the frequency secant), every secant energy from rest, the
    f_s2 edge optimum (r < 1) by the bounded Brent that crawls to the edge and its frequency slope by a second
    search."""
    from frictiondamper_ros.physics.optimum import paper_range

    kept = (dimensional.tracked_optimum, dimensional.continued_energy, dimensional._F_S2_OPTIMUM_METHOD,
            paper_range._falls_from_f_s2)
    dimensional.tracked_optimum = lambda *args, **kwargs: None
    dimensional.continued_energy = lambda nearby, point: solve_steady_state(point, stick_slip_threshold=False).e_d
    dimensional._F_S2_OPTIMUM_METHOD = "(no closed-form slope)"
    paper_range._falls_from_f_s2 = lambda *args: False
    try:
        yield
    finally:
        (dimensional.tracked_optimum, dimensional.continued_energy, dimensional._F_S2_OPTIMUM_METHOD,
         paper_range._falls_from_f_s2) = kept


def clear_model_caches() -> None:
    """Empty every lru_cache of the physics package (a cold model: first window of a new squeal)."""
    import importlib
    import pkgutil

    import frictiondamper_ros.physics as physics

    for info in pkgutil.walk_packages(physics.__path__, physics.__name__ + "."):
        module = importlib.import_module(info.name)
        for value in list(vars(module).values()):
            clear = getattr(value, "cache_clear", None)
            if callable(clear):
                clear()


def _window_cost(damper: Damper, frequency: float, amplitude: float, force: float, previous=None):
    """(thread CPU time [s], prediction) of the node's model work for one window: predict_with_uncertainty with
    the tone estimator's typical 1-sigma (0.05 Hz, 0.2 % of X0); cold (every cache emptied first) unless the
    previous window's prediction is given, which the monitor passes along a squeal."""
    if previous is None:
        clear_model_caches()
    excitation = Excitation(frequency, amplitude)
    start = time.thread_time()
    prediction, _ = predict_with_uncertainty(damper, excitation, force, 0.05, 2e-3 * amplitude, previous=previous)
    return time.thread_time() - start, prediction


def _percentiles(costs: list[float]) -> tuple[float, float, float]:
    ordered = sorted(costs)
    return (ordered[len(ordered) // 2], ordered[min(len(ordered) - 1, math.ceil(0.99 * len(ordered)) - 1)],
            ordered[-1])


def bench_worst(points: int, repeats: int = 1) -> None:
    """Per-window model cost over the configurable range: a seeded random cold grid (log-uniform where the range
    spans decades), and a slow sweep 400 -> 1200 Hz (0.5 Hz per 40 ms hop) with the monitor's default damper, each
    on the former model path (:func:`former_model_path`) and now, in this one run; the cold grid now both without
    and with the damper's precomputed optima, window by window in turn (:func:`_seeded_cold_grid`), and what
    precomputing them costs per damper."""
    print("per-window model work (predict_with_uncertainty incl. the optimum), thread CPU time"
          + ("" if repeats == 1 else f", least of {repeats} cold runs per window"))
    print("targets: p99 <= 2 ms, max <= 10 ms")
    with former_model_path():
        before, where = _cold_grid(points)
    after, seeded = _seeded_cold_grid(where, repeats)
    _report("cold grid, former path", before, where)
    _report("cold grid, now, no precomputed optima", after, where)
    _ratios(before, after)
    _report("cold grid, now with the damper's precomputed optima (damper_optimum_seeds)", seeded, where)
    _ratios(before, seeded)
    _report_seed_cost(where[:30])
    with former_model_path():
        before, _ = _slow_sweep()
    after, where = _slow_sweep()
    _report("slow sweep 400-1200 Hz, former path", before, where)
    _report("slow sweep 400-1200 Hz, now", after, where)
    _ratios(before, after)


def _ratios(before: list[float], after: list[float], name: str = "former") -> None:
    ratios = [b / a for b, a in zip(_percentiles(before), _percentiles(after), strict=True)]
    print(f"  {name} / now: p50 {ratios[0]:.2f}x, p99 {ratios[1]:.2f}x, max {ratios[2]:.2f}x, "
          f"total {sum(before) / sum(after):.2f}x")


def _draws(points: int) -> list[tuple]:
    """The cold grid's seeded random (damper, frequency [Hz], X0 [m], N [N]) over :data:`CONFIGURABLE_RANGE`."""
    import random

    rng = random.Random(24)

    def draw(name: str) -> float:
        low, high, log = CONFIGURABLE_RANGE[name]
        return math.exp(rng.uniform(math.log(low), math.log(high))) if log else rng.uniform(low, high)

    where = []
    for _ in range(points):
        mu_s = draw("static_friction_coefficient")
        damper = Damper(draw("mass"), draw("natural_frequency"), draw("damping_ratio"), mu_s, mu_s * draw("gamma"))
        where.append((damper, draw("frequency"), draw("displacement_amplitude"), draw("normal_force")))
    return where


def _cold_grid(points: int) -> tuple[list[float], list[tuple]]:
    where = _draws(points)
    return [_window_cost(*args)[0] for args in where], where


#: The configurable band of squeal frequencies [Hz] (the monitor's band.min_frequency, band.max_frequency).
BAND = (CONFIGURABLE_RANGE["frequency"][0], CONFIGURABLE_RANGE["frequency"][1])


def _seed_node(damper: Damper, frequency: float):
    """The node of the damper's full table of precomputed optima (:func:`~frictiondamper_ros.physics.dimensional.
    damper_optimum_seeds` over :data:`BAND`) that a window at ``frequency`` is offered, built alone on that table's
    grid (the same seed as the whole table, in a fraction of the time); None outside the table's range of r."""
    from frictiondamper_ros.physics.optimum import seeds as optimum_seeds

    low = max(1.0, damper.natural_frequency / BAND[1])
    r = damper.natural_frequency / frequency
    if not low <= r <= optimum_seeds.FAST_MAX_RATIO * optimum_seeds.NODE_RATIO:
        return None
    k = round(math.log(r / low) / math.log(optimum_seeds.NODE_RATIO))
    r_node = min(low * optimum_seeds.NODE_RATIO**k, optimum_seeds.FAST_MAX_RATIO)
    return optimum_seeds.optimum_seeds(damper.gamma, damper.damping_ratio, r_node, r_node)


def _seeded_window_cost(damper: Damper, frequency: float, amplitude: float, force: float, seeds,
                        repeats: int = 1) -> float:
    """Least thread CPU time of ``repeats`` cold runs (every lru_cache emptied first) of one window's model work
    with the damper's precomputed optima ``seeds`` (None: without)."""
    excitation = Excitation(frequency, amplitude)
    costs = []
    for _ in range(repeats):
        clear_model_caches()
        start = time.thread_time()
        predict_with_uncertainty(damper, excitation, force, 0.05, 2e-3 * amplitude, seeds=seeds)
        costs.append(time.thread_time() - start)
    return min(costs)


def _seeded_cold_grid(where: list[tuple], repeats: int = 1) -> tuple[list[float], list[float]]:
    """The cold grid's windows (``where``) now, without and with the damper's precomputed optima passed as
    ``seeds``, in turn (so both see the same machine load); the seeds are built untimed (configuration, not window,
    work), and every lru_cache is emptied before each window as in :func:`_cold_grid`. Only the node the damper's
    full table (:func:`~frictiondamper_ros.physics.dimensional.damper_optimum_seeds` over :data:`BAND`) offers at
    the window's r is built, on that table's own grid, so the window sees the same seed as with the whole table in
    a fraction of the benchmark's time; the table's cost per damper is measured by :func:`_report_seed_cost`."""
    plain, seeded = [], []
    for damper, frequency, amplitude, force in where:
        node = _seed_node(damper, frequency)
        for seeds, costs in ((None, plain), (node, seeded)):
            costs.append(_seeded_window_cost(damper, frequency, amplitude, force, seeds, repeats))
    return plain, seeded


def serve_windows(points: int, repeats: int) -> None:
    """The ``--baseline`` worker: for each window index read from stdin, the cost of that window of the seeded cold
    grid (:func:`_seeded_window_cost`, with its node of precomputed optima), for each line "sweep" that of the slow
    sweep's next window, on the package this process imports; one line [s] on stdout."""
    where, sweep, previous = _draws(points), iter(_sweep_windows()), None
    for line in sys.stdin:
        if line.strip() == "sweep":  # the next window of the slow sweep, passed the previous one's prediction
            cost, previous = _window_cost(*next(sweep), previous)
        else:
            damper, frequency, amplitude, force = where[int(line)]
            cost = _seeded_window_cost(damper, frequency, amplitude, force, _seed_node(damper, frequency), repeats)
        print(repr(cost), flush=True)


def bench_against_baseline(points: int, repeats: int, baseline: str) -> None:
    """The seeded cold grid (precomputed optima) and the slow sweep here and, in a worker process importing the
    package at ``baseline``, window by window in turn (on the grid which goes first alternates), so that both see the
    same machine load: p50, p99, max of each and their ratios."""
    import os
    import subprocess

    environment = dict(os.environ, PYTHONPATH=str(Path(baseline).resolve()))
    worker = subprocess.Popen(
        [sys.executable, str(Path(__file__).resolve()), "--serve-windows", "--points", str(points),
         "--repeats", str(repeats)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=environment)
    def worker_cost(request: str) -> float:
        worker.stdin.write(request + "\n")
        worker.stdin.flush()
        return float(worker.stdout.readline())

    where, sweep = _draws(points), _sweep_windows()
    here, there, sweep_here, sweep_there, previous = [], [], [], [], None
    try:
        for index, (damper, frequency, amplitude, force) in enumerate(where):
            node = _seed_node(damper, frequency)
            if index % 2:
                here.append(_seeded_window_cost(damper, frequency, amplitude, force, node, repeats))
            there.append(worker_cost(str(index)))
            if not index % 2:
                here.append(_seeded_window_cost(damper, frequency, amplitude, force, node, repeats))
        for window in sweep:
            sweep_there.append(worker_cost("sweep"))
            cost, previous = _window_cost(*window, previous)
            sweep_here.append(cost)
    finally:
        worker.stdin.close()
        worker.wait()
    least = "" if repeats == 1 else f", least of {repeats} cold runs per grid window"
    print(f"per-window model work (the grid with the damper's precomputed optima), thread CPU time{least}")
    print("targets: p99 <= 2 ms, max <= 10 ms")
    _report(f"cold grid, baseline {baseline}", there, where)
    _report("cold grid, now", here, where)
    _ratios(there, here, "baseline")
    _report(f"slow sweep 400-1200 Hz, baseline {baseline}", sweep_there, sweep)
    _report("slow sweep 400-1200 Hz, now", sweep_here, sweep)
    _ratios(sweep_there, sweep_here, "baseline")


def _report_seed_cost(where: list[tuple]) -> None:
    """Thread CPU time of :func:`~frictiondamper_ros.physics.dimensional.damper_optimum_seeds` over :data:`BAND`
    (configuration time, once per configured damper) for the first dampers of the grid."""
    from frictiondamper_ros.physics.dimensional import damper_optimum_seeds

    costs, nodes = [], []
    for damper, *_ in where:
        clear_model_caches()
        start = time.thread_time()
        table = damper_optimum_seeds(damper, BAND)
        costs.append(time.thread_time() - start)
        nodes.append(len(table.nodes))
    p50, _, worst = _percentiles(costs)
    print(f"  configuration: damper_optimum_seeds over {BAND[0]:g}-{BAND[1]:g} Hz for {len(where)} of the grid's "
          f"dampers: p50 {p50:.2f} s, max {worst:.2f} s ({max(nodes)} nodes at most)")


def _sweep_windows() -> list[tuple]:
    """(damper, frequency [Hz], X0 [m], N [N]) of the slow sweep's windows, in order."""
    ring, force, amplitude = Damper(2.0, 800.0, 0.01, 0.5, 0.35), 1500.0, 3e-7
    windows, frequency = [], 400.0
    while frequency <= 1200.0:
        windows.append((ring, frequency, amplitude, force))
        frequency += 0.5
    return windows


def _slow_sweep() -> tuple[list[float], list[tuple]]:
    costs, previous = [], None
    where = _sweep_windows()
    for window in where:
        cost, previous = _window_cost(*window, previous)
        costs.append(cost)
    return costs, where


def _report(name: str, costs: list[float], where: list[tuple]) -> None:
    p50, p99, worst = _percentiles(costs)
    damper, frequency, amplitude, force = where[costs.index(worst)]
    w = 2.0 * math.pi * frequency
    f_s = damper.static_friction_coefficient * force / (damper.mass * w * w * amplitude)
    print(f"{name} ({len(costs)} windows): p50 {p50 * 1e3:.3f} ms, p99 {p99 * 1e3:.3f} ms, max {worst * 1e3:.2f} ms")
    print(f"  max at f = {frequency:.1f} Hz, X0 = {amplitude:.3g} m, N = {force:.4g} N, ring {damper.mass:.3g} kg "
          f"{damper.natural_frequency:.1f} Hz zeta {damper.damping_ratio:.4f} mu_s "
          f"{damper.static_friction_coefficient:.3f} gamma {damper.gamma:.3f} "
          f"(f_s = {f_s:.4g}, r = {damper.natural_frequency / frequency:.4f})")
    slow = sum(1 for c in costs if c > 2e-3)
    print(f"  windows over 2 ms: {slow}, over 10 ms: {sum(1 for c in costs if c > 1e-2)}")


if __name__ == "__main__":
    main()
