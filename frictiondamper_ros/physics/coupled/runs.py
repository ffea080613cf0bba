"""Simulated counterparts of the closed-form results: settled limit cycles, the moving-base limit, force tracking."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from frictiondamper_ros.physics.coupled.model import CoupledSystem, SelfExcitation, Wheel
from frictiondamper_ros.physics.coupled.simulation import CoupledSimulator
from frictiondamper_ros.physics.dimensional import Damper, Excitation, optimal, predict
from frictiondamper_ros.physics.parameters import require_in_range

__all__ = [
    "MovingBaseComparison",
    "SimulatedLimitCycle",
    "TrackingRun",
    "compare_moving_base",
    "settle",
    "simulate_limit_cycle",
    "track_optimal_force",
]


@dataclass(frozen=True)
class SimulatedLimitCycle:
    """Mean over the last ``cycles`` wheel cycles of a settled simulation.

    Attributes
    ----------
    amplitude : float
        Mean wheel amplitude X [m].
    amplitude_spread : float
        (max − min) / mean of the cycle amplitudes [-]: ~0 for a periodic orbit, larger for an irregular one.
    frequency : float
        Mean wheel frequency [Hz].
    friction_energy_per_cycle : float
        Mean ring friction dissipation per cycle [J].
    cycles : int
        Cycles averaged.
    """

    amplitude: float
    amplitude_spread: float
    frequency: float
    friction_energy_per_cycle: float
    cycles: int


def settle(simulator: CoupledSimulator, *, max_cycles: int = 20000, average: int = 200,
           tolerance: float = 1e-6) -> SimulatedLimitCycle:
    """Run ``simulator`` in blocks of ``average`` cycles until the block-mean amplitude changes by less than
    ``tolerance`` (relative) between blocks, or ``max_cycles`` cycles have passed; the last block's mean."""
    rate = 16.0 * simulator.system.wheel.natural_frequency
    block = average / simulator.system.wheel.natural_frequency
    previous, taken = math.nan, 0
    while True:
        simulator.advance(block, rate)
        taken += average
        cycles = simulator.cycles[-average:]
        amplitudes = np.array([c.amplitude for c in cycles])
        mean = float(amplitudes.mean()) if amplitudes.size else 0.0
        if amplitudes.size and (abs(mean - previous) <= tolerance * mean or taken >= max_cycles):
            break
        previous = mean
    periods = np.array([c.period for c in cycles])
    energies = np.array([c.friction_energy for c in cycles])
    return SimulatedLimitCycle(mean, float(np.ptp(amplitudes) / mean), float(1.0 / periods.mean()),
                               float(energies.mean()), len(cycles))


def simulate_limit_cycle(system: CoupledSystem, initial_amplitude: float, *, steps_per_cycle: int = 32,
                         **settling) -> SimulatedLimitCycle:
    """Settled cycle reached from the wheel at u = 0, u̇ = ω_w X_initial [m] and the ring at rest."""
    x = require_in_range("initial_amplitude", initial_amplitude, 0.0, math.inf, low_inclusive=False,
                         high_inclusive=False, unit="m")
    simulator = CoupledSimulator(system, steps_per_cycle=steps_per_cycle,
                                 wheel_velocity=system.wheel.angular_frequency * x)
    return settle(simulator, **settling)


@dataclass(frozen=True)
class MovingBaseComparison:
    """The ring's friction dissipation on a free wheel against the paper's moving base at the same amplitude.

    Attributes
    ----------
    mass_ratio : float
        M / m.
    amplitude, frequency : float
        Settled wheel amplitude [m] and frequency [Hz].
    f_s : float
        μs N / (m ω² X) at the settled amplitude and frequency.
    simulated_energy, paper_energy : float
        Friction dissipation per cycle [J]: coupled simulation, and the paper's e_d m ω² X².
    deviation : float
        simulated / paper − 1.
    """

    mass_ratio: float
    amplitude: float
    frequency: float
    f_s: float
    simulated_energy: float
    paper_energy: float
    deviation: float


def compare_moving_base(damper: Damper, wheel_frequency: float, mass_ratio: float, normal_force: float,
                        f_s: float, *, wheel_damping_ratio: float = 0.001,
                        steps_per_cycle: int = 32) -> MovingBaseComparison:
    """Free wheel of modal mass M = mass_ratio × m whose linear negative damping is set so that the paper's balance
    puts the limit cycle at ``f_s``; settles it and compares the ring's dissipation with the paper's at the same X."""
    omega = 2.0 * math.pi * wheel_frequency
    x_target = damper.static_friction_coefficient * normal_force / (damper.mass * omega**2 * f_s)
    e_d = predict(damper, Excitation(wheel_frequency, x_target), normal_force).e_d
    zeta_n = wheel_damping_ratio + e_d / (2.0 * math.pi * mass_ratio)
    wheel = Wheel(mass_ratio * damper.mass, wheel_frequency, wheel_damping_ratio)
    system = CoupledSystem(wheel, SelfExcitation(zeta_n), damper, normal_force)
    cycle = simulate_limit_cycle(system, x_target, steps_per_cycle=steps_per_cycle, tolerance=1e-8, average=100)
    paper = predict(damper, Excitation(cycle.frequency, cycle.amplitude), normal_force)
    return MovingBaseComparison(mass_ratio, cycle.amplitude, cycle.frequency, paper.f_s,
                                cycle.friction_energy_per_cycle, paper.energy_per_cycle,
                                cycle.friction_energy_per_cycle / paper.energy_per_cycle - 1.0)


@dataclass(frozen=True, eq=False)
class TrackingRun:
    """A squeal under a normal force set once per wheel cycle to max(N_min, N_opt(X_last)).

    Attributes
    ----------
    time : numpy.ndarray
        End of each wheel cycle [s].
    amplitude : numpy.ndarray
        Wheel amplitude of that cycle [m].
    normal_force : numpy.ndarray
        Force applied for the next cycle [N].
    """

    time: np.ndarray
    amplitude: np.ndarray
    normal_force: np.ndarray


def track_optimal_force(system: CoupledSystem, minimum_force: float, initial_amplitude: float, duration: float,
                        *, steps_per_cycle: int = 32) -> TrackingRun:
    """Simulate an established squeal of ``initial_amplitude`` [m] with the force tracking N_opt(X) down to
    ``minimum_force`` [N] for ``duration`` [s]; the amplitude estimate is the last completed cycle's."""
    n_min = require_in_range("minimum_force", minimum_force, 0.0, math.inf, low_inclusive=False,
                             high_inclusive=False, unit="N")
    wheel = system.wheel
    per_metre = optimal(system.damper, Excitation(wheel.natural_frequency, 1.0)).optimal_normal_force
    x = require_in_range("initial_amplitude", initial_amplitude, 0.0, math.inf, low_inclusive=False,
                         high_inclusive=False, unit="m")
    force = max(n_min, per_metre * x)
    simulator = CoupledSimulator(system, steps_per_cycle=steps_per_cycle, wheel_velocity=wheel.angular_frequency * x)
    simulator.normal_force = force
    period, rate = 1.0 / wheel.natural_frequency, 16.0 * wheel.natural_frequency
    times, amplitudes, forces = [], [], []
    while simulator.time < duration:
        simulator.advance(period, rate)
        if simulator.cycles:
            last = simulator.cycles[-1]
            force = max(n_min, per_metre * last.amplitude)
            simulator.normal_force = force
            times.append(last.end_time)
            amplitudes.append(last.amplitude)
            forces.append(force)
    return TrackingRun(np.array(times), np.array(amplitudes), np.array(forces))
