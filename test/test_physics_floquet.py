"""Monodromy matrices from saltation matrices (Appendix B) against finite differences of the one-period map."""

from __future__ import annotations

import math

import numpy as np
import pytest

from frictiondamper_ros.physics.kernel import Segment
from frictiondamper_ros.physics.parameters import OperatingPoint
from frictiondamper_ros.physics.simulation.events import one_period_map
from frictiondamper_ros.physics.simulation.floquet import (
    floquet_multipliers,
    monodromy_matrix,
    saltation_matrix,
    saltation_matrix_between,
    transition_matrix,
)
from frictiondamper_ros.physics.simulation.periodic_orbits import PeriodicOrbit, periodic_orbit


def finite_difference_monodromy(orbit: PeriodicOrbit, h: float = 1e-6) -> np.ndarray:
    """Central differences of the orbit-period map at the section (a slip instant)."""
    point, tau, x, v = orbit.point, orbit.tau_section, orbit.x_section, orbit.v_section
    J = np.zeros((2, 2))
    for column, (dx, dv) in enumerate(((h, 0.0), (0.0, h))):
        plus = one_period_map(point, x + dx, v + dv, tau, arrest=orbit.arrest, periods=orbit.periods)
        minus = one_period_map(point, x - dx, v - dv, tau, arrest=orbit.arrest, periods=orbit.periods)
        J[:, column] = (np.array(plus) - np.array(minus)) / (2.0 * h)
    return J


MONODROMY_POINTS = [
    OperatingPoint(0.3),  # sliding, r = 0
    OperatingPoint(0.7),  # stick-slip, r = 0
    OperatingPoint(0.7, gamma=0.7),  # γ < 1 stick-slip (stick → slip saltation ≠ I)
    OperatingPoint(0.4, r=0.5, zeta=0.1),  # sliding with spring and damper
    OperatingPoint(0.6, r=0.5, zeta=0.0),  # undamped stick-slip (B.9)
    OperatingPoint(0.8, r=0.3, zeta=0.95),  # heavy damping
    OperatingPoint(0.62, gamma=0.8, r=0.7, zeta=0.3),  # γ < 1 with spring and damper
    OperatingPoint(0.3, r=0.95, zeta=0.3),  # r close to 1
    OperatingPoint(0.5, gamma=0.7, r=0.97, zeta=0.5),  # r close to 1, γ < 1
    OperatingPoint(0.8, r=1.5, zeta=0.05),  # r ≥ 1
    OperatingPoint(0.2, r=5.0, zeta=0.0),  # four lock-ups per cycle
    OperatingPoint(0.9, gamma=0.5, r=4.6, zeta=0.01),  # period-5 sub-harmonic orbit
]


@pytest.mark.parametrize("point", MONODROMY_POINTS, ids=str)
def test_monodromy_matches_finite_differences(point: OperatingPoint) -> None:
    orbit = periodic_orbit(point, x0=0.0, v0=0.0, stuck=False)
    assert orbit.regime in ("sliding", "stick-slip")
    J = finite_difference_monodromy(orbit)
    # Central differences with h = 1e-6: truncation ~h² |P'''| ≈ 1e-12, rounding ~1e-16/h ≈ 1e-10 — 1e-6 relative
    # to the matrix norm is a wide margin (observed ~1e-9); an error in any saltation term shows up at O(1).
    scale = np.max(np.abs(orbit.monodromy))
    np.testing.assert_allclose(orbit.monodromy, J, rtol=0, atol=1e-6 * scale)


def test_multipliers_do_not_depend_on_the_section() -> None:
    # The monodromy matrix does not depend on which slip instant starts the period up to similarity: its
    # multipliers are the same from another section.
    orbit = periodic_orbit(OperatingPoint(0.62, gamma=0.8, r=0.7, zeta=0.3))
    first_stick = next(i for i, s in enumerate(orbit.segments) if s.kind == "stick")
    slip = orbit.segments[first_stick + 1]
    tau = slip.tau_start + 0.5 * slip.duration
    warm = periodic_orbit(orbit.point, x0=orbit.x_section, v0=orbit.v_section, tau0=orbit.tau_section)
    other = orbit.trajectory().state_at(np.array([tau]))
    shifted = periodic_orbit(orbit.point, x0=float(other[0][0]), v0=float(other[1][0]), tau0=tau)
    assert shifted.tau_section == tau
    np.testing.assert_allclose(np.sort(np.abs(shifted.floquet_multipliers)), np.sort(np.abs(warm.floquet_multipliers)),
                               atol=1e-12)


# --------------------------------------------------------------------------------------------------------------
# r = 0: Eqs. (13), (14), (16), (17)
# --------------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("f", [0.2, 0.45])
def test_rigid_body_multiplier_and_eq17_for_sliding(f: float) -> None:
    orbit = periodic_orbit(OperatingPoint(f))
    assert orbit.regime == "sliding"
    assert orbit.neutral_mode
    assert orbit.stable
    # The reversal instant t_p (Eq. 9: cos t_p = π f / 2) and, from Eq. (B.11) with r = 0, α = 1 − 2/(1 + sin t_p/f).
    t_p = math.acos(math.pi * f / 2.0)
    alpha = 1.0 - 2.0 / (1.0 + math.sin(t_p) / f)
    assert 0.0 < alpha < 1.0  # Eq. (16)
    multipliers = orbit.floquet_multipliers
    assert multipliers[0] == pytest.approx(1.0, abs=1e-12)  # rigid-body mode, exactly 1 up to rounding
    assert multipliers[1] == pytest.approx(alpha**2, rel=1e-10)  # Eq. (17)
    # Eq. (17): Φ_T = [[1, Δt1 + α Δt2 + α² Δt3], [0, α²]].
    d1, d2, d3 = (s.duration for s in orbit.segments)
    expected = np.array([[1.0, d1 + alpha * d2 + alpha**2 * d3], [0.0, alpha**2]])
    np.testing.assert_allclose(orbit.monodromy, expected, atol=1e-12)
    # Eq. (18): det Φ_T = det(S)².
    assert np.linalg.det(orbit.monodromy) == pytest.approx(alpha**2, rel=1e-10)


@pytest.mark.parametrize(("f", "gamma"), [(0.7, 1.0), (0.9, 1.0), (0.8, 0.7)])
def test_eq14_stick_slip_multipliers_one_and_zero(f: float, gamma: float) -> None:
    orbit = periodic_orbit(OperatingPoint(f, gamma))
    assert orbit.regime == "stick-slip"
    # Eq. (14) with the errata: the first multiplier is 1 (rigid body) and the other 0 (S1 singular).
    np.testing.assert_allclose(orbit.floquet_multipliers, [1.0, 0.0], atol=1e-12)
    # Φ_T = [[1, Δt1], [0, 0]] with Δt1 the first slip piece from the section.
    expected = np.array([[1.0, orbit.segments[0].duration], [0.0, 0.0]])
    np.testing.assert_allclose(orbit.monodromy, expected, atol=1e-12)
    assert orbit.stable and orbit.neutral_mode


def test_saltation_matrices_eq13() -> None:
    orbit = periodic_orbit(OperatingPoint(0.7))
    pairs = list(zip(orbit.segments[:-1], orbit.segments[1:], strict=True))
    into_stick = [saltation_matrix_between(orbit.point, a, b) for a, b in pairs if b.kind == "stick"]
    out_of_stick = [saltation_matrix_between(orbit.point, a, b) for a, b in pairs if a.kind == "stick"]
    assert len(into_stick) == len(out_of_stick) == 2
    for S1 in into_stick:
        np.testing.assert_allclose(S1, [[1.0, 0.0], [0.0, 0.0]], atol=1e-14)
    for S2 in out_of_stick:
        np.testing.assert_allclose(S2, np.eye(2), atol=1e-14)


def test_stick_to_slip_saltation_is_not_identity_when_gamma_below_one() -> None:
    # With f_d < f_s the acceleration jumps at break-away: f₊ − f₋ = (0, −s (1 − γ) f_s) (module docstring).
    orbit = periodic_orbit(OperatingPoint(0.62, gamma=0.8, r=0.7, zeta=0.3))
    pairs = list(zip(orbit.segments[:-1], orbit.segments[1:], strict=True))
    breakaways = [(a, b) for a, b in pairs if a.kind == "stick"]
    assert breakaways
    for a, b in breakaways:
        S2 = saltation_matrix_between(orbit.point, a, b)
        assert abs(S2[1, 0]) > 1e-3
        np.testing.assert_allclose(S2[0], [1.0, 0.0], atol=1e-15)
    # And the finite-difference check above (MONODROMY_POINTS) shows that this non-identity S2 is required:
    # with S2 = I the monodromy would be wrong.
    wrong = np.eye(2)
    M = transition_matrix(orbit.point, orbit.segments[0])
    for a, b in pairs:
        S = wrong if a.kind == "stick" else saltation_matrix_between(orbit.point, a, b)
        M = transition_matrix(orbit.point, b) @ S @ M
    J = finite_difference_monodromy(orbit)
    assert np.max(np.abs(M - J)) > 1e-3
    np.testing.assert_allclose(monodromy_matrix(orbit.point, orbit.segments), J, atol=1e-6)


# --------------------------------------------------------------------------------------------------------------
# Appendix B with a spring: (B.9), (B.11), (B.14), Fig. 10
# --------------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("f", "r"), [(0.6, 0.5), (0.8, 0.3), (0.4, 0.75), (0.62, 0.6)])
def test_eq_b9_undamped_stick_slip_multiplier(f: float, r: float) -> None:
    # (B.9): λ1 = cos²(ωn Δt3) and λ2 = 0 with Δt3 the slip duration (Δt3 = Δt5 + Δt1 by the half-wave symmetry).
    orbit = periodic_orbit(OperatingPoint(f, r=r, zeta=0.0))
    assert orbit.regime == "stick-slip"
    slips = [s for s in orbit.segments if s.kind == "slip"]
    first, middle, last = slips
    assert first.duration + last.duration == pytest.approx(middle.duration, abs=1e-10)
    expected = math.cos(r * middle.duration) ** 2
    assert orbit.floquet_multipliers[0].real == pytest.approx(expected, rel=1e-10)
    assert abs(orbit.floquet_multipliers[1]) < 1e-12
    np.testing.assert_allclose(orbit.monodromy, finite_difference_monodromy(orbit), atol=1e-6)
    assert orbit.stable and not orbit.neutral_mode


def _b_and_c(r: float, zeta: float) -> tuple[float, float]:
    """Appendix B, Eqs. (B.12), (B.13)."""
    wd = r * math.sqrt(1.0 - zeta**2)
    e = math.exp(zeta * r * math.pi)
    s, c = math.sin(wd * math.pi), math.cos(wd * math.pi)
    B = 0.5 * wd * (e + 1.0 / e + 2.0 * c) / s
    C = wd * (e + c + zeta / math.sqrt(1.0 - zeta**2) * s) / s
    return B, C


@pytest.mark.parametrize(("r", "zeta"), [(0.3, 0.0), (0.5, 0.1), (0.6, 0.3), (0.8, 0.5)])
@pytest.mark.parametrize("fraction", [0.3, 0.95])
def test_sliding_saltation_eq_b11_b14(r: float, zeta: float, fraction: float) -> None:
    B, C = _b_and_c(r, zeta)
    threshold = B / math.sqrt(1.0 + C**2)  # Eq. (38)/(B.13)
    f = fraction * threshold
    orbit = periodic_orbit(OperatingPoint(f, r=r, zeta=zeta))
    assert orbit.regime == "sliding"
    s22 = 1.0 - 2.0 / (2.0 + math.sqrt(1.0 / f**2 - 1.0 / B**2) - math.sqrt(1.0 / threshold**2 - 1.0 / B**2))
    reversals = [
        saltation_matrix_between(orbit.point, a, b)
        for a, b in zip(orbit.segments[:-1], orbit.segments[1:], strict=True)
    ]
    assert len(reversals) == 2
    for S in reversals:
        # (B.11) from the state at the reversal equals the closed form (B.14), and 0 < S22 < 1 (Eq. 16).
        np.testing.assert_allclose(S, [[1.0, 0.0], [0.0, s22]], atol=1e-12)
        assert 0.0 < S[1, 1] < 1.0
    # Eq. (18) generalized: det Φ_T = S22² e^{−2ζ r 2π}.
    det = np.linalg.det(orbit.monodromy)
    assert det == pytest.approx(s22**2 * math.exp(-4.0 * math.pi * zeta * r), rel=1e-9)
    assert orbit.stable


@pytest.mark.parametrize("zeta", [0.0, 0.1, 0.5])
def test_fig10_sliding_orbits_are_stable_and_tend_to_eq17(zeta: float) -> None:
    # Fig. 10: |λ| < 1 for the continuous sliding orbit over ωn/ω0 < 1, and λ → (1, α²) of Eq. (17) as r → 0.
    f = 0.3
    small = periodic_orbit(OperatingPoint(f, r=1e-5, zeta=zeta))
    free = periodic_orbit(OperatingPoint(f))
    # The multipliers move by O(ζ r) ≈ 1e-5 from their r = 0 values.
    np.testing.assert_allclose(np.abs(small.floquet_multipliers), np.abs(free.floquet_multipliers), atol=1e-4)
    for r in np.linspace(0.05, 0.7, 8):
        orbit = periodic_orbit(OperatingPoint(f, r=float(r), zeta=zeta))
        if orbit.regime != "sliding":
            continue
        assert orbit.stable
        assert np.max(np.abs(orbit.floquet_multipliers)) < 1.0


def test_fig10_undamped_sliding_multipliers_meet_b9_at_the_threshold() -> None:
    # Fig. 10(a): as r approaches the sliding → stick-slip boundary the sliding multipliers tend to the stick-slip
    # ones of (B.9). Bisection on the regime in r for f = 0.3, ζ = 0, then compare both sides.
    f = 0.3

    def regime(r: float) -> str:
        return periodic_orbit(OperatingPoint(f, r=r, zeta=0.0)).regime

    lo, hi = 0.70, 0.78
    assert regime(lo) == "sliding"
    assert regime(hi) == "stick-slip"
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if regime(mid) == "sliding" else (lo, mid)
    sliding = periodic_orbit(OperatingPoint(f, r=lo, zeta=0.0))
    stick_slip = periodic_orbit(OperatingPoint(f, r=hi, zeta=0.0))
    slip = max((s for s in stick_slip.segments if s.kind == "slip"), key=lambda s: s.duration)
    b9 = math.cos(hi * slip.duration) ** 2
    assert stick_slip.floquet_multipliers[0].real == pytest.approx(b9, rel=1e-9)
    np.testing.assert_allclose(np.abs(sliding.floquet_multipliers), [b9, 0.0], atol=1e-6)


# --------------------------------------------------------------------------------------------------------------
# API
# --------------------------------------------------------------------------------------------------------------


def test_floquet_multipliers_sorted_by_modulus() -> None:
    values = floquet_multipliers(np.array([[0.1, 0.0], [0.0, -0.9]]))
    np.testing.assert_allclose(values, [-0.9, 0.1])
    assert values.dtype == complex


def test_stuck_orbit_monodromy() -> None:
    orbit = periodic_orbit(OperatingPoint(1.2))
    np.testing.assert_array_equal(orbit.monodromy, [[1.0, 0.0], [0.0, 0.0]])
    assert orbit.neutral_mode and orbit.stable


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: floquet_multipliers(np.eye(3)), "monodromy must be a finite 2x2 matrix"),
        (lambda: floquet_multipliers(np.full((2, 2), np.nan)), "monodromy must be a finite 2x2 matrix"),
        (lambda: saltation_matrix(OperatingPoint(0.3), "jump", 0.0, 0.0, 1.0, 1), "transition must be one of"),
        (lambda: saltation_matrix(OperatingPoint(0.3), "reversal", 0.0, 0.0, 1.0, 0), "direction must be"),
        (lambda: monodromy_matrix(OperatingPoint(0.3), []), "segments must not be empty"),
        (
            lambda: saltation_matrix_between(
                OperatingPoint(0.3),
                Segment("stick", 0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.5),
                Segment("slip", 0, 1.0, 2.0, 0.0, 0.5, 0.0, 0.1),
            ),
            "direction must be",
        ),
    ],
)
def test_input_validation(call, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        call()
