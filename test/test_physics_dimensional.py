"""SI layer: the mapping to the paper's non-dimensional groups, checked against a direct SI integration and the
exact simulator, and the validation messages."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from frictiondamper_ros.physics.dimensional import Damper, Excitation, optimal, predict
from frictiondamper_ros.physics.parameters import OperatingPoint
from frictiondamper_ros.physics.simulation.periodic_orbits import periodic_orbit

RING = Damper(mass=2.0, natural_frequency=800.0, damping_ratio=0.01, static_friction_coefficient=0.5,
              dynamic_friction_coefficient=0.35)  # config/squeal_monitor.yaml


def si_sliding_energy(damper: Damper, excitation: Excitation, normal_force: float, periods: int = 60) -> float:
    """Energy per cycle [J] of a continuously sliding damper, integrating m ẍ + c ẋ + k x = F_fric in SI units.

    The base moves as X0 sin ωt; the friction ±μd N reverses whenever the relative velocity crosses zero (the
    caller picks a normal force in the continuous-sliding range, so the damper never sticks).
    """
    m, w = damper.mass, excitation.angular_frequency
    wn = 2 * math.pi * damper.natural_frequency
    k, c = m * wn**2, 2 * damper.damping_ratio * m * wn
    x0, friction = excitation.displacement_amplitude, damper.dynamic_friction_coefficient * normal_force
    period = 2 * math.pi / w
    t, y, s = 0.0, np.array([0.0, 0.0, 0.0]), 1.0  # x, ẋ, dissipated energy; block starts at rest: base faster

    def crossing(tt, yy):
        return x0 * w * math.cos(w * tt) - yy[1]

    crossing.terminal = True
    energies = []
    while t < periods * period:
        crossing.direction = -s
        sol = solve_ivp(lambda tt, yy, s=s: [yy[1], (s * friction - c * yy[1] - k * yy[0]) / m,
                                             friction * abs(x0 * w * math.cos(w * tt) - yy[1])],
                        (t, periods * period), y, events=crossing, method="DOP853", rtol=1e-11, atol=1e-16,
                        dense_output=True)
        energies.append(sol)
        if sol.t_events[0].size == 0:
            break
        t, y, s = sol.t_events[0][0], sol.y_events[0][0], -s
    start = (periods - 1) * period
    first = next(seg for seg in energies if seg.t[0] <= start <= seg.t[-1])
    return float(energies[-1].y[2, -1] - first.sol(start)[2])


def test_si_mapping_against_direct_si_integration():
    damper = Damper(0.5, 300.0, 0.05, 0.4)
    excitation = Excitation(1000.0, 2e-6)
    normal_force = 10.0
    prediction = predict(damper, excitation, normal_force)
    assert prediction.regime == "sliding"
    assert prediction.r == pytest.approx(0.3)
    assert prediction.f_s == pytest.approx(0.4 * normal_force / (0.5 * (2 * math.pi * 1000) ** 2 * 2e-6))
    # DOP853 at rtol 1e-11 over 60 periods: the last period's energy to ~1e-8.
    assert prediction.energy_per_cycle == pytest.approx(si_sliding_energy(damper, excitation, normal_force), rel=1e-6)
    assert prediction.power == pytest.approx(prediction.energy_per_cycle * 1000.0)


@pytest.mark.parametrize(("frequency", "amplitude", "normal_force"),
                         [(2000.0, 2e-6, 400.0), (2000.0, 2e-6, 1500.0), (1000.0, 1e-5, 1500.0),
                          (600.0, 5e-5, 900.0)])
def test_predict_is_the_simulator_scaled(frequency, amplitude, normal_force):
    excitation = Excitation(frequency, amplitude)
    prediction = predict(RING, excitation, normal_force)
    w = 2 * math.pi * frequency
    f_s = 0.5 * normal_force / (2.0 * w**2 * amplitude)
    point = OperatingPoint(f_s, 0.7, 800.0 / frequency, 0.01)
    orbit = periodic_orbit(point)
    assert prediction.energy_per_cycle == pytest.approx(orbit.e_d * 2.0 * w**2 * amplitude**2, rel=1e-9, abs=1e-18)
    assert prediction.power == pytest.approx(prediction.energy_per_cycle * frequency)
    assert (prediction.f_s, prediction.gamma, prediction.r, prediction.zeta) == pytest.approx(
        (f_s, 0.7, 800.0 / frequency, 0.01))


def test_optimal_normal_force_maximizes_power():
    excitation = Excitation.from_acceleration_amplitude(2000.0, 300.0)
    best = optimal(RING, excitation)
    at = predict(RING, excitation, best.optimal_normal_force)
    assert at.power == pytest.approx(best.max_power, rel=1e-9)
    assert at.max_power == pytest.approx(best.max_power)
    for factor in (0.98, 1.02):
        assert predict(RING, excitation, best.optimal_normal_force * factor).power < best.max_power


@pytest.mark.parametrize(("gamma", "ratio", "zeta", "f_s"),
                         [(1.0, 0.99, 0.9, 1.2), (0.7, 0.99, 0.9, 1.2), (0.7, 0.6, 0.9, 1.05), (0.5, 0.95, 0.95, 1.5)])
def test_predict_above_f_s_1_for_a_damped_ring_near_resonance(gamma, ratio, zeta, f_s):
    """A heavily damped ring just above the squeal frequency: full stick is at f_s = √((1 − r²)² + (2ζr)²) > 1, so
    a normal force with f_s ≥ 1 still slips, and the optimal force may lie there."""
    damper = Damper(2.0, 800.0, zeta, 0.5, 0.5 * gamma)
    excitation = Excitation(800.0 / ratio, 1e-5)
    w = excitation.angular_frequency
    scale_n, scale_e = 2.0 * w**2 * 1e-5 / 0.5, 2.0 * w**2 * 1e-10  # N per unit f_s, J per unit e_d
    prediction = predict(damper, excitation, f_s * scale_n)
    orbit = periodic_orbit(OperatingPoint(f_s, gamma, ratio, zeta))
    assert orbit.regime == "stick-slip"
    assert prediction.energy_per_cycle == pytest.approx(orbit.e_d * scale_e, rel=1e-9)
    assert prediction.full_stick_normal_force == pytest.approx(math.hypot(1 - ratio**2, 2 * zeta * ratio) * scale_n)
    # The optimal force: the simulator there gives max_power, and no force on a scan up to full stick beats it.
    best = optimal(damper, excitation)
    at = periodic_orbit(OperatingPoint(best.optimal_normal_force / scale_n, gamma, ratio, zeta))
    assert at.e_d * scale_e * excitation.frequency == pytest.approx(best.max_power, rel=1e-9)
    forces = np.linspace(0.0, prediction.full_stick_normal_force, 41)[1:] * (1 - 1e-9)
    assert max(predict(damper, excitation, float(n)).power for n in forces) <= best.max_power * (1 + 1e-9)


def test_sliding_onset_and_full_stick_normal_forces():
    damper = Damper(2.0, 800.0, 0.01, 0.5)  # γ = 1
    excitation = Excitation(2000.0, 2e-6)
    p = predict(damper, excitation, 100.0)
    assert predict(damper, excitation, p.sliding_onset_normal_force * (1 - 1e-6)).regime == "sliding"
    assert predict(damper, excitation, p.sliding_onset_normal_force * (1 + 1e-6)).regime == "stick-slip"
    assert predict(damper, excitation, p.full_stick_normal_force * (1 - 1e-6)).regime == "stick-slip"
    stuck = predict(damper, excitation, p.full_stick_normal_force * (1 + 1e-6))
    assert (stuck.regime, stuck.energy_per_cycle, stuck.power) == ("stuck", 0.0, 0.0)


def test_excitation_from_velocity_and_acceleration():
    f = 1250.0
    w = 2 * math.pi * f
    assert Excitation.from_velocity_amplitude(f, 0.01).displacement_amplitude == pytest.approx(0.01 / w)
    e = Excitation.from_acceleration_amplitude(f, 100.0)
    assert e.displacement_amplitude == pytest.approx(100.0 / w**2)
    assert (e.velocity_amplitude, e.acceleration_amplitude) == pytest.approx((100.0 / w, 100.0))


def test_uncertain_prediction_reports_both_branches_and_ambiguous_optimum():
    damper = Damper(2.0, 0.0, 0.0, 0.5, 0.25)  # γ = 0.5 < 2/π, free mass
    excitation = Excitation(1000.0, 1e-5)
    scale = 2.0 * (2 * math.pi * 1000) ** 2 * 1e-5 / 0.5  # N per unit f_s
    p = predict(damper, excitation, 0.85 * scale)  # inside (f_s2, f_s1) = (0.786, 0.968)
    assert p.regime == "uncertain"
    assert p.sliding_energy_per_cycle > p.energy_per_cycle > 0.0
    best = optimal(damper, excitation)
    assert best.ambiguous
    assert best.optimal_normal_force == pytest.approx(0.78643910 * scale, rel=1e-7)  # f_s2 (Eq. A.8)
    assert best.sliding_branch_normal_force == pytest.approx(math.sqrt(2) / math.pi / 0.5 * scale)
    assert best.sliding_branch_max_power > best.max_power


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: Damper(-1, 800, 0.01, 0.5), r"^mass must be in \(0, inf\) kg, got -1$"),
        (lambda: Damper(2, -5, 0.01, 0.5), r"^natural_frequency must be in \[0, inf\) Hz, got -5$"),
        (lambda: Damper(2, 800, 1.0, 0.5), r"^damping_ratio must be in \[0, 1\), got 1.0$"),
        (lambda: Damper(2, 800, 0.01, 0.0), r"^static_friction_coefficient must be in \(0, inf\), got 0.0$"),
        (lambda: Damper(2, 800, 0.01, 0.5, 0.6), r"^dynamic_friction_coefficient must not exceed "
                                                  r"static_friction_coefficient"),
        (lambda: Damper(2, math.nan, 0.01, 0.5), r"^natural_frequency must be in \[0, inf\) Hz, got nan$"),
        (lambda: Excitation(0.0, 1e-6), r"^frequency must be in \(0, inf\) Hz, got 0.0$"),
        (lambda: Excitation(100.0, -1e-6), r"^displacement_amplitude must be in \(0, inf\) m, got -1e-06$"),
        (lambda: Excitation.from_velocity_amplitude(100.0, math.inf), r"^velocity_amplitude must be in"),
        (lambda: Excitation.from_acceleration_amplitude(100.0, "x"), r"^acceleration_amplitude must be a number"),
        (lambda: predict(RING, Excitation(1000, 1e-6), 0.0), r"^normal_force must be in \(0, inf\) N, got 0.0$"),
        (lambda: predict(RING, Excitation(1000, 1e-6), math.nan), r"^normal_force must be in \(0, inf\) N"),
    ],
)
def test_validation_messages(build, message):
    with pytest.raises(ValueError, match=message):
        build()


def test_config_damper_over_the_squeal_band():
    """The configured ring over the monitor's band (r from 2 down to 0.08): finite, non-negative, consistent."""
    for frequency in (400.0, 700.0, 800.0, 1000.0, 3000.0, 10000.0):
        excitation = Excitation.from_acceleration_amplitude(frequency, 200.0)
        for normal_force in (20.0, 200.0, 1500.0):
            p = predict(RING, excitation, normal_force)
            numbers = (p.energy_per_cycle, p.power, p.optimal_normal_force, p.max_power, p.full_stick_normal_force)
            assert all(math.isfinite(v) and v >= 0.0 for v in numbers)
            assert p.power <= p.max_power * (1 + 1e-9)
