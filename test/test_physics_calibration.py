"""Calibration's identification against the coupled simulator: ζ_n from the onset, μs from the plateaus, σ against
the spread over noise seeds, and a status (never a bare number) for each kind of bad input."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from calibration_runs import HOP, SIGMA, known, noisy, truth_windows

from frictiondamper_ros.physics.coupled import NOT_IDENTIFIABLE, POOR_FIT, WindowSeries, identify


@pytest.fixture(scope="module")
def two_forces():
    """γ = 1 (a periodic stick-slip residual, no break-away jump): onset at 100 N, then 60 N from 2 s."""
    return truth_windows(0.3, 1.0, 0.0014, [(0.0, 100.0), (2.0, 60.0)], 3.5)


def test_two_forces_identify_the_rings_friction_and_the_negative_damping(two_forces):
    """The truth (μs 0.3, ζ_n 0.0014) within 3 σ of each estimate; both forces' plateaus agree."""
    result = identify(noisy(two_forces, 1), known(gamma=1.0))
    (event,) = result.events
    assert len(event.plateaus) == 2
    assert abs(result.static_friction.value - 0.3) <= max(3 * result.static_friction.sigma, 0.01 * 0.3)
    assert abs(event.negative_damping.value - 0.0014) <= 3 * event.negative_damping.sigma
    assert result.static_friction.status == "identified" and result.dynamic_friction.status == "held"
    assert result.fit.status == "good", result.fit.reason


def test_an_honest_onset_is_not_a_poor_fit_for_its_noisy_first_windows(two_forces):
    """Noise seed 3: the onset's first windows sit 8–20 σ above the noise, so ln X there scatters by 5–12 %; the RMS
    relative residual, 10.4 %, crossed the former 10 % limit and called the rig's own wheel a poor fit. What says a
    growth is not the stuck wheel's is its whitened χ² (here 0.2 per dof; a modulated squeal's 1.3e3)."""
    result = identify(noisy(two_forces, 3), known(gamma=1.0))
    assert result.fit.onset_residual > 0.1  # the noise-dominated number the former limit used
    assert result.fit.status == "good", result.fit.reason
    assert result.static_friction.status == "identified"


@pytest.mark.slow
def test_reported_sigma_agrees_with_the_spread_over_noise_seeds(two_forces):
    """σ of ζ_n and μs against their standard deviation over 60 noise seeds: ratio within 0.8–1.25 (the sample
    standard deviation of 60 draws is itself uncertain by 1/√120 ≈ 9 %, so 0.8–1.25 is ±2.5 of that); and the
    friction-law check on these honest runs."""
    results = [identify(noisy(two_forces, seed), known(gamma=1.0)) for seed in range(60)]
    for pick in (lambda r: r.static_friction, lambda r: r.events[0].negative_damping):
        values = np.array([pick(r).value for r in results])
        sigmas = np.array([pick(r).sigma for r in results])
        assert 0.8 <= np.median(sigmas) / np.std(values, ddof=1) <= 1.25
    # the model's own wheel, noise only: the friction-law check's χ² (2 dof) must behave as noise does — mean ≈ 2
    # (measured 1.65: the frequency σ from the windows' scatter is slightly conservative), and false alarms at its
    # stated 1 % (60 draws: more than 3 has probability 0.3 %; measured 0, largest χ² 6.3 against 9.21)
    laws = [r.fit.friction_law for r in results]
    assert all(law.dof == 2 for law in laws)
    assert np.mean([law.chi2 for law in laws]) <= 3.0
    assert sum(law.status == "mismatch" for law in laws) <= 3


def test_a_sliding_plateau_and_a_break_away_plateau_separate_the_dynamic_friction():
    """Event 1: onset at 100 N to a residual on the break-away jump (X_sat = μs N / (m ω² |1 − r²|), whatever μd);
    event 2: an established squeal at 20 N saturating with the ring sliding (μd counts). Configured γ = 0.5, the
    ring's is 0.7: μs and μd both identified, each within 3 σ of the truth (0.4, 0.28)."""
    first = truth_windows(0.4, 0.7, 0.002, [(0.0, 100.0)], 1.5)
    second = truth_windows(0.4, 0.7, 0.002, [(0.0, 20.0)], 1.0, initial_amplitude=1.8e-6)
    joined = tuple(np.concatenate([a, b + (3.0 if k == 0 else 0.0)]) for k, (a, b) in enumerate(zip(first, second,
                                                                                                    strict=True)))
    result = identify(noisy(joined, 7), known(gamma=0.5))
    assert [len(e.plateaus) for e in result.events] == [1, 1]
    for estimate, truth in ((result.static_friction, 0.4), (result.dynamic_friction, 0.28)):
        assert estimate.status == "identified", estimate.reason
        assert abs(estimate.value - truth) <= 3 * estimate.sigma, (estimate, truth)
    assert "μd/μs" in result.dynamic_friction.reason


def test_no_squeal_is_said_and_gives_no_number():
    t = np.arange(0.0, 2.0, HOP)
    series = WindowSeries(t, np.full(t.size, 2 * SIGMA), np.full(t.size, SIGMA), np.full(t.size, 3200.0),
                          np.full(t.size, 100.0), HOP)
    result = identify(series, known())
    assert not result.identifiable and result.static_friction.status == NOT_IDENTIFIABLE
    assert math.isnan(result.static_friction.value) and "no squeal" in result.static_friction.reason


def test_a_squeal_saturated_from_the_start_has_no_onset(two_forces):
    t, x, f, n = two_forces
    start = np.argmax(x > 0.9 * x.max())
    series = noisy((t[start:], x[start:], f[start:], n[start:]), 2)
    result = identify(series, known(gamma=1.0))
    zeta = result.events[0].negative_damping
    assert zeta.status == NOT_IDENTIFIABLE and "no onset" in zeta.reason and math.isnan(zeta.value)
    assert result.static_friction.status == NOT_IDENTIFIABLE  # no ζ_n from this or an earlier event


def test_a_force_changing_during_the_onset_is_refused():
    truth = truth_windows(0.3, 1.0, 0.0014, [(0.0, 100.0), (0.5, 90.0), (0.6, 100.0)], 1.6)
    zeta = identify(noisy(truth, 3), known(gamma=1.0)).events[0].negative_damping
    assert zeta.status == NOT_IDENTIFIABLE and "force changed during the onset" in zeta.reason


def test_an_amplitude_that_never_saturates_leaves_the_friction_unidentified():
    """A strong squeal at a force too weak to hold it, cut before the bare wheel's saturation."""
    truth = truth_windows(0.3, 1.0, 0.0014, [(0.0, 100.0)], 0.9)
    result = identify(noisy(truth, 4), known(gamma=1.0))
    assert result.static_friction.status == NOT_IDENTIFIABLE
    assert any("never saturated" in p for p in result.problems)


def test_two_modes_beating_leave_no_plateau(two_forces):
    """The level modulated by ±15 % at 3 Hz (two modes 3 Hz apart beating, unresolved by the estimator): no plateau
    is steady, so μs is not identifiable, and the reason says the amplitude never settled."""
    t, x, f, n = two_forces
    beating = np.where(t > 0.8, 1.0 + 0.15 * np.sin(2 * np.pi * 3.0 * t), 1.0)
    result = identify(noisy((t, x * beating, f, n), 8), known(gamma=1.0))
    assert result.static_friction.status == NOT_IDENTIFIABLE and math.isnan(result.static_friction.value)
    assert "never settled" in result.static_friction.reason


@pytest.mark.parametrize("flag", ["saturating sensor: samples clipped", "two modes beating"])
def test_flagged_windows_keep_their_plateau_out_of_the_fit(two_forces, flag):
    """A clipped accelerometer or two beating modes (as the offline reader flags them) on every window after the
    onset: no μs, and the reason names the flag."""
    series = noisy(two_forces, 5)
    flags = tuple(flag if t > 0.8 else "" for t in series.time)
    result = identify(dataclasses.replace(series, flags=flags), known(gamma=1.0))
    assert result.static_friction.status == NOT_IDENTIFIABLE and flag in result.static_friction.reason


def test_a_wrong_wheel_mass_is_a_poor_fit(two_forces):
    """Configured M = 10 kg against the rig's 20 kg: the onset's stuck frequency is 2 % off the model's, and the
    two forces' plateaus disagree; the status says poor fit, not identified."""
    result = identify(noisy(two_forces, 6), known(modal_mass=10.0, gamma=1.0))
    assert result.fit.status == POOR_FIT and "wheel.modal_mass" in result.fit.reason
    assert result.static_friction.status in (POOR_FIT, NOT_IDENTIFIABLE)


def test_window_series_validation():
    with pytest.raises(ValueError, match="one length"):
        WindowSeries(np.zeros(3), np.zeros(2), np.zeros(3), np.zeros(3), np.zeros(3), HOP)
    with pytest.raises(ValueError, match="time must increase"):
        WindowSeries(np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3), HOP)
    with pytest.raises(ValueError, match="window_duration"):
        WindowSeries(np.arange(3.0), np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3), 0.0)


def test_a_squeal_that_dies_at_the_end_of_its_plateau_is_still_balanced():
    """As every live event ends: the plateau at 100 N, then the squeal decays (here halving per window, as the
    rig's did when its self-excitation stopped) until it is gone. The decay is no part of the plateau: μs within
    3 σ of the truth (the decay tail once made the plateau 'never settled')."""
    t, x, f, n = truth_windows(0.3, 1.0, 0.0014, [(0.0, 100.0)], 2.0)
    tail = 6
    decay = x[-1] * 0.5 ** np.arange(1, tail + 1)
    truth = (np.concatenate([t, t[-1] + HOP * np.arange(1, tail + 1)]), np.concatenate([x, decay]),
             np.concatenate([f, np.full(tail, f[-1])]), np.concatenate([n, np.full(tail, n[-1])]))
    result = identify(noisy(truth, 5), known(gamma=1.0))
    mu = result.static_friction
    assert mu.status == "identified", mu.reason
    assert abs(mu.value - 0.3) <= max(3 * mu.sigma, 0.01 * 0.3)
