"""predict_with_uncertainty: first-order propagation of the tone's frequency and amplitude uncertainties, checked
against the monitor's former three-predict forward-difference scheme and against central differences of
predict() with small steps, in every regime."""

from __future__ import annotations

import math

import numpy as np
import pytest

from frictiondamper_ros.physics import closed_forms as smd
from frictiondamper_ros.physics.dimensional import (
    Damper,
    Excitation,
    PredictionUncertainty,
    predict,
    predict_with_uncertainty,
)

RING = Damper(2.0, 800.0, 0.01, 0.5, 0.35)  # the monitor's default damper (config.py)
NORMAL_FORCE = 1500.0
OUTPUTS = ("energy_per_cycle", "power", "optimal_normal_force", "max_power")


def amplitude_for(damper: Damper, frequency: float, f_s: float, normal_force: float = NORMAL_FORCE) -> float:
    """X0 giving the normalized friction f_s = μs N / (m ω0² X0)."""
    w = 2.0 * math.pi * frequency
    return damper.static_friction_coefficient * normal_force / (damper.mass * w * w * f_s)


def forward_difference(damper, excitation, normal_force, sigma_f, sigma_x) -> np.ndarray:
    """The monitor's former scheme (pipeline._propagate): predict at f + σ_f and at X0 + σ_X (steps floored at
    1e-9 of the value), forward differences, the two contributions in quadrature."""
    f, x0 = excitation.frequency, excitation.displacement_amplitude
    base = predict(damper, excitation, normal_force)
    values = np.array([getattr(base, name) for name in OUTPUTS])
    variance = np.zeros(4)
    for frequency, amplitude, sigma in ((f + max(sigma_f, 1e-9 * f), x0, sigma_f),
                                        (f, x0 + max(sigma_x, 1e-9 * x0), sigma_x)):
        if sigma <= 0.0:
            continue
        shifted = predict(damper, Excitation(frequency, amplitude), normal_force)
        step = (frequency - f) + (amplitude - x0)
        variance += ((np.array([getattr(shifted, name) for name in OUTPUTS]) - values) / step * sigma) ** 2
    return np.sqrt(variance)


def central_difference(damper, excitation, normal_force, sigma_f, sigma_x, rel_step=1e-6) -> np.ndarray:
    f, x0 = excitation.frequency, excitation.displacement_amplitude

    def values(frequency, amplitude):
        p = predict(damper, Excitation(frequency, amplitude), normal_force)
        return np.array([getattr(p, name) for name in OUTPUTS])

    d_f = (values(f * (1 + rel_step), x0) - values(f * (1 - rel_step), x0)) / (2 * rel_step * f)
    d_x = (values(f, x0 * (1 + rel_step)) - values(f, x0 * (1 - rel_step))) / (2 * rel_step * x0)
    return np.hypot(d_f * sigma_f, d_x * sigma_x)


# The monitor's damper over its squeal band: every regime (f_s chosen away from the regime boundaries, which the
# forward steps below do not cross).
CASES = [
    (3000.0, 0.45, "sliding"),
    (5000.0, 0.30, "sliding"),
    (3000.0, 0.70, "uncertain"),
    (2000.0, 0.62, "uncertain"),
    (3000.0, 0.80, "stick-slip"),
    (5000.0, 0.90, "stick-slip"),
    (2000.0, 1.50, "stuck"),
    (4000.0, 40.0, "stuck"),
]


def as_array(u: PredictionUncertainty) -> np.ndarray:
    return np.array([getattr(u, name) for name in OUTPUTS])


@pytest.mark.parametrize(("frequency", "f_s", "regime"), CASES)
def test_agrees_with_the_forward_difference_scheme(frequency, f_s, regime):
    excitation = Excitation(frequency, amplitude_for(RING, frequency, f_s))
    sigma_f, sigma_x = 0.05, 2e-3 * excitation.displacement_amplitude  # a tone's typical 1-σ: ~0.05 Hz, ~0.2 %
    prediction, uncertainty = predict_with_uncertainty(RING, excitation, NORMAL_FORCE, sigma_f, sigma_x)
    assert prediction.regime == regime
    reference = forward_difference(RING, excitation, NORMAL_FORCE, sigma_f, sigma_x)
    # A forward difference over one σ differs from the derivative by ~σ |Q''| / (2 |Q'|): ~σ_X / X0 = 2e-3 here
    # (max_power ∝ X0² gives exactly σ_X / (2 X0) = 1e-3); 1e-2 relative bounds it with margin. Stuck: zero energy.
    np.testing.assert_allclose(as_array(uncertainty), reference, rtol=1e-2, atol=0.0)
    if regime == "stuck":
        assert uncertainty.energy_per_cycle == 0.0 and uncertainty.power == 0.0
    else:
        assert uncertainty.energy_per_cycle > 0.0
    assert uncertainty.optimal_normal_force > 0.0 and uncertainty.max_power > 0.0


@pytest.mark.parametrize(("frequency", "f_s", "regime"), CASES)
def test_is_the_derivative(frequency, f_s, regime):
    excitation = Excitation(frequency, amplitude_for(RING, frequency, f_s))
    sigma_f, sigma_x = 0.3, 1e-2 * excitation.displacement_amplitude
    _, uncertainty = predict_with_uncertainty(RING, excitation, NORMAL_FORCE, sigma_f, sigma_x)
    reference = central_difference(RING, excitation, NORMAL_FORCE, sigma_f, sigma_x)
    # Central differences with a 1e-6 relative step: truncation ~1e-12, roundoff of the closed forms (Newton
    # residual 1e-13) over the step ~1e-7 relative; the slopes of r use 1e-5 steps (~1e-10).
    np.testing.assert_allclose(as_array(uncertainty), reference, rtol=2e-6, atol=0.0)


def test_each_contribution_alone_and_zero_std():
    excitation = Excitation(3000.0, amplitude_for(RING, 3000.0, 0.8))
    sigma_f, sigma_x = 0.3, 1e-2 * excitation.displacement_amplitude
    prediction, both = predict_with_uncertainty(RING, excitation, NORMAL_FORCE, sigma_f, sigma_x)
    _, only_f = predict_with_uncertainty(RING, excitation, NORMAL_FORCE, sigma_f, 0.0)
    _, only_x = predict_with_uncertainty(RING, excitation, NORMAL_FORCE, 0.0, sigma_x)
    _, none = predict_with_uncertainty(RING, excitation, NORMAL_FORCE, 0.0, 0.0)
    np.testing.assert_allclose(as_array(both), np.hypot(as_array(only_f), as_array(only_x)), rtol=1e-14)
    np.testing.assert_allclose(as_array(only_f), central_difference(RING, excitation, NORMAL_FORCE, sigma_f, 0.0),
                               rtol=2e-6)
    # At fixed frequency the optimum scales exactly: N_opt ∝ X0, P_max ∝ X0².
    assert only_x.optimal_normal_force == pytest.approx(prediction.optimal_normal_force * 1e-2, rel=1e-14)
    assert only_x.max_power == pytest.approx(2.0 * prediction.max_power * 1e-2, rel=1e-14)
    assert as_array(none).tolist() == [0.0, 0.0, 0.0, 0.0]
    reference = predict(RING, excitation, NORMAL_FORCE)
    for name in (*OUTPUTS, "regime", "e_d", "f_s", "r", "stable", "sliding_energy_per_cycle"):
        assert getattr(prediction, name) == getattr(reference, name)


@pytest.mark.parametrize(("damper", "frequency", "f_s"), [
    (RING, 600.0, 0.5),  # r = 1.33 ≥ 1: shooting, forward differences of predict
    (Damper(1.0, 950.0, 0.7, 0.5), 1000.0, 0.6),  # r = 0.95, ζ = 0.7: numerical stick-slip optimum
    (Damper(1.0, 500.0, 0.1, 0.5, 0.25), 1000.0, 0.3),  # γ = 0.5 at r = 0.5: ambiguous optimum
])
def test_fallbacks_agree_with_the_forward_difference_scheme(damper, frequency, f_s):
    excitation = Excitation(frequency, amplitude_for(damper, frequency, f_s, 100.0))
    sigma_f, sigma_x = 0.05, 2e-3 * excitation.displacement_amplitude
    _, uncertainty = predict_with_uncertainty(damper, excitation, 100.0, sigma_f, sigma_x)
    reference = forward_difference(damper, excitation, 100.0, sigma_f, sigma_x)
    # Where the result is itself a forward difference (r ≥ 1; the optimum's frequency slope where the optimum is
    # numerical) the same steps give the same numbers; the closed-form parts differ by the forward difference's
    # own O(σ) error (as above).
    np.testing.assert_allclose(as_array(uncertainty), reference, rtol=1e-2, atol=0.0)


def test_validation():
    excitation = Excitation(3000.0, 1e-6)
    with pytest.raises(ValueError, match=r"frequency_std must be in \[0, inf\) Hz, got -1"):
        predict_with_uncertainty(RING, excitation, NORMAL_FORCE, -1.0, 0.0)
    with pytest.raises(ValueError, match="displacement_amplitude_std must be"):
        predict_with_uncertainty(RING, excitation, NORMAL_FORCE, 0.0, math.nan)


def test_closed_form_gradients_against_central_differences():
    rng = np.random.default_rng(7)
    checked = {"sliding": 0, "stick-slip": 0}
    while min(checked.values()) < 15:
        gamma, r, zeta = rng.uniform(0.5, 1.0), rng.uniform(0.05, 0.95), rng.uniform(0.0, 0.8)
        full = smd.full_stick_threshold(r, zeta)
        f_s = rng.uniform(0.05, 0.98) * full
        h = 1e-6
        try:
            if f_s < smd.sliding_threshold(gamma, r, zeta):
                grad = smd.sliding_energy_gradient(gamma * f_s, gamma, r, zeta)
                energy = lambda f, rr, g=gamma, z=zeta: smd.sliding_solution(g * f, rr, z).e_d  # noqa: E731
                kind = "sliding"
            else:
                sol = smd.stick_slip_solution(f_s, gamma, r, zeta)
                grad = smd.stick_slip_energy_gradient(f_s, gamma, r, zeta, sol.tau1, sol.tau2, sol.x1)
                energy = lambda f, rr, g=gamma, z=zeta: smd.stick_slip_solution(f, g, rr, z).e_d  # noqa: E731
                kind = "stick-slip"
            d_f = (energy(f_s + h, r) - energy(f_s - h, r)) / (2 * h)
            d_r = (energy(f_s, r + h) - energy(f_s, r - h)) / (2 * h)
        except (smd.ClosedFormError, ValueError):  # a step across a regime edge or full stick: skip the point
            continue
        # Central differences (step 1e-6) of solutions converged to 1e-13: ~1e-7 absolute.
        assert grad == pytest.approx((d_f, d_r), rel=1e-5, abs=1e-6), (kind, gamma, r, zeta, f_s)
        checked[kind] += 1


@pytest.mark.parametrize(("damper", "f_s", "regime"), [
    (Damper(1.0, 1500.0, 0.04, 0.5, 0.45), 1.6, "stick-slip"),  # r = 1.875, γ = 0.9
    (Damper(1.0, 1500.0, 0.04, 0.5, 0.45), 0.3, "sliding"),
    (Damper(1.0, 1500.0, 0.04, 0.5), 1.2, "stick-slip"),  # γ = 1
])
def test_beyond_the_paper_range_the_closed_form_energy_sigma_is_the_derivative(damper, f_s, regime):
    """r ≥ 1 closed forms (the orbit the transient from rest reached): the energy and power σ are the implicit-
    function derivative of that orbit, not a forward difference over σ; against central differences of predict()
    (which reaches the same orbit from rest at each step) to the same 2e-6 as for r < 1 (measured ~2e-10)."""
    frequency = 800.0
    excitation = Excitation(frequency, amplitude_for(damper, frequency, f_s, 100.0))
    sigma_f, sigma_x = 0.3, 1e-2 * excitation.displacement_amplitude
    prediction, uncertainty = predict_with_uncertainty(damper, excitation, 100.0, sigma_f, sigma_x)
    assert (prediction.regime, prediction.method) == (regime, "closed form") and prediction.r >= 1.0
    reference = central_difference(damper, excitation, 100.0, sigma_f, sigma_x)
    np.testing.assert_allclose(as_array(uncertainty)[:2], reference[:2], rtol=2e-6, atol=0.0)


@pytest.mark.parametrize("frequency", [790.0, 700.0, 650.0])
def test_continuous_sliding_optimum_slope_beyond_the_paper_range(frequency):
    """r ≥ 1 with the optimum in continuous sliding (Eq. 35) and B < 0 (the default ring below 800 Hz): its
    frequency slope from the closed forms, as for r < 1, instead of a forward difference over σ_f; against central
    differences of predict() (whose optimum is that closed form at each step) to 2e-6, as for r < 1 (measured
    ≤ 7e-8)."""
    excitation = Excitation(frequency, amplitude_for(RING, frequency, 50.0))
    sigma_f = 0.3
    prediction, uncertainty = predict_with_uncertainty(RING, excitation, NORMAL_FORCE, sigma_f, 0.0)
    assert prediction.optimum.method == "closed form (Eq. 35)" and smd.B(prediction.r, RING.damping_ratio) < 0.0
    reference = central_difference(RING, excitation, NORMAL_FORCE, sigma_f, 0.0)
    np.testing.assert_allclose(as_array(uncertainty)[2:], reference[2:], rtol=2e-6, atol=0.0)
