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
    checked_suppression_point,
    compare_moving_base,
    energy_input_per_cycle,
    free_squeal_amplitude,
    simulate_limit_cycle,
    simulated_suppression_point,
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
    """N = 100 N: three limit cycles. The residual one sits on the jump of the ring's dissipation at break-away
    (γ = 0.7, f_s = 1 − r²): an irregular stick/slip alternation (1.5 % amplitude spread), flagged, and the checked
    point is the simulator's. The sliding ones are the closed form's: a squeal 1 % below the unstable cycle decays
    to the residual, 1 % above it grows to the saturated one, which agrees to 1e-4 (the sliding balance's error)."""
    system = reference(100.0)
    point = suppression_point(system)
    assert [c.stable for c in point.cycles] == [True, False, True]
    assert [c.closed_form_holds for c in point.cycles] == [False, True, True]
    assert "jump" in point.cycles[0].reason
    onset = simulate_limit_cycle(system, 0.05 * point.residual_amplitude, tolerance=1e-4)
    below = simulate_limit_cycle(system, 0.99 * point.catch_amplitude, tolerance=1e-4)
    above = simulate_limit_cycle(system, 1.01 * point.catch_amplitude, tolerance=1e-6)
    assert below.amplitude == pytest.approx(onset.amplitude, rel=0.02)
    assert above.amplitude == pytest.approx(point.saturated_amplitude, rel=1e-4)


def _wheel_for(mass_ratio: float, gamma: float, r: float, ring_energy: float = 0.3) -> CoupledSystem:
    """A wheel M = mass_ratio × 2 kg at 3.2 kHz whose net negative damping the ring balances at e_d ≈ ring_energy
    (a stick-slip residual at N = 100 N), with a 2 kg ring at r × 3.2 kHz and μs = 0.5."""
    ring = Damper(2.0, 3200.0 * r, 0.0, 0.5, 0.5 * gamma)
    zeta_n = 0.001 + ring_energy / (2.0 * math.pi * mass_ratio)
    return CoupledSystem(Wheel(2.0 * mass_ratio, 3200.0, 0.001), SelfExcitation(zeta_n, 0.05), ring, 100.0)


@pytest.mark.slow
def test_the_simulated_point_agrees_with_the_closed_form_where_it_holds():
    """The fallback itself, on all three amplitudes at N = 100 N: the catch amplitude bisected between simulated
    squeals and the saturated squeal agree with the (trusted, sliding) closed form to 1 %; X_res (on the jump) to 2 %
    (its ±1.5 % irregularity)."""
    system = reference(100.0)
    closed, simulated = suppression_point(system), simulated_suppression_point(system)
    assert simulated.method == "simulator"
    assert simulated.catch_amplitude == pytest.approx(closed.catch_amplitude, rel=0.01)
    assert simulated.saturated_amplitude == pytest.approx(closed.saturated_amplitude, rel=0.01)
    assert simulated.residual_amplitude == pytest.approx(closed.residual_amplitude, rel=0.02)


def test_the_residual_amplitude_includes_the_stuck_rings_loading():
    """Issue 24 item 4: at M/m = 10 the bare-wheel-frequency balance put X_res 9 % below the simulator (and 3 % at
    M/m = 33); with the loaded frequency and the ring's in-phase reaction it is within 1 % (measured −0.5 %)."""
    system = _wheel_for(10.0, 0.7, 0.1)
    cycle = suppression_point(system).cycles[0]
    simulated = simulate_limit_cycle(system, 0.05 * cycle.amplitude, tolerance=1e-6)
    assert simulated.amplitude_spread < 1e-3  # a periodic orbit: the comparison is sharp
    assert cycle.amplitude == pytest.approx(simulated.amplitude, rel=0.01)
    assert cycle.regime == "stick-slip" and cycle.closed_form_holds
    assert cycle.frequency == pytest.approx(simulated.frequency, rel=1e-3)


@pytest.mark.parametrize(("mass_ratio", "gamma", "r"), [
    (100.0, 0.7, 0.5),   # stick-slip, heavy wheel
    (30.0, 1.0, 0.5),    # stick-slip, classical Coulomb
    (8.0, 1.0, 0.1),     # stick-slip at the closed form's smallest trusted mass ratio (measured +0.7 %)
    (3.0, 0.7, 0.9),     # sliding residual near the ring's resonance, light wheel
    (100.0, 1.0, 0.9),   # sliding residual, heavy wheel
], ids=["stick-slip-100", "stick-slip-30", "stick-slip-8", "sliding-3", "sliding-100"])
def test_trusted_residual_amplitudes_are_within_one_percent_of_the_simulator(mass_ratio, gamma, r):
    """Every root the balance calls trusted is within 1 % of the settled simulation from onset (the issue's bound;
    settling to 1e-6 between 200-cycle blocks leaves < 1e-4 of it)."""
    system = _wheel_for(mass_ratio, gamma, r)
    cycle = suppression_point(system).cycles[0]
    assert cycle.closed_form_holds, cycle.reason
    simulated = simulate_limit_cycle(system, 0.05 * cycle.amplitude, tolerance=1e-6)
    assert cycle.amplitude == pytest.approx(simulated.amplitude, rel=0.01)


@pytest.mark.parametrize(("mass_ratio", "gamma", "r", "why"), [
    (3.0, 1.0, 0.1, "harmonics"),    # stick-slip at M/m = 3: the closed form is 1.6 % off
    (10.0, 0.5, 0.1, "stick/slip"),  # γ = 0.5: on the break-away jump, stick and slip alternate (2 % spread)
], ids=["light-wheel", "uncertain-band"])
def test_untrusted_roots_say_why_and_the_checked_point_is_the_simulators(mass_ratio, gamma, r, why):
    system = _wheel_for(mass_ratio, gamma, r)
    cycle = suppression_point(system).cycles[0]
    assert not cycle.closed_form_holds and why in cycle.reason
    checked = checked_suppression_point(system)
    assert checked.method == "simulator" and why in checked.reason
    simulated = simulate_limit_cycle(system, 0.05 * cycle.amplitude, tolerance=1e-5)
    assert checked.residual_amplitude == pytest.approx(simulated.amplitude, rel=1e-3)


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
    # X_res(N_min) sits on the break-away jump (irregular, ±1.5 %): the checked condition is the simulator's
    checked = suppression_condition(system, 100.0, checked=True)
    assert settled == pytest.approx(checked.final_amplitude, rel=0.02)


def test_tracking_fails_when_the_ring_cannot_outrun_the_wheel():
    """M/m = 100 at the same ζ_n − ζ_w: m ω e_d,max < π (c_n − c_w); tracking stalls at the predicted amplitude."""
    system = reference(1000.0, modal_mass=200.0)
    condition = suppression_condition(system, 100.0)
    assert not condition.holds
    run = track_optimal_force(system, 100.0, 0.95 * free_squeal_amplitude(system), 0.3)
    assert run.amplitude[-50:].mean() == pytest.approx(condition.final_amplitude, rel=0.01)


@pytest.mark.parametrize("margin", [0.7, 0.9, 1.1], ids=["stalls", "stalls-near-the-boundary", "holds"])
def test_the_tracking_condition_agrees_with_the_simulator(margin):
    """M/m = 30 with ζ_n set so that the ring at the tracked force has ``margin`` × the wheel's excess. Where tracking
    stalls, the ring capacity the simulated stall implies (c_n ¾ (ωX/v_s)² = (excess − capacity)/π solved for the
    capacity) is within the condition's stated capacity_error f_d m/M = 1.4 % (measured 1.3 % at 0.7, 0.8 % at 0.9;
    the bare-wheel formula's was 5 %). X_stall ∝ √(excess − capacity) magnifies that by ½ / (1 − margin), beyond
    1 %: the unchecked condition says so, and the checked one is the simulator's. At 1.1 the squeal falls to N_min."""
    wheel = Wheel(60.0, 3200.0, 0.001)
    capacity = suppression_condition(reference(1000.0, modal_mass=60.0), 100.0).ring_capacity
    zeta_n = 0.001 + capacity / margin / (math.pi * 2.0 * 60.0 * wheel.angular_frequency)
    system = CoupledSystem(wheel, SelfExcitation(zeta_n, 0.05), RING, 1000.0)
    condition = suppression_condition(system, 100.0)
    assert condition.holds == (margin > 1.0)
    run = track_optimal_force(system, 100.0, 0.95 * free_squeal_amplitude(system), 0.3)
    if condition.holds:
        assert run.normal_force[-1] == 100.0
        return
    velocity = 2.0 * math.pi * 3200.0 * run.amplitude[-50:].mean()
    c_n = system.self_excitation_coefficient
    implied = condition.wheel_excess - math.pi * c_n * 0.75 * (velocity / 0.05) ** 2
    assert implied == pytest.approx(condition.ring_capacity, rel=condition.capacity_error)
    assert condition.capacity_error == pytest.approx(0.7 * 0.62 / 30, rel=0.02)  # γ f_s m/M at the optimum
    assert "stall amplitude" in condition.reason and condition.method == "closed form"
    checked = suppression_condition(system, 100.0, checked=True)
    assert checked.method == "simulator" and not checked.holds
    assert checked.final_amplitude == pytest.approx(run.amplitude[-50:].mean(), rel=0.01)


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
