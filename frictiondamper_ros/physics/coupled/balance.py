"""Energy balance of the coupled model from the paper's closed forms, and the design result it gives (SI units).

Per wheel cycle at amplitude X and the wheel's frequency ω_w (harmonic-balance assumption: u ≈ X sin ω_w t),

    E_in(X)      = π c_n ω_w X² (1 − ¾ (ω_w X / v_s)²)     van der Pol input (exact for harmonic u)
    E_wheel(X)   = π c_w ω_w X²                            the wheel's own damping
    E_ring(X, N) = e_d(f_s, γ, r, ζ) m ω_w² X²             the paper's friction dissipation, f_s = μs N / (m ω_w² X)

and the limit cycles are the roots of the surplus S(X) = E_in − E_wheel − E_ring; a root is stable where S falls
through zero (more input below it, more dissipation above it). At small X the ring sticks (E_ring = 0), so X = 0 is
unstable whenever ζ_n > ζ_w. With N tracking N_opt(X) the ring always works at e_d,max, so the squeal falls at every
amplitude iff m ω_w e_d,max ≥ π (c_n − c_w) (the worst case is X → 0, where the saturation helps least).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import brentq

from frictiondamper_ros.physics.coupled.model import CoupledSystem, energy_input_per_cycle
from frictiondamper_ros.physics.dimensional import Excitation, optimal, predict
from frictiondamper_ros.physics.parameters import require_in_range

__all__ = [
    "PredictedLimitCycle",
    "SuppressionCondition",
    "SuppressionPoint",
    "energy_surplus",
    "free_squeal_amplitude",
    "predicted_limit_cycles",
    "suppression_condition",
    "suppression_point",
]


@dataclass(frozen=True)
class PredictedLimitCycle:
    """One root of the energy balance.

    Attributes
    ----------
    amplitude : float
        Wheel displacement amplitude X [m].
    stable : bool
    regime : str
        The ring's regime there (paper's model).
    f_s : float
        μs N / (m ω_w² X) [-].
    ring_energy_per_cycle : float
        E_ring [J].
    """

    amplitude: float
    stable: bool
    regime: str
    f_s: float
    ring_energy_per_cycle: float


def _ring_energy(system: CoupledSystem, amplitude: float, normal_force: float) -> float:
    return predict(system.damper, Excitation(system.wheel.natural_frequency, amplitude), normal_force).energy_per_cycle


def energy_surplus(system: CoupledSystem, amplitude: float, normal_force: float | None = None) -> float:
    """S(X) = E_in − E_wheel − E_ring [J] per cycle at wheel amplitude X [m] (normal force: the system's)."""
    force = system.normal_force if normal_force is None else normal_force
    wheel = system.wheel
    wheel_loss = math.pi * wheel.damping_coefficient * wheel.angular_frequency * amplitude**2
    return (energy_input_per_cycle(wheel, system.excitation, amplitude) - wheel_loss
            - _ring_energy(system, amplitude, force))


def free_squeal_amplitude(system: CoupledSystem) -> float:
    """Amplitude [m] of the bare wheel's squeal, E_in = E_wheel: X = (v_s/ω_w) √(4/3 (1 − ζ_w/ζ_n)); 0 if ζ_n ≤ ζ_w,
    inf if v_s = inf."""
    zeta_n, zeta_w = system.excitation.negative_damping_ratio, system.wheel.damping_ratio
    if zeta_n <= zeta_w:
        return 0.0
    v_s = system.excitation.saturation_velocity
    return math.inf if math.isinf(v_s) else v_s / system.wheel.angular_frequency * math.sqrt(
        4.0 / 3.0 * (1.0 - zeta_w / zeta_n))


def _forces_per_metre(system: CoupledSystem) -> tuple[float, float]:
    """(N_opt / X, N_full_stick / X) [N/m]: both thresholds are proportional to the amplitude at fixed frequency."""
    unit = Excitation(system.wheel.natural_frequency, 1.0)
    at_unit = predict(system.damper, unit, 1.0)
    return at_unit.optimal_normal_force, at_unit.full_stick_normal_force


def _amplitude_grid(system: CoupledSystem, normal_force: float, points: int) -> np.ndarray:
    """Log grid from below the ring's full-stick amplitude to beyond the free squeal (or 100 × the optimum)."""
    optimum_per_metre, stick_per_metre = _forces_per_metre(system)
    x_stick, x_opt = normal_force / stick_per_metre, normal_force / optimum_per_metre
    free = free_squeal_amplitude(system)
    top = 1.05 * free if math.isfinite(free) and free > 0.0 else 100.0 * x_opt
    return np.geomspace(0.5 * x_stick, max(top, 4.0 * x_stick), points)


def predicted_limit_cycles(system: CoupledSystem, normal_force: float | None = None,
                           points: int = 241) -> tuple[PredictedLimitCycle, ...]:
    """Roots of S(X) (ascending), each with its stability, for the system's (or the given) normal force [N].

    The roots are bracketed on a log grid of ``points`` amplitudes and refined by Brent's method to 1e-12 relative.
    """
    force = system.normal_force if normal_force is None else require_in_range(
        "normal_force", normal_force, 0.0, math.inf, low_inclusive=False, high_inclusive=False, unit="N")
    grid = _amplitude_grid(system, force, int(require_in_range("points", points, 8, 1e6)))
    surplus = np.array([energy_surplus(system, float(x), force) for x in grid])
    cycles = []
    for k in np.flatnonzero(np.sign(surplus[:-1]) * np.sign(surplus[1:]) < 0):
        x = brentq(lambda a: energy_surplus(system, a, force), grid[k], grid[k + 1], xtol=1e-30, rtol=1e-12)
        ring = predict(system.damper, Excitation(system.wheel.natural_frequency, x), force)
        cycles.append(PredictedLimitCycle(x, bool(surplus[k] > 0.0), ring.regime, ring.f_s, ring.energy_per_cycle))
    return tuple(cycles)


@dataclass(frozen=True)
class SuppressionPoint:
    """What a fixed normal force does to the squeal (energy-balance prediction).

    Attributes
    ----------
    normal_force : float
        N [N].
    residual_amplitude : float
        X_res [m]: where a squeal growing from onset settles (the lowest stable limit cycle).
    catch_amplitude : float
        Largest established squeal [m] that N still brings down to X_res: the unstable limit cycle above X_res
        (inf if there is none: N catches any squeal).
    saturated_amplitude : float or None
        The upper stable limit cycle [m] that a squeal above catch_amplitude reaches (None if none).
    cycles : tuple of PredictedLimitCycle
    """

    normal_force: float
    residual_amplitude: float
    catch_amplitude: float
    saturated_amplitude: float | None
    cycles: tuple[PredictedLimitCycle, ...]


def suppression_point(system: CoupledSystem, normal_force: float | None = None) -> SuppressionPoint:
    """Residual amplitude from onset, catch limit and saturated squeal at one normal force [N]."""
    force = system.normal_force if normal_force is None else normal_force
    cycles = predicted_limit_cycles(system, force)
    stable = [c.amplitude for c in cycles if c.stable]
    residual = stable[0] if stable else math.inf
    above = [c.amplitude for c in cycles if not c.stable and c.amplitude > residual]
    catch = above[0] if above else math.inf
    upper = [x for x in stable if x > catch]
    return SuppressionPoint(force, residual, catch, upper[0] if upper else None, cycles)


@dataclass(frozen=True)
class SuppressionCondition:
    """Whether a normal force tracking N_opt(X) drives the squeal down to the actuator's minimum force.

    Attributes
    ----------
    holds : bool
        m ω_w e_d,max ≥ π (c_n − c_w).
    ring_capacity : float
        m ω_w e_d,max [N s/m]: the ring at its optimum, as an equivalent viscous coefficient (E = π c ω X²).
    wheel_excess : float
        π (c_n − c_w) [N s/m].
    optimal_force_per_metre : float
        N_opt / X [N/m].
    minimum_force : float
        N_min [N], the actuator's smallest force.
    handover_amplitude : float
        X where N_opt(X) = N_min [m]; below it the force stays at N_min.
    final_amplitude : float
        Where the squeal ends [m]: X_res(N_min) when the condition holds; otherwise the amplitude at which tracking
        stalls, E_in − E_wheel = E_ring,max (with saturation), or inf (none: the squeal grows).
    """

    holds: bool
    ring_capacity: float
    wheel_excess: float
    optimal_force_per_metre: float
    minimum_force: float
    handover_amplitude: float
    final_amplitude: float


def suppression_condition(system: CoupledSystem, minimum_force: float) -> SuppressionCondition:
    """The tracking condition m ω_w e_d,max ≥ π (c_n − c_w) and where the tracked squeal ends (N_min [N])."""
    n_min = require_in_range("minimum_force", minimum_force, 0.0, math.inf, low_inclusive=False,
                             high_inclusive=False, unit="N")
    wheel, damper = system.wheel, system.damper
    best = optimal(damper, Excitation(wheel.natural_frequency, 1.0))
    capacity = damper.mass * wheel.angular_frequency * best.nondimensional.e_d_max
    excess = math.pi * (system.self_excitation_coefficient - wheel.damping_coefficient)
    holds = capacity >= excess
    handover = n_min / best.optimal_normal_force
    if holds:
        final = suppression_point(system, n_min).residual_amplitude
    else:
        # Tracking stalls where π c_n ω X² · ¾ (ωX/v_s)² = π (c_n − c_w) ω X² − m ω² e_max X², i.e. at V below.
        ratio = (excess - capacity) / (math.pi * system.self_excitation_coefficient)
        v_s = system.excitation.saturation_velocity
        final = math.inf if math.isinf(v_s) else v_s * math.sqrt(4.0 / 3.0 * ratio) / wheel.angular_frequency
    return SuppressionCondition(holds, capacity, excess, best.optimal_normal_force, n_min, handover, final)


def with_normal_force(system: CoupledSystem, normal_force: float) -> CoupledSystem:
    """The same system at another normal force [N]."""
    return replace(system, normal_force=normal_force)
