"""Issue 23 item 6, last paragraph: calibration on wheels simulated by independent code (test/independent_wheels.py,
a fixed-step integrator with a Jenkins contact, not the project's coupled simulator), including friction laws the
model does not have. Where the law's difference reaches the plateaus the fit and the status must show it rather than
give a confident number; where it does not, the numbers must be right within their σ (or 1 %)."""

from __future__ import annotations

import json
import math
from concurrent.futures import Executor, Future
from types import SimpleNamespace

import numpy as np
import pytest
from calibration_runs import SIGMA, known
from independent_wheels import F_W, M, simulate

from frictiondamper_ros.monitor.calibration import CalibrationSettings, CalibrationStage
from frictiondamper_ros.physics.coupled import IDENTIFIED, MISMATCH, POOR_FIT, WindowSeries, identify

HOP = 0.02  # [s] 1024-sample windows at 51.2 kHz: the onset (growth 18 /s) spans 6 of them
#: the CRLB σ of a 1024-sample window: √(4096 / 1024) times the 4096-sample window's
WINDOW_SIGMA = SIGMA * 2.0
ZETA_N, MU_S = 0.002, 0.3
SCHEDULE, DURATION = [(0.0, 100.0), (0.6, 60.0)], 1.0  # onset and plateau at 100 N, a second plateau at 60 N


def windows(truth, seed: int = 1) -> WindowSeries:
    t, x, f, n = truth
    rng = np.random.default_rng(seed)
    return WindowSeries(t, np.abs(x + WINDOW_SIGMA * rng.standard_normal(x.size)), np.full(x.size, WINDOW_SIGMA),
                        f + 0.05 * rng.standard_normal(x.size), n, HOP)


def creep_load(scale: float) -> tuple[float, float, float, float, float]:
    """A creep curve μ(v) = 0.1 + 0.5 e^{−v/scale} at the creep velocity V0 = scale, its load Q chosen so that its
    slope at V0 is the van der Pol wheel's c_n at ζ_n = ZETA_N (the same growth at small amplitude)."""
    c_n = 2.0 * ZETA_N * M * 2.0 * math.pi * F_W
    return c_n * scale * math.e / 0.5, 0.6, 0.1, scale, scale


def covers(estimate, truth: float) -> bool:
    """The issue's criterion: |error| ≤ 3σ, or ≤ 1 % of the value."""
    return abs(estimate.value - truth) <= max(3.0 * estimate.sigma, 0.01 * truth)


@pytest.fixture(scope="module")
def van_der_pol():
    return simulate(SCHEDULE, DURATION, HOP, creep=(ZETA_N, 0.05), ring=(MU_S, MU_S, 1.0), initial_amplitude=1e-10)


def test_the_independent_integrator_with_the_models_laws_is_calibrated_right(van_der_pol):
    """The control: van der Pol and Coulomb friction (γ = 1) through the independent integrator. Measured: μs 0.2976
    ± 0.0006 (−0.8 %: the integrator's own first-order stick/slip transitions and contact compliance, within the
    issue's 1 %), ζ_n 0.00199 ± 0.00003."""
    result = identify(windows(van_der_pol), known(gamma=1.0))
    assert result.static_friction.status == IDENTIFIED and result.fit.status == "good", result.fit.reason
    assert covers(result.static_friction, MU_S)
    assert covers(result.negative_damping, ZETA_N)


def test_a_creep_curve_saturating_at_the_plateaus_is_a_poor_fit():
    """A falling creep curve (scale 1 mm/s) instead of van der Pol: the squeal's slip velocity (≈ 1 mm/s at the
    100 N plateau) reaches the curve's bend, so the self-excitation saturates where van der Pol (v_s 0.05 m/s) is
    still linear. Measured: the 100 N plateau gives μs 0.286, the 60 N one 0.298 (σ 0.001 each): χ²/dof 93, the
    fit and μs 'poor fit' — the mismatch is shown, not a confident number."""
    truth = simulate(SCHEDULE, DURATION, HOP, creep=creep_load(0.001), ring=(MU_S, MU_S, 1.0),
                     initial_amplitude=1e-10)
    result = identify(windows(truth), known(gamma=1.0))
    assert result.fit.status == POOR_FIT and "plateaus disagree" in result.fit.reason
    assert result.static_friction.status == POOR_FIT
    assert covers(result.negative_damping, ZETA_N)  # the onset is linear: its ζ_n is the curve's slope, and right


@pytest.fixture(scope="module")
def falling_ring():
    """A ring whose friction falls from μs 0.3 to 0.15 over 0.2 mm/s of slip (the squeal's slip speeds reach
    ≈ 1 mm/s), configured γ 0.5, on the van der Pol wheel."""
    return simulate(SCHEDULE, DURATION, HOP, creep=(ZETA_N, 0.05), ring=(MU_S, 0.15, 2e-4), initial_amplitude=1e-10)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_a_velocity_dependent_ring_friction_is_not_given_as_a_confident_number(falling_ring, seed):
    """Both plateaus sit on the break-away jump, where the model's X_sat = μs N / (m ω² |1 − r²|): each is read as
    μs ≈ 0.326 (+8.6 %), σ 0.0033 of which the balance's 1 % model error is nearly all. That error is common to the
    plateaus, so their agreement is judged on the noise alone (σ ≈ 0.0008–0.001): 0.323 at 100 N against 0.3285 at
    60 N is χ²/dof 20.7 (seed 1; 9.2–28.8 over seeds 1–8, against the 1 % false-alarm limit 6.63), a poor fit.
    Before that change: 'identified', fit 'good' (χ²/dof 1.3), 8 σ off. The friction-law check adds the plateaus'
    frequencies: χ² 40–89 on 2 dof (limit 9.21) over seeds 1–20."""
    result = identify(windows(falling_ring, seed), known(gamma=0.5))
    assert result.static_friction.status == POOR_FIT and "plateaus disagree" in result.fit.reason, result.fit
    assert result.dynamic_friction.status == POOR_FIT


@pytest.fixture(scope="module")
def slowly_falling_ring():
    """The same fall, 0.3 to 0.15, over 0.5 mm/s of slip: near the plateaus' slip speeds the friction is nearly
    constant, so X_sat/N differs by only ≈ 1 % between the forces (2–4 σ of the noise)."""
    return simulate(SCHEDULE, DURATION, HOP, creep=(ZETA_N, 0.05), ring=(MU_S, 0.15, 5e-4), initial_amplitude=1e-10)


@pytest.mark.parametrize("seed", range(1, 9))
def test_a_slowly_falling_ring_friction_is_not_given_as_a_confident_number(slowly_falling_ring, seed):
    """The plateaus alone read μs 0.331–0.333 ± 0.0033 (+10 %), χ²/dof 2.6–15 over seeds 1–8: 4 of 8 seeds were
    'identified', a confident wrong number. What shows the law is the frequency: a rate-independent friction's limit
    cycles at two forces are scaled copies (X ∝ N), one frequency; here the 100 N plateau rings 0.1 Hz above the
    60 N one, 3.0–6.1 σ of the windows' scatter over the seeds (the model's own rig: |z| ≤ 1.1)."""
    result = identify(windows(slowly_falling_ring, seed), known(gamma=0.5))
    assert result.static_friction.status == POOR_FIT, result.static_friction
    assert result.dynamic_friction.status == POOR_FIT
    assert result.fit.status == POOR_FIT and result.fit.friction_law.status == MISMATCH, result.fit
    assert result.fit.friction_law.reason.startswith("friction law mismatch"), result.fit.friction_law


@pytest.fixture(scope="module")
def slowly_falling_calibration(slowly_falling_ring):
    return identify(windows(slowly_falling_ring, 1), known(gamma=0.5))


@pytest.mark.parametrize("form", ["table", "json"])
def test_calibrate_shows_the_friction_law_mismatch(slowly_falling_ring, slowly_falling_calibration, monkeypatch,
                                                   capsys, form):
    """The CLI's report of that recording (its pipeline stage replaced by the windows above): the friction law's
    status and reason in the table and under fit.friction_law in --json, μs 'poor fit', nothing written as valid."""
    import frictiondamper_ros.analysis.calibration as analysis
    from frictiondamper_ros.cli.main import main

    calibrated = SimpleNamespace(bags=["independent-wheel"], force_from_topic=False,
                                 series=windows(slowly_falling_ring, 1), calibration=slowly_falling_calibration)
    monkeypatch.setattr(analysis, "calibrate_recordings", lambda bags, config, known: calibrated)
    assert main(["calibrate", "independent-wheel", *(["--json"] if form == "json" else [])]) == 0
    out = capsys.readouterr().out
    if form == "table":
        assert "friction law mismatch: the plateaus' frequencies differ by" in out, out
        assert "damper.static_friction_coefficient" in out and "poor fit" in out
        return
    result = json.loads(out)
    law = result["fit"]["friction_law"]
    assert law["status"] == MISMATCH and law["dof"] == 2 and law["chi2"] > law["limit"], law
    assert result["parameters"]["damper.static_friction_coefficient"]["status"] == POOR_FIT
    assert all(p["frequency_sigma"] > 0.0 for e in result["events"] for p in e["plateaus"])


def test_the_live_record_carries_the_friction_law_mismatch(slowly_falling_ring):
    """The same windows through the live stage: its ~/calibration record (and /diagnostics line) says mismatch and
    why, and the tracked μs is not the event's poor-fit number."""
    stage = CalibrationStage(known(gamma=0.5), CalibrationSettings(enabled=True, apply=True), HOP, _InWindow())
    series = windows(slowly_falling_ring, 1)
    for k in range(series.time.size):
        tone = SimpleNamespace(displacement_amplitude=series.amplitude[k], displacement_amplitude_std=WINDOW_SIGMA,
                               frequency=series.frequency[k])
        assert stage.observe(round(series.time[k] * 1e9), tone, series.normal_force[k]) is None
    (record,) = stage.flush(round((series.time[-1] + HOP) * 1e9))
    keys = dict(record.key_values())
    assert keys["calibration.friction_law"] == MISMATCH, keys
    assert keys["calibration.friction_law_reason"].startswith("friction law mismatch")
    assert keys["calibration.fit"] == POOR_FIT and keys["calibration.static_friction_status"] != IDENTIFIED
    assert stage.damper is stage.known.ring  # apply on, yet nothing calibrated to apply


class _InWindow(Executor):
    """Runs the identification at once (the stage's worker process would cost a Python start-up)."""

    def submit(self, fn, /, *args, **kwargs):
        future = Future()
        future.set_result(fn(*args, **kwargs))
        return future
