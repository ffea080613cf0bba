"""The suppression map of the coupled wheel + ring model: what a normal force does to a squeal (no matplotlib).

One chart, wheel amplitude X [m] versus normal force N [N] (log axes), shows the issue's three design results:

- X_res(N): where a squeal growing from onset settles under a fixed N (the lowest stable limit cycle of the energy
  balance), with simulated points from onset on it;
- the catch amplitude: the largest established squeal N still brings down to X_res (the unstable cycle), and the
  saturated squeal a larger one settles at instead; the two meet at the fold force, above which N catches any squeal;
- the tracking control N = max(N_min, N_opt(X)): the path from the bare-wheel squeal along N_opt(X) to the
  actuator's minimum force, its end point, and the verdict of the condition π m ω â ≥ π (c_n − c_w) (the ring at
  the tracked force, at the loaded frequency).

Every number is :func:`~frictiondamper_ros.physics.coupled.suppression_point`,
:func:`~frictiondamper_ros.physics.coupled.suppression_condition` or the coupled simulator.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from frictiondamper_ros.charts.figure_data import Curve, FigureData, Marker, Panel

__all__ = ["SUPPRESSION_FORCES", "SimulatedResidual", "suppression_map"]

#: Normal forces [N] of the map: from a tenth of the minimum force of the README's example up to full stick.
SUPPRESSION_FORCES = (10.0, 3000.0)
#: Normal forces [N] simulated from onset (full and coarse resolution).
SIMULATED_FORCES, SIMULATED_FORCES_COARSE = (20.0, 100.0, 300.0, 1000.0), (100.0,)


class SimulatedResidual(NamedTuple):
    """A squeal simulated from onset (5 % of the predicted X_res) under a fixed normal force."""

    normal_force: float
    amplitude: float
    predicted: float
    spread: float


def _fold_force(system, low: float, high: float, iterations: int = 12) -> float:
    """Largest N [N] in [low, high] (to 2^-iterations of the log bracket) that still has an unstable cycle."""
    from frictiondamper_ros.physics.coupled import suppression_point

    for _ in range(iterations):
        middle = math.sqrt(low * high)
        if math.isfinite(suppression_point(system, middle).catch_amplitude):
            low = middle
        else:
            high = middle
    return low


def _points(system, forces: np.ndarray) -> list:
    """suppression_point over ``forces``, the fold force (where catch and saturated squeal meet) added."""
    from frictiondamper_ros.physics.coupled import suppression_point

    points = [suppression_point(system, float(n)) for n in forces]
    caught = [math.isfinite(p.catch_amplitude) for p in points]
    if any(caught) and not all(caught):
        k = max(i for i, c in enumerate(caught) if c)
        if k + 1 < len(points) and not caught[k + 1]:
            fold = _fold_force(system, float(forces[k]), float(forces[k + 1]))
            points.insert(k + 1, suppression_point(system, fold))
    return points


def simulate_residuals(system, forces: Sequence[float]) -> list[SimulatedResidual]:
    """Settled squeal from onset at each normal force [N] (tolerance 1e-4 between 200-cycle blocks)."""
    from frictiondamper_ros.physics.coupled import simulate_limit_cycle, suppression_point, with_normal_force

    residuals = []
    for force in forces:
        predicted = suppression_point(system, force).residual_amplitude
        cycle = simulate_limit_cycle(with_normal_force(system, force), 0.05 * predicted, tolerance=1e-4)
        residuals.append(SimulatedResidual(force, cycle.amplitude, predicted, cycle.amplitude_spread))
    return residuals


def _tracking(system, condition, free: float) -> tuple[Curve, Marker]:
    """The tracked path N = max(N_min, N_opt(X)) from the bare-wheel squeal, and where it ends."""
    per_metre, n_min = condition.optimal_force_per_metre, condition.minimum_force
    verdict = (f"π m ω â = {condition.ring_capacity:.4g} {'≥' if condition.holds else '<'} π (c_n − c_w) = "
               f"{condition.wheel_excess:.4g} N s/m")
    if condition.holds:
        amplitudes = np.concatenate([np.geomspace(free, condition.handover_amplitude, 40),
                                     [condition.final_amplitude]])
        label = f"tracking ends at X_res(N_min) = {condition.final_amplitude:.4g} m:\n{verdict}, holds"
    else:
        end = condition.final_amplitude if math.isfinite(condition.final_amplitude) else free
        amplitudes = np.geomspace(free, end, 40)
        label = f"tracking stalls at X = {condition.final_amplitude:.4g} m:\n{verdict}, fails"
    forces = np.maximum(n_min, per_metre * amplitudes)
    path = Curve(f"tracking N = max(N_min, N_opt(X)),\nN_opt = {per_metre:.4g} N/m × X", forces, amplitudes,
                 color=2, line="-.", extra=("tracking",) * amplitudes.size)
    end = Marker(label, "point", x=float(forces[-1]), y=float(amplitudes[-1]), color=2, symbol="*")
    return path, end


def _reference_system():
    from frictiondamper_ros.physics.coupled import (
        REFERENCE_EXCITATION,
        REFERENCE_RING,
        REFERENCE_WHEEL,
        CoupledSystem,
    )

    return CoupledSystem(REFERENCE_WHEEL, REFERENCE_EXCITATION, REFERENCE_RING, 100.0)


def _grid_points(points: int | None, coarse: bool) -> int:
    """Normal forces on the log grid: ``points`` (an integer >= 3), else 41 (coarse 9)."""
    count = points if points is not None else (9 if coarse else 41)
    if isinstance(count, bool) or not isinstance(count, int) or count < 3:
        raise ValueError(f"points must be an integer in [3, inf), got {count!r}")
    return count


def _balance_curves(results: list) -> tuple[np.ndarray, np.ndarray, list[Curve]]:
    """The energy balance over N: forces, catch amplitudes and the X_res, catch and saturated-squeal curves."""
    forces = np.array([p.normal_force for p in results])
    finite = np.vectorize(lambda x: x if x is not None and math.isfinite(x) else math.nan)
    residual = finite([p.residual_amplitude for p in results])
    catch = finite([p.catch_amplitude for p in results])
    saturated = finite(np.array([p.saturated_amplitude for p in results], dtype=object))
    regimes = tuple(p.cycles[0].regime if p.cycles else "" for p in results)
    curves = [
        Curve("X_res(N): squeal from onset settles (balance)", forces, residual, color=0, extra=regimes),
        Curve("catch amplitude: largest squeal N still catches", forces, catch, color=3, line="--"),
        Curve("saturated squeal (above the catch amplitude)", forces, saturated, color=1),
    ]
    return forces, catch, curves


def _simulated_curve(simulated: list[SimulatedResidual]) -> list[Curve]:
    """The squeals simulated from onset as points, each with its deviation from the balance (none if none)."""
    if not simulated:
        return []
    return [Curve("X_res simulated from onset", [s.normal_force for s in simulated],
                  [s.amplitude for s in simulated], color=0, line="", marker="o",
                  extra=tuple(f"simulated / predicted − 1 = {s.amplitude / s.predicted - 1:+.4f}, "
                              f"cycle spread {s.spread:.4f}" for s in simulated))]


def _reference_lines(free: float, minimum_force: float, forces: np.ndarray, catch: np.ndarray) -> list[Marker]:
    """The bare-wheel squeal, the actuator's minimum force and the force from which N catches any squeal."""
    markers = [Marker(f"bare-wheel squeal X = {free:.4g} m", "hline", y=free, color=-1),
               Marker(f"actuator minimum force N_min = {minimum_force:.4g} N", "vline", x=minimum_force, color=2)]
    if np.isfinite(catch).any():
        fold = float(forces[np.flatnonzero(np.isfinite(catch))[-1]])
        markers.append(Marker(f"N ≥ {fold:.4g} N catches any squeal", "vline", x=fold, color=3))
    return markers


def _suppression_panel(system) -> Panel:
    """The map's log-log axes, titled with the wheel, its self-excitation and the ring."""
    wheel, ring = system.wheel, system.damper
    return Panel(f"wheel {wheel.natural_frequency:g} Hz, M = {wheel.modal_mass:g} kg, ζ_w = "
                 f"{wheel.damping_ratio:g}, ζ_n = {system.excitation.negative_damping_ratio:g}, v_s = "
                 f"{system.excitation.saturation_velocity:g} m/s;\nring m = {ring.mass:g} kg, fn = "
                 f"{ring.natural_frequency:g} Hz, μs = {ring.static_friction_coefficient:g}, μd = "
                 f"{ring.dynamic_friction_coefficient:g}", "normal force N [N]",
                 "wheel displacement amplitude X [m]", x_limits=SUPPRESSION_FORCES, legend_location="outside",
                 x_scale="log", y_scale="log")


def suppression_map(system=None, *, minimum_force: float = 100.0, coarse: bool = False, points: int | None = None,
                    simulated_forces: Sequence[float] | None = None) -> FigureData:
    """The suppression map (key ``suppression``) of ``system`` (default: the reference wheel and ring).

    Parameters
    ----------
    system : CoupledSystem, optional
        Wheel, self-excitation and ring (its normal force is not used: the map sweeps N over
        :data:`SUPPRESSION_FORCES`).
    minimum_force : float
        The actuator's minimum force N_min [N] of the tracking control.
    coarse : bool
        Low resolution and one simulated point (quick preview, tests).
    points : int, optional
        Normal forces on the log grid (default 41, coarse 9).
    simulated_forces : sequence of float, optional
        Normal forces [N] simulated from onset (default :data:`SIMULATED_FORCES`, coarse
        :data:`SIMULATED_FORCES_COARSE`).
    """
    from frictiondamper_ros.physics.coupled import free_squeal_amplitude, suppression_condition

    system = _reference_system() if system is None else system
    count = _grid_points(points, coarse)
    chosen = simulated_forces if simulated_forces is not None else (
        SIMULATED_FORCES_COARSE if coarse else SIMULATED_FORCES)
    forces, catch, curves = _balance_curves(_points(system, np.geomspace(*SUPPRESSION_FORCES, count)))
    curves += _simulated_curve(simulate_residuals(system, [float(n) for n in chosen]))
    condition = suppression_condition(system, minimum_force)
    free = free_squeal_amplitude(system)
    path, end = _tracking(system, condition, free)
    curves.append(path)
    return FigureData(
        key="suppression",
        title="Suppression map — where a squeal settles under a normal force, and what tracking N_opt(X) does",
        panels=(_suppression_panel(system),),
        curves=tuple(curves),
        markers=(end, *_reference_lines(free, minimum_force, forces, catch)),
        x_name="normal_force [N]",
        y_name="amplitude [m]",
        extra_name="regime_or_note",
        size=(12.0, 6.0),
    )
