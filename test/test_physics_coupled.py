"""Coupled wheel + ring: the simulator against the paper's closed forms (moving-base limit, energy balance,
suppression condition), convergence in the step, the streaming API and the validation messages."""

from __future__ import annotations

import math

import numpy as np
import pytest

from frictiondamper_ros.physics.coupled import (
    REFERENCE_EXCITATION,
    REFERENCE_WHEEL,
    CoupledSimulator,
    CoupledSystem,
    SelfExcitation,
    Wheel,
    compare_moving_base,
    energy_input_per_cycle,
    free_squeal_amplitude,
    simulate_limit_cycle,
    suppression_condition,
    suppression_point,
    track_optimal_force,
)
from frictiondamper_ros.physics.dimensional import Damper, Excitation, predict

RING = Damper(2.0, 800.0, 0.0, 0.5, 0.35)  # the configuration's ring with ζ = 0 (see the README's physics notes)


def reference(normal_force: float, **wheel) -> CoupledSystem:
    return CoupledSystem(Wheel(**{"modal_mass": 20.0, "natural_frequency": 3200.0, "damping_ratio": 0.001, **wheel}),
                         REFERENCE_EXCITATION, RING, normal_force)


@pytest.mark.parametrize(("damper", "f_s"), [
    (Damper(2.0, 0.0, 0.0, 0.5), 0.3),                 # sliding, Eq. (22)
    (Damper(2.0, 0.0, 0.0, 0.5), 0.7),                 # stick-slip, Eqs. (2), (4), (20)
    (Damper(2.0, 800.0, 0.01, 0.5, 0.35), 0.7),        # γ < 1, stick-slip branch of the uncertain band
    (Damper(2.0, 800.0, 0.2, 0.5), 0.3),               # spring-mass-damper sliding, Eq. (34)
    (Damper(2.0, 1500.0, 0.3, 0.5, 0.4), 0.62),        # r < 1 stick-slip, Eqs. (27)-(30), (33)
])
def test_driven_wheel_reproduces_the_papers_energy(damper, f_s):
    """Held harmonic, the wheel is the paper's moving base: e_d to 1e-6 (the phases are exact, only the event
    location, 1e-13 of a period, and the transient, 300 periods, limit it)."""
    excitation = Excitation(3200.0, 2e-6)
    force = f_s * damper.mass * excitation.angular_frequency**2 * 2e-6 / damper.static_friction_coefficient
    simulator = CoupledSimulator.driven(damper, excitation, force)
    for _ in range(300):
        samples = simulator.advance(1 / 3200, 51200)
    assert samples.friction_energy == pytest.approx(predict(damper, excitation, force).energy_per_cycle, rel=1e-6)
    assert simulator.cycles[-1].amplitude == pytest.approx(2e-6, rel=1e-9)


def test_free_wheel_approaches_the_moving_base_as_the_wheel_gets_heavier():
    """The deviation from the paper at the same X grows roughly like m/M (the ring loads the wheel while stuck)."""
    deviations = [abs(compare_moving_base(RING, 3200.0, ratio, 1000.0, 0.8).deviation) for ratio in (100, 10)]
    assert deviations[0] < 0.01 < deviations[1] < 0.1


def test_bare_wheel_squeal_matches_the_van_der_pol_closed_form_and_converges_in_the_step():
    """A vanishing normal force leaves the bare wheel: E_in = E_wheel at X = (v_s/ω)√(4/3 (1 − ζ_w/ζ_n)). Halving
    the step shrinks the error at least fourfold (second-order splitting), to < 1e-5 at 32 steps per cycle."""
    system = reference(1e-6)
    errors = [abs(simulate_limit_cycle(system, 1e-6, steps_per_cycle=n, tolerance=1e-9).amplitude
                  / free_squeal_amplitude(system) - 1.0) for n in (16, 32)]
    assert errors[1] < 1e-5 and errors[1] < errors[0] / 4


def test_energy_input_closed_form():
    x = 1e-6
    w = REFERENCE_WHEEL.angular_frequency
    c_n = 2 * 0.004 * 20.0 * w
    assert energy_input_per_cycle(REFERENCE_WHEEL, REFERENCE_EXCITATION, x) == pytest.approx(
        math.pi * c_n * w * x**2 * (1 - 0.75 * (w * x / 0.05) ** 2))


def test_energy_balance_limit_cycles_and_their_stability():
    """N = 100 N: three limit cycles. The residual one (stick-slip) is simulated ~10 % above the prediction at
    M/m = 10 (mass loading while stuck lowers the frequency); the saturated sliding one agrees to 1e-4; a squeal just
    below the unstable one decays to the residual, just above it grows to the saturated one."""
    system = reference(100.0)
    point = suppression_point(system)
    assert [c.stable for c in point.cycles] == [True, False, True]
    onset = simulate_limit_cycle(system, 0.05 * point.residual_amplitude, tolerance=1e-4)
    assert 0.0 < onset.amplitude / point.residual_amplitude - 1.0 < 0.15
    below = simulate_limit_cycle(system, 0.9 * point.catch_amplitude, tolerance=1e-4)
    above = simulate_limit_cycle(system, 1.1 * point.catch_amplitude, tolerance=1e-6)
    assert below.amplitude == pytest.approx(onset.amplitude, rel=0.02)
    assert above.amplitude == pytest.approx(point.saturated_amplitude, rel=1e-4)


def test_a_strong_normal_force_catches_any_squeal():
    point = suppression_point(reference(1000.0))
    assert point.catch_amplitude == math.inf and point.saturated_amplitude is None


def test_tracking_the_optimal_force_drives_the_squeal_down_to_the_minimum_force():
    """Condition holds (m ω e_d,max ≈ 6.4 × π (c_n − c_w)): the bare-wheel squeal falls to X_res(N_min)."""
    system = reference(1000.0)
    condition = suppression_condition(system, 100.0)
    assert condition.holds
    run = track_optimal_force(system, 100.0, 0.95 * free_squeal_amplitude(system), 0.3)
    settled = run.amplitude[-50:].mean()
    assert run.normal_force[-1] == 100.0
    assert 0.0 < settled / condition.final_amplitude - 1.0 < 0.15  # the residual cycle's mass-loading bias


def test_tracking_fails_when_the_ring_cannot_outrun_the_wheel():
    """M/m = 100 at the same ζ_n − ζ_w: m ω e_d,max < π (c_n − c_w); tracking stalls at the predicted amplitude."""
    system = reference(1000.0, modal_mass=200.0)
    condition = suppression_condition(system, 100.0)
    assert not condition.holds
    run = track_optimal_force(system, 100.0, 0.95 * free_squeal_amplitude(system), 0.3)
    assert run.amplitude[-50:].mean() == pytest.approx(condition.final_amplitude, rel=0.02)


def test_streaming_advance_is_seamless():
    """Two half-length advances give the samples of one full advance."""
    one = CoupledSimulator(reference(300.0), wheel_velocity=1e-3)
    two = CoupledSimulator(reference(300.0), wheel_velocity=1e-3)
    whole = one.advance(0.01, 51200)
    first, second = two.advance(0.005, 51200), two.advance(0.005, 51200)
    assert whole.time.size == 512 and first.time.size + second.time.size == 512
    assert second.wheel_acceleration[-1] == pytest.approx(whole.wheel_acceleration[-1], rel=1e-9)
    assert first.friction_energy + second.friction_energy == pytest.approx(whole.friction_energy, rel=1e-9)


@pytest.mark.parametrize(("build", "message"), [
    (lambda: Wheel(0.0, 3200.0), r"modal_mass must be in \(0, inf\) kg, got 0"),
    (lambda: Wheel(-1.0, 3200.0), "modal_mass must be in"),
    (lambda: Wheel(20.0, 0.0), "wheel natural_frequency must be in"),
    (lambda: SelfExcitation(0.004, 0.0), r"saturation_velocity must be in \(0, inf\) m/s, got 0"),
    (lambda: SelfExcitation(0.004, -1.0), "saturation_velocity must be in"),
    (lambda: SelfExcitation(1.5), "negative_damping_ratio must be in"),
    (lambda: reference(0.0), "normal_force must be in"),
    (lambda: CoupledSimulator(reference(100.0)).advance(0.01, 6000.0),
     r"wheel natural_frequency must be in \(0, 3000\) Hz \(below the Nyquist frequency"),
    (lambda: suppression_condition(reference(100.0), -1.0), "minimum_force must be in"),
])
def test_bad_input_names_the_parameter_and_its_range(build, message):
    with pytest.raises(ValueError, match=message):
        build()


def test_squeal_cli_json(capsys):
    import json

    from frictiondamper_ros.cli.main import main

    assert main(["squeal", "--normal-force", "100", "--minimum-force", "100", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert [c["stable"] for c in result["normal_forces"][0]["limit_cycles"]] == [True, False, True]
    assert result["tracking"]["holds"] is True
    assert main(["squeal", "--normal-force", "100", "--wheel-mass", "0"]) == 2
    assert "modal_mass must be in" in capsys.readouterr().err


@pytest.mark.parametrize(("p", "q"), [
    (-2 * 0.003 * 2e4, 2e4**2),       # the self-excited wheel: negative damping
    (2 * 0.01 * 5e3, 5e3**2),         # a damped ring
    (0.0, 5e3**2),                    # an undamped ring
    (0.0, 0.0),                       # a free mass
], ids=["self-excited", "damped", "undamped", "free-mass"])
@pytest.mark.parametrize("t", [1e-9, 3e-7, 1e-5, 2e-4])
def test_the_phase_propagator_is_the_matrix_exponential(p, q, t):
    """x'' + p x' + q x = a over t: [x, v, a] evolves by expm([[0, 1, 0], [−q, −p, 1], [0, 0, 0]] t).

    scipy's Padé expm is independent of the kernel's closed form. Each entry may be off by 1e-9 of itself (expm's
    own error at ‖A t‖ up to 4) plus 1e-15 of its row's largest entry (the closed form's G1 = (1 − P)/q cancels at
    small t to that order); a wrong sign or a missing term is wrong by O(1).
    """
    from scipy.linalg import expm

    from frictiondamper_ros.physics.coupled.model import Oscillator

    f11, f12, f21, f22, b1, b2 = Oscillator(p, q).propagator(t)
    exact = expm(np.array([[0.0, 1.0, 0.0], [-q, -p, 1.0], [0.0, 0.0, 0.0]]) * t)
    got = np.array([[f11, f12, b1], [f21, f22, b2]])
    scale = np.abs(exact[:2]) + np.abs(exact[:2]).max(axis=1, keepdims=True) * 1e-6
    np.testing.assert_array_less(np.abs(got - exact[:2]), 1e-9 * scale)
