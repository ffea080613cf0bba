"""Synthetic calibration inputs for the tests: per-window series of the coupled simulator (the truth), with noise."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from frictiondamper_ros.physics.coupled import (
    CoupledSimulator,
    CoupledSystem,
    KnownParameters,
    SelfExcitation,
    Wheel,
    WindowSeries,
)
from frictiondamper_ros.physics.dimensional import Damper

WHEEL = Wheel(20.0, 3200.0, 0.001)
V_S = 0.05
HOP = 0.04  # [s] the monitor's default hop (2048 samples at 51.2 kHz)
#: CRLB σ of the displacement amplitude of a 4096-sample window in 3 m/s² RMS noise at ≈ 3.1 kHz [m]
SIGMA = math.sqrt(2.0 / 4096) * 3.0 / (2 * math.pi * 3060.0) ** 2


def truth_windows(mu_s: float, gamma: float, zeta_n: float, schedule, duration: float,
                  initial_amplitude: float = 1e-10):
    """Noise-free per-window (time, mean cycle amplitude, frequency, force) of the coupled simulator, the force
    switched per ``schedule`` [(t, N), ...]; the ring is the configuration's 2 kg, 800 Hz, ζ = 0 ring."""
    ring = Damper(2.0, 800.0, 0.0, mu_s, gamma * mu_s)
    system = CoupledSystem(WHEEL, SelfExcitation(zeta_n, V_S), ring, schedule[0][1])
    sim = CoupledSimulator(system, steps_per_cycle=16, wheel_velocity=WHEEL.angular_frequency * initial_amplitude)
    rows, pending = [], list(schedule[1:])
    while sim.time < duration - 1e-9:
        if pending and sim.time >= pending[0][0] - 1e-9:
            sim.normal_force = pending.pop(0)[1]
        start = sim.time
        sim.advance(HOP, 51200.0)
        cycles = [c for c in sim.cycles if c.end_time > start]
        rows.append((sim.time - 0.5 * HOP, np.mean([c.amplitude for c in cycles]),
                     1.0 / np.mean([c.period for c in cycles]), sim.normal_force))
    return np.array(rows).T


def noisy(truth, seed: int, sigma: float = SIGMA, **changes) -> WindowSeries:
    t, x, f, n = truth
    rng = np.random.default_rng(seed)
    series = WindowSeries(t, np.abs(x + sigma * rng.standard_normal(x.size)), np.full(x.size, sigma),
                          f + 0.05 * rng.standard_normal(x.size), n, HOP)
    return dataclasses.replace(series, **changes) if changes else series


def known(modal_mass: float = 20.0, gamma: float = 0.7) -> KnownParameters:
    return KnownParameters(Wheel(modal_mass, 3200.0, 0.001), V_S, Damper(2.0, 800.0, 0.0, 0.5, 0.5 * gamma))
