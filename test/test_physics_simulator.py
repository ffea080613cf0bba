"""Exact simulator: against a brute-force solve_ivp integration and against the paper's simple closed forms.

The closed forms used here (Eqs. 2, 4, 8, 9, 20, 22–24, A.2, A.3, A.5, A.8) are written out in the tests
themselves, so nothing is checked against the module it came from.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from frictiondamper_ros.physics.parameters import OperatingPoint
from frictiondamper_ros.physics.simulation import one_period_map, simulate_motion
from frictiondamper_ros.physics.simulation.periodic_orbits import (
    PeriodicOrbitNotFoundError,
    periodic_orbit,
    stuck_force_amplitude,
)

from reference import reference_simulate, reference_steady_state

TWO_PI = 2.0 * math.pi
THRESHOLD = 1.0 / math.sqrt(1.0 + math.pi**2 / 4.0)  # Eq. (8)


def sliding_energy(f: float) -> float:
    """Eq. (22): e_d = 4 f sqrt(1 − π² f² / 4), continuous sliding of the mass on a moving base."""
    return 4.0 * f * math.sqrt(1.0 - math.pi**2 * f**2 / 4.0)


def stick_slip_energy(f_s: float, gamma: float = 1.0) -> tuple[float, float, float]:
    """Eqs. (2)/(A.2), (4)/(A.3) and (20) for r = 0: (t1, t2, e_d) of the stick-slip orbit."""
    f_d = gamma * f_s
    t1 = math.asin(f_s)

    def eq4(t2: float) -> float:
        return f_d * (t2 - t1) - (math.cos(t1) - math.cos(t2))

    # The slip starts with zero relative velocity and eq4 > 0 right after t1; the first root after it is t2.
    grid = t1 + np.linspace(1e-6, 2.0 * math.pi, 4001)
    values = np.array([eq4(t) for t in grid])
    k = int(np.flatnonzero(values <= 0.0)[0])
    t2 = brentq(eq4, grid[k - 1], grid[k], xtol=1e-15)
    dt = t2 - t1
    e_d = 2.0 * f_d * dt * ((math.sin(t1) - math.sin(t2)) / dt + math.cos(t1) - f_d * dt / 2.0)
    return t1, t2, e_d


# --------------------------------------------------------------------------------------------------------------
# Against the brute-force reference (scipy solve_ivp, DOP853, rtol = atol = 1e-12, events)
# --------------------------------------------------------------------------------------------------------------

# Sliding, stick-slip, γ < 1, damping, r close to 1, r ≥ 1 (several lock-ups), heavy damping.
REFERENCE_POINTS = [
    OperatingPoint(0.3),
    OperatingPoint(0.7),
    OperatingPoint(0.7, gamma=0.7),
    OperatingPoint(0.4, r=0.5, zeta=0.1),
    OperatingPoint(0.62, gamma=0.8, r=0.7, zeta=0.3),
    OperatingPoint(0.8, r=1.5, zeta=0.05),
    OperatingPoint(0.4, gamma=0.6, r=3.0, zeta=0.05),
    OperatingPoint(0.2, r=5.0, zeta=0.0),
    OperatingPoint(0.8, r=0.3, zeta=0.95),
]


@pytest.mark.parametrize("point", REFERENCE_POINTS, ids=str)
@pytest.mark.parametrize("arrest", ["static", "dynamic"])
def test_transient_matches_brute_force_integration(point: OperatingPoint, arrest: str) -> None:
    # Same generic initial state (slipping backwards), same 8 periods, transient included. DOP853 at
    # rtol = atol = 1e-12 keeps the global state error near 1e-10 over 8 periods and locates events on its
    # 7th-order dense output to the same level; e_d per period is an integral of the state, so 1e-7 relative
    # leaves a margin of about 100 over what the integrator delivers (observed: ~1e-11).
    periods = 8
    trajectory = simulate_motion(point, x0=0.3, v0=-0.5, tau0=0.2, periods=periods, arrest=arrest)
    reference = reference_simulate(point, x0=0.3, v0=-0.5, tau0=0.2, periods=periods, arrest=arrest)
    energy = trajectory.energy_per_period()
    assert energy.shape == (periods,)
    np.testing.assert_allclose(energy, reference.energy_per_period, rtol=1e-7, atol=1e-12)
    boundaries = 0.2 + TWO_PI * np.arange(periods + 1)
    x, v = trajectory.state_at(boundaries)
    np.testing.assert_allclose(np.column_stack([x, v]), reference.boundary_states, rtol=0, atol=1e-8)
    assert len(trajectory.lockup_instants()) == reference.lockups


def test_random_states_match_brute_force_integration() -> None:
    # 24 seeded random operating points and initial states (stuck or slipping, either arrest rule, r up to 6,
    # f_s above 1 too), 3 periods each. Same tolerance argument as above. Caught missed brief excursions of the
    # event functions (which is why the reference caps its step).
    rng = np.random.default_rng(20040539)
    for _ in range(24):
        point = OperatingPoint(
            float(rng.uniform(0.02, 1.2)),
            gamma=float(rng.choice([1.0, rng.uniform(0.3, 1.0)])),
            r=float(rng.choice([0.0, rng.uniform(0.0, 1.0), rng.uniform(1.0, 6.0)])),
            zeta=float(rng.choice([0.0, rng.uniform(0.0, 0.95)])),
        )
        start = {
            "x0": float(rng.normal()),
            "v0": float(2.0 * rng.normal()),
            "tau0": float(rng.uniform(0.0, 7.0)),
            "stuck": bool(rng.random() < 0.3),
            "arrest": str(rng.choice(["static", "dynamic"])),
        }
        trajectory = simulate_motion(point, periods=3, **start)
        reference = reference_simulate(point, periods=3, **start)
        np.testing.assert_allclose(
            trajectory.energy_per_period(), reference.energy_per_period, rtol=1e-7, atol=1e-10, err_msg=str(start)
        )


@pytest.mark.parametrize(
    "point",
    [OperatingPoint(0.45), OperatingPoint(0.8, r=1.5, zeta=0.05), OperatingPoint(0.62, gamma=0.8, r=0.7, zeta=0.3)],
    ids=str,
)
def test_periodic_orbit_energy_matches_brute_force_steady_state(point: OperatingPoint) -> None:
    # The brute force settles to 1e-11 absolute between periods (its convergence criterion); the orbit's e_d is
    # converged to ~1e-12 by Newton shooting. 1e-8 relative is the brute force's own accuracy budget.
    orbit = periodic_orbit(point)
    steady = reference_steady_state(point, stuck=True)
    assert orbit.e_d == pytest.approx(steady, rel=1e-8)


# --------------------------------------------------------------------------------------------------------------
# Mass on a moving base (r = 0): Eqs. (2), (4), (7)–(9), (20)–(24)
# --------------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("f", [0.02, 0.1, 0.3, 0.4502, 0.5, 0.53])
def test_sliding_energy_eq22(f: float) -> None:
    orbit = periodic_orbit(OperatingPoint(f))
    assert orbit.regime == "sliding"
    assert orbit.lockups_per_period == 0
    # Exact simulator + Newton to 1e-12 on the state: e_d exact to ~1e-12.
    assert orbit.e_d == pytest.approx(sliding_energy(f), rel=1e-10)


@pytest.mark.parametrize("f", [0.3, 0.5])
def test_sliding_switching_instants_eq7_eq9(f: float) -> None:
    orbit = periodic_orbit(OperatingPoint(f))
    changes = orbit.trajectory().friction_sign_changes()
    assert len(changes) == 2
    # Eq. (7): the friction reverses every half period exactly.
    assert changes[1] - changes[0] == pytest.approx(math.pi, abs=1e-10)
    # Eq. (9): f = (2/π) cos ω0 t1 at the reversal where the base decelerates (t1 mod π in (0, π/2)).
    t1 = math.remainder(changes[0], math.pi) % math.pi
    assert 0.0 < t1 < math.pi / 2
    assert f == pytest.approx(2.0 / math.pi * math.cos(t1), rel=1e-10)


def test_threshold_eq8_is_where_the_regime_changes() -> None:
    assert math.isclose(THRESHOLD, 0.5370, abs_tol=5e-5)

    def regime(f: float) -> str:
        return periodic_orbit(OperatingPoint(f)).regime

    lo, hi = 0.50, 0.56
    assert regime(lo) == "sliding"
    assert regime(hi) == "stick-slip"
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if regime(mid) == "sliding" else (lo, mid)
    # Bisection to 6e-11; at the threshold the sliding orbit's arrest is tangential, so the boundary is sharp.
    assert 0.5 * (lo + hi) == pytest.approx(THRESHOLD, abs=1e-9)


def test_optimum_eq23_eq24() -> None:
    def negative_energy(f: float) -> float:
        return -periodic_orbit(OperatingPoint(f)).e_d

    result = minimize_scalar(negative_energy, bounds=(0.3, 0.53), method="bounded", options={"xatol": 1e-9})
    # e_d is exact to ~1e-12 and its curvature at the optimum is ~10, so the argmax is resolved to ~1e-6.
    assert result.x == pytest.approx(math.sqrt(2.0) / math.pi, abs=1e-5)  # Eq. (23): 0.4502
    assert -result.fun == pytest.approx(4.0 / math.pi, rel=1e-10)  # Eq. (24): 1.2732


@pytest.mark.parametrize("f", [0.55, 0.7, 0.9, 0.99])
def test_stick_slip_eq2_eq4_eq20(f: float) -> None:
    t1, t2, e_d = stick_slip_energy(f)
    orbit = periodic_orbit(OperatingPoint(f))
    assert orbit.regime == "stick-slip"
    assert orbit.lockups_per_period == 2
    assert orbit.e_d == pytest.approx(e_d, rel=1e-10)
    # Break-away where sin τ = ±f (Eq. 2), lock-up at t2 of Eq. (4), both mod π (Eq. 5).
    segments = orbit.segments
    breakaways = [b.tau_start for a, b in itertools.pairwise(segments) if a.kind == "stick"]
    lockups = orbit.trajectory().lockup_instants()
    assert len(breakaways) == 2
    for tau in breakaways:
        assert math.remainder(tau - t1, math.pi) == pytest.approx(0.0, abs=1e-10)
    for tau in lockups:
        assert math.remainder(tau - t2, math.pi) == pytest.approx(0.0, abs=1e-10)


@pytest.mark.parametrize("f", [1.0, 1.3])
def test_permanently_stuck_for_f_at_least_one(f: float) -> None:
    orbit = periodic_orbit(OperatingPoint(f))
    assert orbit.regime == "stuck"
    assert orbit.e_d == 0.0
    assert orbit.stable
    # From a fast slipping start the block locks once and then never slips again.
    trajectory = simulate_motion(OperatingPoint(f), x0=0.0, v0=3.0, periods=5)
    energy = trajectory.energy_per_period()
    assert energy[0] > 0.0
    assert np.all(energy[2:] == 0.0)
    assert trajectory.segments[-1].kind == "stick"


@pytest.mark.parametrize("t1", [0.3, 1.2])
def test_fig4_half_and_full_cycles_converge(t1: float) -> None:
    # Fig. 4: f_r = 0.2, start sliding at t1 with zero relative velocity; the spacing of the velocity extrema
    # (friction reversals) over π (half cycle) and 2π (full cycle) tends to 1 (Eq. 7).
    trajectory = simulate_motion(OperatingPoint(0.2), x0=0.0, v0=math.cos(t1), tau0=t1, periods=16)
    changes = trajectory.friction_sign_changes()
    half = np.diff(changes) / math.pi
    full = (changes[2:] - changes[:-2]) / TWO_PI
    assert abs(half[0] - 1.0) > 1e-2  # a visible transient
    # The half-cycle error contracts by the multiplier α² ≈ 0.42 per period (Eq. 17); after ~14 periods < 1e-4.
    np.testing.assert_allclose(half[-6:], 1.0, atol=1e-4)
    np.testing.assert_allclose(full[-6:], 1.0, atol=1e-4)


def test_fig4_initial_values_give_different_transients() -> None:
    a = simulate_motion(OperatingPoint(0.2), v0=math.cos(0.3), tau0=0.3, periods=4).friction_sign_changes()
    b = simulate_motion(OperatingPoint(0.2), v0=math.cos(1.2), tau0=1.2, periods=4).friction_sign_changes()
    assert abs((a[1] - a[0]) - (b[1] - b[0])) > 1e-2


# --------------------------------------------------------------------------------------------------------------
# Appendix A: γ < 1, the uncertain band and the arrest rule
# --------------------------------------------------------------------------------------------------------------

GAMMA = 0.7


def f_s1(gamma: float) -> float:
    """Eq. (A.5): onset of the stick-slip region."""

    def a5(f: float) -> float:
        return (
            gamma * f * (math.pi + math.asin(gamma * f) - math.asin(f))
            - math.sqrt(1 - f * f)
            - math.sqrt(1 - gamma**2 * f * f)
        )

    return brentq(a5, 0.3, 1.0 - 1e-12, xtol=1e-15)


def f_s2(gamma: float) -> float:
    """Eq. (A.8): end of the continuous-sliding region."""
    return 1.0 / math.sqrt(1.0 + math.pi**2 * gamma**2 / 4.0)


def test_appendix_a_band_values() -> None:
    assert f_s1(GAMMA) == pytest.approx(0.75570, abs=5e-6)
    assert f_s2(GAMMA) == pytest.approx(0.67282, abs=5e-6)
    assert math.isclose(THRESHOLD / GAMMA, 0.76718, abs_tol=5e-6)


def _boundary(arrest: str, lo: float, hi: float, **start) -> float:
    def regime(f: float) -> str:
        return periodic_orbit(OperatingPoint(f, GAMMA), arrest=arrest, **start).regime

    assert regime(lo) == "sliding"
    assert regime(hi) == "stick-slip"
    for _ in range(28):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if regime(mid) == "sliding" else (lo, mid)
    return 0.5 * (lo + hi)


def test_static_rule_switches_to_stick_slip_at_f_s2() -> None:
    # Classical stiction: sliding continues only while |F_req| > f_s at the reversal (Eq. A.7).
    assert _boundary("static", 0.6, 0.74) == pytest.approx(f_s2(GAMMA), abs=1e-8)


def test_dynamic_rule_from_stuck_start_switches_at_f_s1() -> None:
    # Without re-established stiction the stick-slip orbit needs |F_req| ≤ f_d at the arrest (Eq. A.4).
    assert _boundary("dynamic", 0.7, 0.8) == pytest.approx(f_s1(GAMMA), abs=1e-8)


@pytest.mark.parametrize("f", [0.70, 0.74])
def test_uncertain_band_two_branches(f: float) -> None:
    # Inside f_s2 < f_s < f_s1 the two rules give the two curves of Fig. 9: stick-slip (lower, Eqs. A.2, A.3, 20)
    # and continuous sliding with the dynamic friction (upper, Eq. 22 with f_d).
    assert f_s2(GAMMA) < f < f_s1(GAMMA)
    lower = periodic_orbit(OperatingPoint(f, GAMMA), arrest="static")
    upper = periodic_orbit(OperatingPoint(f, GAMMA), arrest="dynamic")
    assert lower.regime == "stick-slip"
    assert upper.regime == "sliding"
    assert lower.e_d == pytest.approx(stick_slip_energy(f, GAMMA)[2], rel=1e-10)
    assert upper.e_d == pytest.approx(sliding_energy(GAMMA * f), rel=1e-10)
    assert lower.e_d < upper.e_d


@pytest.mark.parametrize("f", [0.76, 0.765])
def test_dynamic_rule_bistability(f: float) -> None:
    # For f_s1 ≤ f_s < 0.5370/γ both orbits exist under the dynamic rule; the initial state selects one.
    assert f_s1(GAMMA) < f < THRESHOLD / GAMMA
    point = OperatingPoint(f, GAMMA)
    f_d = GAMMA * f
    t1 = math.acos(math.pi * f_d / 2.0)  # Eq. (9) with f_d: reversal of the sliding orbit
    # Start stuck: the stick-slip branch. Start sliding (block at rest at t1 + π/2, on the sliding orbit's
    # velocity, offset by 0.01): the sliding branch. The transient is followed, no Newton short-cut.
    stuck_start = periodic_orbit(point, arrest="dynamic", follow_transient=True)
    sliding_start = periodic_orbit(
        point, arrest="dynamic", x0=0.0, v0=0.01, tau0=t1 + math.pi / 2, stuck=False, follow_transient=True
    )
    assert stuck_start.regime == "stick-slip"
    assert sliding_start.regime == "sliding"
    assert stuck_start.e_d == pytest.approx(stick_slip_energy(f, GAMMA)[2], rel=1e-10)
    assert sliding_start.e_d == pytest.approx(sliding_energy(f_d), rel=1e-10)
    assert stuck_start.stable and sliding_start.stable
    # The same from plain simulation: the last period's energy.
    e_stuck = simulate_motion(point, stuck=True, periods=12, arrest="dynamic").energy_per_period()[-1]
    sliding_run = simulate_motion(point, v0=0.01, tau0=t1 + math.pi / 2, periods=12, arrest="dynamic")
    e_slide = sliding_run.energy_per_period()[-1]
    assert e_stuck == pytest.approx(stuck_start.e_d, rel=1e-9)
    assert e_slide == pytest.approx(sliding_start.e_d, rel=1e-9)
    # Under the static rule the sliding orbit does not exist here: the same sliding start ends in stick-slip.
    static = periodic_orbit(point, x0=0.0, v0=0.01, tau0=t1 + math.pi / 2, stuck=False, follow_transient=True)
    assert static.regime == "stick-slip"


def test_rules_agree_outside_the_band() -> None:
    for f in (0.5, 0.9):
        a = periodic_orbit(OperatingPoint(f, GAMMA), arrest="static")
        b = periodic_orbit(OperatingPoint(f, GAMMA), arrest="dynamic")
        assert a.regime == b.regime
        assert a.e_d == pytest.approx(b.e_d, rel=1e-10)


# --------------------------------------------------------------------------------------------------------------
# Beyond the paper: r ≥ 1, stuck families, creep
# --------------------------------------------------------------------------------------------------------------


def test_several_lockups_per_cycle_at_high_frequency_ratio() -> None:
    orbit = periodic_orbit(OperatingPoint(0.2, r=5.0, zeta=0.0), x0=0.0, v0=0.0, stuck=False)
    assert orbit.regime == "stick-slip"
    assert orbit.periods == 1
    assert orbit.lockups_per_period == 4
    assert orbit.stable
    reference = reference_simulate(orbit.point, x0=orbit.x_section, v0=orbit.v_section, tau0=orbit.tau_section,
                                   periods=2)
    assert reference.lockups == 8
    np.testing.assert_allclose(reference.energy_per_period, orbit.e_d, rtol=1e-8)


def test_subharmonic_orbit_is_detected_with_its_period() -> None:
    # r = 4.6, ζ = 0.01, γ = 0.5, f_s = 0.9: from rest the motion settles on an orbit of period 5 base periods
    # (4 lock-ups in those 5 periods). The brute force, started on the orbit, repeats the same five energies.
    point = OperatingPoint(0.9, gamma=0.5, r=4.6, zeta=0.01)
    orbit = periodic_orbit(point, x0=0.0, v0=0.0, stuck=False)
    assert orbit.periods == 5
    assert orbit.lockups_per_period == 4
    assert orbit.stable
    reference = reference_simulate(point, x0=orbit.x_section, v0=orbit.v_section, tau0=orbit.tau_section, periods=10)
    energy = reference.energy_per_period
    np.testing.assert_allclose(energy[5:], energy[:5], rtol=1e-8)
    assert np.ptp(energy[:5]) > 1e-3  # not period 1
    assert orbit.e_d == pytest.approx(float(np.mean(energy[:5])), rel=1e-8)
    np.testing.assert_allclose(reference.boundary_states[5], [orbit.x_section, orbit.v_section], atol=1e-8)
    # The long transient from rest settles on it: its periods (windows from τ = 0, not from the section) repeat
    # with period 5, and five consecutive ones dissipate 5 e_d.
    late = simulate_motion(point, x0=0.0, v0=0.0, periods=200).energy_per_period()[-10:]
    np.testing.assert_allclose(late[5:], late[:5], rtol=1e-8)
    assert float(np.mean(late[5:])) == pytest.approx(orbit.e_d, rel=1e-8)


def test_undamped_integer_resonance_is_reported_not_faked() -> None:
    # r = 2, ζ = 0: the free oscillation has period π, the slip map has a neutral direction and the transient does
    # not settle to an isolated stable orbit; the search must say so rather than return a made-up orbit.
    with pytest.raises(PeriodicOrbitNotFoundError, match="no stable periodic orbit"):
        periodic_orbit(OperatingPoint(0.4, r=2.0, zeta=0.0), x0=0.0, v0=0.0, stuck=False,
                       max_transient_periods=60)


def test_stuck_family_near_resonance() -> None:
    point = OperatingPoint(0.3, r=0.97, zeta=0.05)
    amplitude = stuck_force_amplitude(point)
    assert amplitude == pytest.approx(math.hypot(1 - 0.97**2, 2 * 0.05 * 0.97), rel=1e-15)
    assert amplitude < point.f_s
    orbit = periodic_orbit(point)  # starts stuck at x = 0: the spring carries the inertia, the stick holds
    assert orbit.regime == "stuck"
    assert orbit.e_d == 0.0
    trajectory = simulate_motion(point, stuck=True, periods=3)
    assert len(trajectory.segments) == 1


def test_gamma_one_creep_ends_on_the_edge_of_the_stuck_family() -> None:
    # With γ = 1 and a stuck family (R < f_s) a slipping start creeps: one small slip per period, always the same
    # direction, shrinking algebraically. The orbit returned is the limit, the stuck orbit with |C| = f_s − R.
    point = OperatingPoint(0.8, r=0.5, zeta=0.1)
    trajectory = simulate_motion(point, x0=0.0, v0=3.0, periods=40)
    energy = trajectory.energy_per_period()
    assert np.all(np.diff(energy[5:]) < 0.0)
    assert energy[-1] > 0.0
    orbit = periodic_orbit(point, x0=0.0, v0=3.0, stuck=False)
    assert orbit.regime == "stuck"
    assert orbit.e_d == 0.0
    offset = point.r**2 * (orbit.x_section - math.sin(orbit.tau_section))
    assert abs(offset) + stuck_force_amplitude(point) == pytest.approx(point.f_s, abs=1e-12)


@pytest.mark.parametrize("zeta", [0.0, 0.2, 0.9])
@pytest.mark.parametrize("f", [0.3, 0.7])
def test_soft_spring_limit_is_continuous_with_the_free_mass(f: float, zeta: float) -> None:
    # r → 0 must join the mass on a moving base continuously: e_d moves by O(ζ r) (O(r²) when ζ = 0) and the
    # rigid-body multiplier becomes 1 − O(r²), numerically neutral for tiny r.
    free = periodic_orbit(OperatingPoint(f))
    for r in (1e-12, 1e-8, 1e-5):
        orbit = periodic_orbit(OperatingPoint(f, r=r, zeta=zeta))
        assert orbit.regime == free.regime
        assert orbit.stable
        assert orbit.e_d == pytest.approx(free.e_d, rel=10.0 * r + 1e-12)
        np.testing.assert_allclose(np.abs(orbit.floquet_multipliers), np.abs(free.floquet_multipliers), atol=10 * r)


def test_stuck_start_with_excess_force_breaks_away_at_once() -> None:
    point = OperatingPoint(0.5)
    tau0 = 1.2  # |F_req| = sin(1.2) = 0.93 > f_s
    trajectory = simulate_motion(point, x0=0.0, tau0=tau0, stuck=True, periods=1)
    first = trajectory.segments[0]
    assert first.kind == "slip"
    assert first.tau_start == tau0
    assert first.direction == -1  # F_req = −sin τ < 0


# --------------------------------------------------------------------------------------------------------------
# API behaviour
# --------------------------------------------------------------------------------------------------------------


def test_trajectory_state_and_energy_consistency() -> None:
    point = OperatingPoint(0.62, gamma=0.8, r=0.7, zeta=0.3)
    trajectory = simulate_motion(point, x0=0.1, v0=0.4, periods=3.5)
    assert trajectory.energy_per_period().shape == (3,)
    segments = trajectory.segments
    for a, b in itertools.pairwise(segments):
        assert a.tau_end == b.tau_start
        assert a.x_end == b.x_start
        assert a.v_end == pytest.approx(b.v_start, abs=1e-15)
        assert a.v_end == pytest.approx(math.cos(a.tau_end), abs=1e-12)  # every event has zero relative velocity
    # state_at agrees with the segment ends, and e_d with a fine quadrature of f_d |cos τ − v|.
    x, v = trajectory.state_at(np.array([s.tau_end for s in segments]))
    np.testing.assert_allclose(x, [s.x_end for s in segments], atol=1e-12)
    tau = np.linspace(0.0, TWO_PI, 200001)
    _, v = trajectory.state_at(tau)
    u = np.abs(np.cos(tau) - v)
    quadrature = point.f_d * np.sum(0.5 * (u[1:] + u[:-1]) * np.diff(tau))
    # Trapezoid with h = 3e-5 on a function with kinks at the events: error ~h² ≈ 1e-9.
    assert trajectory.energy_per_period()[0] == pytest.approx(quadrature, rel=1e-7)


def test_one_period_map_is_the_simulation_over_two_pi() -> None:
    point = OperatingPoint(0.4, r=0.5, zeta=0.1)
    x, v = one_period_map(point, 0.2, -0.3, 0.5)
    trajectory = simulate_motion(point, x0=0.2, v0=-0.3, tau0=0.5, periods=1)
    assert (x, v) == (trajectory.segments[-1].x_end, trajectory.segments[-1].v_end)
    x2, v2 = one_period_map(point, 0.2, -0.3, 0.5, periods=2)
    assert (x2, v2) == pytest.approx(one_period_map(point, x, v, 0.5 + TWO_PI), abs=1e-13)


def test_warm_start_is_fast_path_and_agrees() -> None:
    point = OperatingPoint(0.8, r=1.5, zeta=0.05)
    cold = periodic_orbit(point)
    warm = periodic_orbit(point, x0=cold.x_section + 1e-3, v0=cold.v_section - 1e-3, tau0=cold.tau_section)
    assert warm.e_d == pytest.approx(cold.e_d, rel=1e-11)
    assert warm.tau_section == cold.tau_section
    assert warm.residual <= 1e-12 * max(1.0, abs(warm.x_section), abs(warm.v_section))


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: simulate_motion(OperatingPoint(0.3), arrest="kinetic"), "arrest must be one of"),
        (lambda: simulate_motion(OperatingPoint(0.3), periods=0.0), r"periods must be in \(0, inf\)"),
        (lambda: simulate_motion(OperatingPoint(0.3), periods=-1.0), r"periods must be in \(0, inf\)"),
        (lambda: simulate_motion(OperatingPoint(0.3), periods=math.inf), "periods must be a finite number"),
        (lambda: simulate_motion(OperatingPoint(0.3), x0=math.nan), "x0 must be a finite number"),
        (lambda: simulate_motion(OperatingPoint(0.3), v0=math.nan), "v0 must be a finite number"),
        (lambda: simulate_motion(OperatingPoint(0.3), tau0=math.inf), "tau0 must be a finite number"),
        (lambda: simulate_motion(OperatingPoint(0.3), stuck="yes"), "stuck must be a bool"),
        (lambda: simulate_motion((0.3, 1.0, 0.0, 0.0)), "point must be an OperatingPoint"),
        (lambda: one_period_map(OperatingPoint(0.3), math.nan, 0.0, 0.0), "x must be a finite number"),
        (lambda: one_period_map(OperatingPoint(0.3), 0.0, 0.0, 0.0, periods=0), "periods must be an integer"),
        (lambda: one_period_map(OperatingPoint(0.3), 0.0, 0.0, 0.0, arrest="x"), "arrest must be one of"),
        (lambda: periodic_orbit(OperatingPoint(0.3), arrest="Static"), "arrest must be one of"),
        (lambda: periodic_orbit(OperatingPoint(0.3), x0=math.nan, v0=0.0), "x0 must be a finite number"),
        (lambda: periodic_orbit(OperatingPoint(0.3), tol=0.0), r"tol must be in \(0, 0.001\)"),
        (lambda: periodic_orbit(OperatingPoint(0.3), max_period=0), "max_period must be an integer"),
        (lambda: periodic_orbit(OperatingPoint(0.3), max_transient_periods=0), "max_transient_periods must be"),
        (lambda: simulate_motion(OperatingPoint(0.3), periods=1).state_at(np.array([10.0])), "tau must lie in"),
        (lambda: simulate_motion(OperatingPoint(0.3), periods=1).state_at(np.array([math.nan])), "tau must lie in"),
    ],
)
def test_input_validation(call, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        call()


def test_undamped_resonance_gives_the_bounded_orbit_not_a_runaway_newton_state():
    # r = 2, ζ = 0: Newton once "converged" to a state of order 1e12 (residual small only relative to it) and
    # reported e_d = 2e13. The bounded sliding orbit is the one the closed form of Sec. 4 gives.
    from frictiondamper_ros.physics import solve_steady_state

    point = OperatingPoint(0.225, 1.0, 2.0, 0.0)
    orbit = periodic_orbit(point)
    assert max(abs(orbit.x_section), abs(orbit.v_section)) < 10.0
    assert orbit.e_d == pytest.approx(solve_steady_state(point).e_d, rel=1e-9)


def test_transient_period_events_agree_with_the_ulp_refined_simulation():
    """_transient_period stops refining slip ends at |u| ≤ 1e-15 (1 + |x| + |v|); with |u'| ≳ 1e-2 at these events
    the event times move by ≲ 1e-12 (the 1e-11 bound leaves a factor 10), the phase sequence not at all."""
    from frictiondamper_ros.physics.simulation.events import transient_period

    for point in (OperatingPoint(0.7, 1.0, 1.3, 0.05), OperatingPoint(0.9, 0.7, 1.2, 0.5),
                  OperatingPoint(0.5, 1.0, 3.0, 0.1), OperatingPoint(0.3, 0.6, 0.5, 0.2)):
        exact = simulate_motion(point, stuck=True, periods=1.0).segments
        coarse = transient_period(point, 0.0, 0.0, 1.0, True)
        assert [(s.kind, s.direction) for s in coarse] == [(s.kind, s.direction) for s in exact]
        for a, b in zip(coarse, exact, strict=True):
            assert abs(a.tau_end - b.tau_end) < 1e-11 and abs(a.x_end - b.x_end) < 1e-11


def test_transient_period_up_to_a_lockup_is_the_prefix_of_the_period():
    """With max_lockups = 2 the transient stops at its second lock-up: the same phases as the whole period up to
    there (same arithmetic, so equal), then a zero-length stick at the lock-up state (x, v = cos τ)."""
    from frictiondamper_ros.physics.simulation.events import transient_period

    for point in (OperatingPoint(0.7, 1.0, 1.3, 0.05), OperatingPoint(0.9, 0.7, 1.2, 0.5),
                  OperatingPoint(12.3, 1.0, 5.5, 0.05)):
        whole = transient_period(point, 0.0, 0.0, 1.0, True)
        short = transient_period(point, 0.0, 0.0, 1.0, True, max_lockups=2)
        ends = [i for i, (a, b) in enumerate(itertools.pairwise(whole))
                if a.kind == "slip" and b.kind == "stick"]
        assert len(ends) >= 2
        cut = ends[1] + 1
        assert short[:cut] == whole[:cut]
        mark = short[cut]
        assert len(short) == cut + 1 and mark.kind == "stick" and mark.duration == 0.0
        assert mark.tau_start == whole[cut].tau_start and mark.x_start == whole[cut].x_start
        assert mark.v_start == pytest.approx(math.cos(mark.tau_start), abs=1e-15)


@pytest.mark.parametrize(("r", "zeta"), [(3.84, 0.008), (2.0, 0.0), (5.5, 0.05), (1.3, 0.1), (0.5, 0.02)])
def test_dip_depth_bounds_the_relative_velocity_between_scan_points(r: float, zeta: float) -> None:
    """The slip-end scan skips locating a dip of s·u between two scan points whose smaller value exceeds
    events._dip_depth: on dense samples of the slip motion (solve_ivp on x'' + 2ζr x' + r² x = f, independent of
    the kernel's closed form), no dip of u or −u on any scan interval goes deeper than that below its ends."""
    from scipy.integrate import solve_ivp

    from frictiondamper_ros.physics.kernel import slip_constants
    from frictiondamper_ros.physics.simulation import events

    sc = slip_constants(r, zeta)
    step = events._scan_step(r)
    intervals, per_interval = 96, 40
    rng = np.random.default_rng(24)
    deepest = 0.0
    for _ in range(6):
        x0, v0, tau_s = rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0), rng.uniform(0.0, TWO_PI)
        force = rng.choice([-1.0, 1.0]) * rng.uniform(0.05, 2.0)
        t = np.linspace(0.0, intervals * step, intervals * per_interval + 1)
        motion = solve_ivp(lambda _, y, f=force: (y[1], f - r * r * y[0] - 2.0 * zeta * r * y[1]), (0.0, t[-1]),
                           (x0, v0), t_eval=t, rtol=1e-11, atol=1e-12)
        u = np.cos(tau_s + t) - motion.y[1]
        dip = events._dip_depth(sc, x0, v0, force)
        for f in (u, -u):
            pieces = f[:-1].reshape(intervals, per_interval)
            ends = np.minimum(pieces[:, 0], f[per_interval::per_interval])
            depth = ends - pieces.min(axis=1)
            deepest = max(deepest, float(depth.max() / dip))
            assert np.all(depth <= dip + 1e-9)
    assert deepest > 1e-3  # the samples do dip between scan points: the bound is tested, not vacuous
