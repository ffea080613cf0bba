"""The public non-dimensional API (evaluate, optimum) against the exact simulator.

Floquet multipliers are checked three ways: the closed-form orbit's monodromy (model) against P1's
``floquet.monodromy_matrix`` on the same switching instants, and both against central finite differences of the
simulator's one-period map (the Jacobian of the stroboscopic map is the monodromy matrix, Eq. 11).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from frictiondamper_ros.physics import closed_forms as smd
from frictiondamper_ros.physics import optimal_friction, regime_boundaries, solve_steady_state
from frictiondamper_ros.physics.closed_forms import moving_base as mb
from frictiondamper_ros.physics.parameters import OperatingPoint
from frictiondamper_ros.physics.simulation.events import TWO_PI, one_period_map
from frictiondamper_ros.physics.simulation.floquet import floquet_multipliers, monodromy_matrix
from frictiondamper_ros.physics.simulation.periodic_orbits import periodic_orbit
from frictiondamper_ros.physics.steady_state.evaluation import REGIMES, orbit_segments

P = OperatingPoint


def finite_difference_monodromy(point: OperatingPoint, tau0: float, x: float, v: float, arrest: str = "static",
                                h: float = 1e-7) -> np.ndarray:
    """Central differences of the one-period map at a slipping state (error O(h²) ≈ 1e-12 plus roundoff/h)."""
    J = np.zeros((2, 2))
    for k, (dx, dv) in enumerate(((h, 0.0), (0.0, h))):
        plus = np.array(one_period_map(point, x + dx, v + dv, tau0, arrest=arrest))
        minus = np.array(one_period_map(point, x - dx, v - dv, tau0, arrest=arrest))
        J[:, k] = (plus - minus) / (2 * h)
    return J


def sorted_multipliers(values) -> np.ndarray:
    values = np.asarray(values, dtype=complex)
    return values[np.lexsort((values.imag, values.real, -np.abs(values)))]


FLOQUET_POINTS = [
    P(0.3),  # sliding, r = 0: multipliers 1 and α² (Eq. 17)
    P(0.7),  # stick-slip, r = 0: 1 and 0 (Eq. 14)
    P(0.3, 1.0, 0.5, 0.1),  # sliding, complex pair
    P(0.7, 1.0, 0.5, 0.1),  # stick-slip
    P(0.17, 1.0, 0.9, 0.0),  # undamped stick-slip (B.8, B.9)
    P(0.7, 0.7, 0.3, 0.1),  # uncertain: both branches
    P(0.8, 0.7, 0.5, 0.3),  # stick-slip with γ < 1 (break-away saltation ≠ I)
    P(0.4, 1.0, 0.95, 0.7),  # sliding near r = 1, heavy damping
]


@pytest.mark.parametrize("point", FLOQUET_POINTS, ids=str)
def test_floquet_multipliers_three_ways(point):
    result = solve_steady_state(point)
    branches = [result.sliding, result.stick_slip] if result.regime == "uncertain" else [result]
    for branch in branches:
        assert branch.method == "closed form"
        segments = orbit_segments(branch)
        theirs = floquet_multipliers(monodromy_matrix(point, segments))
        assert np.allclose(sorted_multipliers(branch.floquet_multipliers), sorted_multipliers(theirs), atol=1e-10)
        fd = finite_difference_monodromy(point, segments[0].tau_start, segments[0].x_start, segments[0].v_start,
                                         arrest="static" if branch.regime == "stick-slip" else "dynamic")
        # FD with h = 1e-7 on an exact map: ~1e-8 absolute.
        assert np.allclose(sorted_multipliers(branch.floquet_multipliers), sorted_multipliers(floquet_multipliers(fd)),
                           atol=1e-6)
        assert branch.stable == bool(np.all(np.abs(branch.floquet_multipliers) < 1 + 1e-9))


def test_floquet_analytic_forms_14_17_b9():
    # (14): stick-slip on a moving base, Φ_T = [[1, Δt1], [0, 0]], multipliers 1 and 0 (errata: the FIRST is 1).
    assert np.allclose(sorted_multipliers(solve_steady_state(P(0.7)).floquet_multipliers), [1.0, 0.0], atol=1e-12)
    # (17): sliding on a moving base, multipliers 1 and α² with α of (B.11).
    for f in (0.1, 0.3, 0.5):
        alpha = mb.alpha_sliding(f)
        assert 0.0 < alpha < 1.0
        multipliers = solve_steady_state(P(f)).floquet_multipliers
        assert np.allclose(sorted_multipliers(multipliers), [1.0, alpha**2], atol=1e-12)
    # (B.9): undamped stick-slip, λ1 = cos²(ωn Δt_slip), λ2 = 0 (the paper leaves it unchecked).
    for point in (P(0.17, 1.0, 0.9, 0.0), P(0.6, 1.0, 0.5, 0.0), P(0.7, 1.0, 0.2, 0.0)):
        e = solve_steady_state(point)
        assert e.regime == "stick-slip"
        lam = math.cos(point.r * (e.tau2 - e.tau1)) ** 2
        fd = finite_difference_monodromy(point, *_mid_slip_state(e))
        assert np.allclose(sorted_multipliers(floquet_multipliers(fd)), [lam, 0.0], atol=1e-6)


def _mid_slip_state(e):
    segment = orbit_segments(e)[0]
    return segment.tau_start, segment.x_start, segment.v_start


# --------------------------------------------------------------------------------------------------------------------
# Regimes and values of solve_steady_state()


@pytest.mark.parametrize(
    "point",
    [P(0.2), P(0.6), P(1.0), P(3.0), P(0.5, 0.7), P(0.7, 0.7), P(0.74, 0.7), P(0.8, 0.7), P(0.95, 0.3),
     P(0.3, 1.0, 0.5, 0.1), P(0.6, 1.0, 0.5, 0.1), P(0.76, 1.0, 0.5, 0.0), P(0.6, 0.7, 0.3, 0.1),
     P(0.69, 0.7, 0.3, 0.1), P(0.75, 0.7, 0.3, 0.1), P(0.45, 1.0, 0.95, 0.7), P(0.8, 1.0, 0.95, 0.7)],
    ids=str,
)
def test_evaluate_matches_simulator(point):
    result = solve_steady_state(point)
    assert result.regime in REGIMES
    assert result.method == "closed form"
    static = periodic_orbit(point, arrest="static")
    # The top-level numbers are the damper-at-rest, static-arrest steady state.
    assert result.e_d == pytest.approx(static.e_d, rel=1e-9, abs=1e-12)
    if result.regime == "uncertain":
        assert static.regime == "stick-slip"
        assert result.stick_slip.e_d == pytest.approx(static.e_d, rel=1e-9)
        assert result.sliding.regime == "sliding"
        assert result.friction_threshold < point.f_s < result.sliding_branch_threshold
        # The sliding branch is the dynamic-arrest orbit (reached by Newton shooting from a sliding state).
        segment = orbit_segments(result.sliding)[0]
        dynamic = periodic_orbit(point, arrest="dynamic", x0=segment.x_start, v0=segment.v_start,
                                 tau0=segment.tau_start)
        assert dynamic.regime == "sliding"
        assert result.sliding.e_d == pytest.approx(dynamic.e_d, rel=1e-9)
        assert result.sliding.e_d > result.stick_slip.e_d  # the upper curve of Fig. 9
    else:
        assert result.regime == static.regime
        assert result.lockups_per_period == static.lockups_per_period
    if result.regime in ("stick-slip", "uncertain"):
        breakaways = sorted(s.tau_start % (2 * math.pi) for s in static.segments
                            if s.kind == "slip" and s.direction == -1 and s.tau_start > static.tau_section)
        assert min(abs(t - result.tau1) for t in breakaways) < 1e-8


def test_uncertain_band_limits_for_gamma_0_7():
    f_s2, f_s1 = mb.sliding_threshold(0.7), mb.stick_slip_threshold(0.7)
    f_up = mb.FRICTION_THRESHOLD / 0.7
    assert solve_steady_state(P(f_s2 * 0.999, 0.7)).regime == "sliding"
    for f in (f_s2 * 1.001, 0.5 * (f_s1 + f_s2), f_s1 * 1.001, f_up * 0.999):
        e = solve_steady_state(P(f, 0.7))
        assert e.regime == "uncertain"
        assert e.stick_slip.arrest == ("static" if f < f_s1 else "either")
    assert solve_steady_state(P(f_up * 1.001, 0.7)).regime == "stick-slip"
    e = solve_steady_state(P(0.7, 0.7))
    assert (e.friction_threshold, e.stick_slip_threshold) == pytest.approx((f_s2, f_s1))
    assert e.sliding_branch_threshold == pytest.approx(f_up)


@pytest.mark.parametrize(
    "point",
    [P(1.2, 1.0, 0.99, 0.9), P(1.0, 1.0, 0.9, 0.7), P(1.25, 1.0, 0.9, 0.7), P(1.05, 0.7, 0.6, 0.9),
     P(1.2, 0.7, 0.99, 0.9), P(1.5, 0.5, 0.95, 0.95), P(1.8, 1.0, 0.99, 0.95), P(1.0, 0.3, 0.8, 0.95)],
    ids=str,
)
def test_evaluate_stick_slip_from_f_s_1_up_to_full_stick(point):
    """r > 0: full stick is √((1 − r²)² + (2ζr)²), above 1 for a damped damper near r = 1; below it the damper
    slips even when f_s ≥ 1."""
    full = smd.full_stick_threshold(point.r, point.zeta)
    assert 1.0 <= point.f_s < full
    result = solve_steady_state(point)
    assert result.method == "closed form"
    assert result.full_stick_threshold == pytest.approx(full)
    static = periodic_orbit(point, arrest="static")
    assert static.regime == "stick-slip"
    # Both exact to ~1e-12 (e_d is small near full stick: abs 1e-12).
    assert result.e_d == pytest.approx(static.e_d, rel=1e-9, abs=1e-12)
    if result.regime == "uncertain":
        assert result.sliding.e_d == pytest.approx(periodic_orbit(point, arrest="dynamic", x0=result.sliding.x1,
                                                                  v0=math.cos(result.sliding.tau1) - 1e-9,
                                                                  tau0=result.sliding.tau1).e_d, rel=1e-9)
    else:
        assert result.regime == "stick-slip"
    breakaways = sorted(s.tau_start % (2 * math.pi) for s in static.segments
                        if s.kind == "slip" and s.direction == -1 and s.tau_start > static.tau_section)
    assert min(abs(t - result.tau1) for t in breakaways) < 1e-8


def test_evaluate_r_to_zero_is_continuous():
    for point in (P(0.3), P(0.7), P(0.7, 0.7), P(0.9, 0.5)):
        at_zero = solve_steady_state(point)
        for r in (1e-9, 1e-6):
            near = solve_steady_state(P(point.f_s, point.gamma, r, 0.4))
            assert near.regime == at_zero.regime
            assert near.e_d == pytest.approx(at_zero.e_d, abs=10 * r)
            assert near.tau1 == pytest.approx(at_zero.tau1, abs=1e-4)  # τ1 moves like r (2ζr cos τ1 term)


@pytest.mark.parametrize(
    "point",
    [P(0.3, 1.0, 1.2, 0.01), P(0.5, 0.7, 1.25, 0.01), P(0.1, 1.0, 1.5, 0.01), P(0.2, 1.0, 2.5, 0.05),
     P(0.7, 1.0, 1.3, 0.05), P(1.0, 1.0, 1.6, 0.1), P(0.3, 0.4, 1.4, 0.02), P(0.2, 1.0, 1.0, 0.0)],
    ids=str,
)
def test_evaluate_beyond_the_paper_r_at_least_1(point):
    result = solve_steady_state(point)
    static = periodic_orbit(point, arrest="static")
    assert result.e_d == pytest.approx(static.e_d, rel=1e-9, abs=1e-12)
    if result.regime != "uncertain":
        assert result.regime == static.regime
    assert result.friction_threshold is None
    assert result.full_stick_threshold == pytest.approx(math.hypot(1 - point.r**2, 2 * point.zeta * point.r))
    # Stick-slip: "closed form" when the transient from rest reaches the symmetric two-lock-up orbit (then it is
    # the shooting orbit above, to 1e-9), else shooting.
    assert result.method in (("closed form",) if result.regime in ("sliding", "stuck") else ("closed form", "shooting"))


def test_symmetric_orbit_from_rest_beyond_r_1_is_the_shooting_orbit():
    """r ≥ 1 stick-slip by a short transient from rest and the symmetric closed form (lockup.symmetric_orbit_from_rest)
    against the simulator's Newton shooting from rest under both arrest laws, on random points.

    e_d to 1e-9 relative (both are converged periodic orbits: the closed form's Newton stops at residual 1e-13 and
    shooting at 1e-12 in the state, so they agree to ~1e-12; 1e-9 leaves room for ill-conditioned points of
    tiny e_d), the switching instants to 1e-8, the multipliers to 1e-7 (differences of those instants)."""
    from frictiondamper_ros.physics.steady_state import lockup, regimes

    rng = np.random.default_rng(11)
    used = either = 0
    for _ in range(60):
        r, zeta = float(rng.uniform(1.0, 4.5)), float(rng.uniform(0.0, 0.9))
        gamma = 1.0 if rng.uniform() < 0.5 else float(rng.uniform(0.3, 1.0))
        full = math.hypot(1.0 - r * r, 2.0 * zeta * r)
        point = P(float(rng.uniform(0.05, 0.999)) * full, gamma, r, zeta)
        fast = lockup.symmetric_orbit_from_rest(point, regimes.regime_thresholds(point, False))
        if fast is None:
            continue
        used += 1
        for branch in ((fast,) if fast.regime != "uncertain" else (fast.stick_slip,)):
            static = periodic_orbit(point, arrest="static")
            assert static.regime == "stick-slip" and static.periods == 1 and static.lockups_per_period == 2
            assert branch.e_d == pytest.approx(static.e_d, rel=1e-9, abs=1e-13), point
            events = static.switching_instants()
            for t in branch.switching_instants:
                assert min(abs((t - e + math.pi) % TWO_PI - math.pi) for e in events) < 1e-8, point
            assert np.allclose(sorted(abs(branch.floquet_multipliers)), sorted(abs(static.floquet_multipliers)),
                               atol=1e-7), point
        if fast.arrest == "either":
            either += 1
            if gamma < 1.0:  # "either": the dynamic-arrest motion from rest settles on the same orbit
                dynamic = periodic_orbit(point, arrest="dynamic")
                assert dynamic.regime == "stick-slip"
                assert dynamic.e_d == pytest.approx(fast.e_d, rel=1e-9, abs=1e-13), point
    assert used >= 25 and either >= 20


@pytest.mark.parametrize("point", [P(1.6287, 0.911, 1.845, 0.037), P(4.7361, 0.962, 2.622, 0.045),
                                   P(1.5839, 0.863, 2.038, 0.088)])
def test_symmetric_orbit_from_rest_solves_once_when_the_transient_reaches_it_a_period_later(point, monkeypatch):
    """A transient that reaches, one period later, the orbit solved from its first period's seed is accepted on that
    orbit (one Newton solve, not a second from the later seed: ~60 µs of a ~450 µs steady state of the cold grid);
    the e_d is that of the shooting orbit (test above), and within 1e-13 of the solve from the later seed (two
    Newton roots of one orbit, each at residual < 1e-13)."""
    from frictiondamper_ros.physics.steady_state import lockup, regimes

    solves = []
    solve = lockup._symmetric_solution
    monkeypatch.setattr(lockup, "_symmetric_solution", lambda *args: solves.append(args) or solve(*args))
    result = lockup.symmetric_orbit_from_rest(point, regimes.regime_thresholds(point, False))
    assert result is not None and result.regime == "stick-slip" and len(solves) == 1
    assert result.e_d == pytest.approx(periodic_orbit(point, arrest="static").e_d, rel=1e-9)


def test_lockup_orbit_from_rest_is_the_shooting_orbit():
    """Symmetric stick-slip orbits with more lock-ups per period (r ≳ 4), by a transient from rest and Newton on the
    half-period lock-up map (lockup.lockup_orbit), against the simulator's Newton shooting from rest on random
    points (static arrest): the same orbit (lock-ups per period, period 2π), e_d to 1e-9 relative (both converged
    periodic orbits, 1e-13 and 1e-12 in the state; they agree to ~1e-12), the nonzero Floquet multiplier (M'² from
    the monodromy product over a half period) to 1e-8 against shooting's 2-D monodromy."""
    from frictiondamper_ros.physics.steady_state import lockup, regimes

    rng = np.random.default_rng(23)
    used = {}
    for _ in range(150):
        r, zeta = float(rng.uniform(4.0, 6.5)), float(rng.uniform(0.0, 0.1))
        gamma = 1.0 if rng.uniform() < 0.5 else float(rng.uniform(0.3, 1.0))
        full = math.hypot(1.0 - r * r, 2.0 * zeta * r)
        point = P(float(rng.uniform(0.05, 0.999)) * full, gamma, r, zeta)
        fast = lockup.symmetric_orbit_from_rest(point, regimes.UNKNOWN_THRESHOLDS, static_only=True, lockup_orbits=True)
        if not isinstance(fast, lockup.LockupOrbit):
            continue
        used[fast.lockups] = used.get(fast.lockups, 0) + 1
        static = periodic_orbit(point, arrest="static")
        assert static.regime == "stick-slip" and static.periods == 1, point
        assert static.lockups_per_period == 2 * fast.lockups, point
        assert fast.e_d == pytest.approx(static.e_d, rel=1e-9), point
        assert fast.multiplier == pytest.approx(abs(static.floquet_multipliers[0]), abs=1e-8), point
    assert used.get(2, 0) >= 10, used


@pytest.mark.parametrize(("gamma", "r", "zeta"), [(1.0, 5.5, 0.05), (1.0, 5.5, 0.01), (1.0, 6.0, 0.05),
                                                  (0.7, 6.0, 0.1)], ids=str)
def test_from_rest_optimum_continued_along_brent_is_the_from_rest_search(gamma, r, zeta):
    """Where the optimum lies among four-lock-up orbits, the Brent refinement continues the lock-up orbit from
    point to point (confirmed from rest at the optimum) instead of solving from rest at every point: the same
    maximum as the search from rest at every point, e_d_max to 1e-12 relative (both are converged orbits, ~1e-13)
    and f_opt to 1e-5 of full stick (both refine to 1e-6 of it; e_d is quadratic there, so the last Brent steps
    follow rounding-level differences of e_d)."""
    from frictiondamper_ros.physics.optimum import beyond_paper_range

    continued = beyond_paper_range.from_rest_optimum(gamma, r, zeta)
    from_rest = beyond_paper_range.from_rest_optimum(gamma, r, zeta, continued=False)
    assert continued.method == from_rest.method == "numerical (lock-up map, from the transient from rest)"
    assert continued.e_d_max == pytest.approx(from_rest.e_d_max, rel=1e-12)
    assert abs(continued.friction_opt - from_rest.friction_opt) <= 1e-5 * smd.full_stick_threshold(r, zeta)


def test_sliding_closed_form_beyond_r_1_agrees_with_simulator_where_valid():
    """The symmetric sliding solution is used for r ≥ 1 only where its checks pass: there it is the simulator's."""
    rng = np.random.default_rng(7)
    used = 0
    for _ in range(60):
        r, zeta, f = float(rng.uniform(1.0, 3.0)), float(rng.uniform(0.0, 0.95)), float(rng.uniform(0.02, 0.99))
        try:
            sol = smd.sliding_solution(f, r, zeta)
        except smd.ClosedFormError:
            continue
        if sol.arrest_force <= f:
            continue
        used += 1
        orbit = periodic_orbit(P(f, 1.0, r, zeta))
        assert orbit.regime == "sliding"
        assert orbit.e_d == pytest.approx(sol.e_d, rel=1e-9)
    assert used >= 15


def test_evaluate_rejects_bad_input():
    with pytest.raises(ValueError, match="point must be an OperatingPoint"):
        solve_steady_state((0.3, 1.0, 0.0, 0.0))
    for kwargs, message in (({"f_s": -1}, r"friction must be in \(0, inf\)"),
                            ({"f_s": 0.3, "zeta": 1.0}, r"damping_ratio must be in \[0, 1\)"),
                            ({"f_s": 0.3, "r": -0.1}, r"ratio must be in \[0, inf\)"),
                            ({"f_s": 0.3, "gamma": 1.2}, r"gamma must be in \(0, 1\]")):
        with pytest.raises(ValueError, match=message):
            OperatingPoint(**kwargs)


# --------------------------------------------------------------------------------------------------------------------
# optimal_friction()


def test_optimum_closed_forms():
    opt = optimal_friction()
    assert (opt.friction_opt, opt.e_d_max) == pytest.approx((math.sqrt(2) / math.pi, 4 / math.pi), rel=1e-14)
    assert (opt.regime, opt.method, opt.ambiguous) == ("sliding", "closed form (Eqs. 23, 24)", False)
    opt = optimal_friction(0.7)  # γ > 2/π: Eq. (23) with f_d, unique (Appendix A, Fig. 9a)
    assert opt.friction_opt == pytest.approx(math.sqrt(2) / math.pi / 0.7)
    assert not opt.ambiguous
    opt = optimal_friction(1.0, 0.5, 0.1)
    assert opt.method == "closed form (Eq. 35)"
    assert opt.friction_opt == pytest.approx(smd.sliding_optimum(0.5, 0.1).f_d)
    assert optimal_friction(1.0, 0.6, 0.0).e_d_max == pytest.approx(smd.undamped_max_energy(0.6), rel=1e-12)  # Eq. (37)


@pytest.mark.parametrize(("gamma", "r", "zeta"), [(0.5, 0.0, 0.0), (0.6, 0.0, 0.0), (0.5, 0.5, 0.1)])
def test_optimum_ambiguous_below_2_over_pi_reports_both_branches(gamma, r, zeta):
    opt = optimal_friction(gamma, r, zeta)
    assert opt.ambiguous
    assert opt.design_branch == "stick-slip"
    assert (opt.friction_opt, opt.e_d_max) == (opt.stick_slip_branch.friction_opt, opt.stick_slip_branch.e_d_max)
    slide, stick = opt.sliding_branch, opt.stick_slip_branch
    assert slide.e_d_max > stick.e_d_max
    if r == 0.0:
        assert slide.e_d_max == pytest.approx(4 / math.pi)  # Eq. (24) with f_d
        assert stick.friction_opt == pytest.approx(mb.sliding_threshold(gamma))  # f_s2, Eq. (A.8)
        assert stick.e_d_max == pytest.approx(mb.energy_at_sliding_threshold(gamma))  # Eq. (A.9)
        assert stick.method == "closed form (Eq. A.9)"
    # Both against the simulator: the sliding optimum under dynamic arrest, the design value under either law.
    segment_state = smd.sliding_solution(gamma * slide.friction_opt, r, zeta)
    dynamic = periodic_orbit(P(slide.friction_opt, gamma, r, zeta), arrest="dynamic", x0=segment_state.x1,
                             v0=math.cos(segment_state.tau1) - 1e-9, tau0=segment_state.tau1)
    assert dynamic.e_d == pytest.approx(slide.e_d_max, rel=1e-9)
    for arrest in ("static", "dynamic"):
        assert periodic_orbit(P(stick.friction_opt, gamma, r, zeta), arrest=arrest).e_d == pytest.approx(
            stick.e_d_max, rel=1e-7)
    # The conservative value is the maximum of the static-arrest curve: a scan of the simulator does not beat it.
    scan = [periodic_orbit(P(f, gamma, r, zeta)).e_d for f in np.linspace(0.05, 0.999, 40)]
    assert max(scan) <= stick.e_d_max * (1 + 1e-9)


def test_optimum_beyond_r_1_by_shooting_against_a_simulator_scan():
    opt = optimal_friction(1.0, 1.5, 0.1)
    assert opt.method == "numerical (closed forms, confirmed by the transient from rest)"
    grid = np.linspace(0.02, smd.full_stick_threshold(1.5, 0.1) * 0.999, 60)
    scan = [periodic_orbit(P(float(f), 1.0, 1.5, 0.1)).e_d for f in grid]
    assert max(scan) <= opt.e_d_max * (1 + 1e-9)
    assert opt.e_d_max - max(scan) < 0.02 * opt.e_d_max  # the scan's resolution
    assert periodic_orbit(P(opt.friction_opt, 1.0, 1.5, 0.1)).e_d == pytest.approx(opt.e_d_max, rel=1e-9)


# The domain γ ∈ [0.3, 1], r ∈ [0, 1), ζ ∈ [0, 0.95], with its corners: γ = 0.3 with little damping, where
# f_s2 exceeds full stick (sliding up to full stick); ζ ≥ 0.7 near r = 1, where full stick exceeds 1 and the optimum
# is in stick-slip (Figs. 7, 8); γ < 1 there, where it can sit at the edge of full stick.
OPTIMUM_GRID = [(gamma, r, zeta) for gamma in (0.3, 0.5, 0.7, 1.0) for zeta in (0.0, 0.5, 0.7, 0.9, 0.95)
                for r in (0.0, 0.6, 0.9, 0.99)]


def assert_optimum_attained_and_unbeaten(gamma: float, r: float, zeta: float, points: int):
    """optimum() is attained by the simulator's steady state from rest (both exact to ~1e-12; 1e-9 is a real error)
    and not beaten by a brute-force simulator scan of ``points`` frictions over (0, full stick); the last point is
    1e-9 below full stick, like an optimum at the edge, and 1e-9 relative covers two computations of one orbit."""
    opt = optimal_friction(gamma, r, zeta)
    full = smd.full_stick_threshold(r, zeta)
    assert 0.0 < opt.friction_opt < full
    assert periodic_orbit(P(opt.friction_opt, gamma, r, zeta)).e_d == pytest.approx(opt.e_d_max, rel=1e-9)
    frictions = np.linspace(0.0, full, points + 1)[1:] * (1.0 - 1e-9)
    assert max(periodic_orbit(P(float(f), gamma, r, zeta)).e_d for f in frictions) <= opt.e_d_max * (1 + 1e-9)
    return opt, full


@pytest.mark.parametrize(("gamma", "r", "zeta"), OPTIMUM_GRID)
def test_optimum_over_the_paper_domain_is_attained_and_beats_a_simulator_scan(gamma, r, zeta):
    opt, full = assert_optimum_attained_and_unbeaten(gamma, r, zeta, points=25)
    # Nor by a fine scan of solve_steady_state() (the closed forms are checked against the simulator elsewhere).
    frictions = np.linspace(0.0, full, 201)[1:] * (1.0 - 1e-9)
    scan = [solve_steady_state(P(float(f), gamma, r, zeta), stick_slip_threshold=False).e_d for f in frictions]
    assert max(scan) <= opt.e_d_max * (1 + 1e-9)


@pytest.mark.parametrize("zeta", [0.7, 0.9])
def test_optimum_never_raises_near_r_1_with_high_damping(zeta):
    """The optimum in stick-slip starts at f_s2, where the sliding closed form is exactly on its existence limit."""
    for r in np.linspace(0.9, 0.999, 23):
        for gamma in (1.0, 0.7):
            opt = optimal_friction(gamma, float(r), zeta)
            assert periodic_orbit(P(opt.friction_opt, gamma, float(r), zeta)).e_d == pytest.approx(opt.e_d_max,
                                                                                                    rel=1e-9)


@pytest.mark.parametrize(
    ("gamma", "r", "zeta"),
    [(0.7, 1.14, 0.01),  # config/squeal_monitor.yaml's ring at 700 Hz: sliding, Eq. (35)
     (0.7, 1.5, 0.01), (0.6, 1.5, 0.01),  # γ < 1, little damping: e_d rises up to full stick
     (0.7, 1.8, 0.01),  # asymmetric orbits with one lock-up per period below the optimum (shooting there)
     (1.0, 1.05, 0.9), (0.3, 1.5, 0.5), (1.0, 2.0, 0.1), (0.6, 2.0, 0.5), (1.0, 3.0, 0.1), (1.0, 3.8, 0.3),
     (0.446, 1.132, 0.037),  # the sliding optimum (Eq. 35) with f_d = γ f_s lies beyond full stick
     (1.0, 5.5, 0.01)],  # beyond the fast search's range (coexisting orbits): shootings only
    ids=str,
)
def test_optimum_beyond_r_1_is_attained_and_beats_a_simulator_scan(gamma, r, zeta):
    assert_optimum_attained_and_unbeaten(gamma, r, zeta, points=40)


def test_optimum_rejects_bad_input():
    for args, message in (((0.0,), "gamma must be in"), ((1.0, -1.0), "ratio must be in"),
                          ((1.0, 0.5, 1.0), "damping_ratio must be in"), ((math.nan,), "gamma must be")):
        with pytest.raises(ValueError, match=message):
            optimal_friction(*args)


def test_regime_boundaries_closed_form_and_numerical():
    b = regime_boundaries(1.0, 0.5, 0.1)
    assert (b.sliding_onset, b.method) == (smd.friction_threshold(0.5, 0.1), "closed form")
    for gamma, r, zeta in ((1.0, 1.5, 0.1), (0.7, 1.3, 0.05)):
        b = regime_boundaries(gamma, r, zeta)
        assert b.method == "numerical (bisection on the simulator)"
        assert periodic_orbit(P(b.sliding_onset * (1 - 1e-6), gamma, r, zeta)).regime == "sliding"
        assert periodic_orbit(P(b.sliding_onset * (1 + 1e-6), gamma, r, zeta)).regime != "sliding"
        assert b.full_stick == pytest.approx(math.hypot(1 - r * r, 2 * zeta * r))


@pytest.mark.parametrize(("gamma", "r", "zeta"), [(1.0, 1.5, 0.1), (0.7, 2.0, 0.01), (1.0, 4.5, 0.05),
                                                  (1.0, 5.5, 0.05), (1.0, 6.0, 0.2), (0.7, 5.5, 0.05)], ids=str)
def test_optimum_beyond_r_1_against_the_scan_by_shootings(gamma, r, zeta):
    """The r ≥ 1 search (continuation confirmed from rest, or the from-rest scan beyond r = 4) against the former
    search by shootings alone (beyond_paper_range.shooting_optimum: 39 shootings and a Brent refinement to 1e-8 of
    full stick).

    It never finds less: e_d_max ≥ the shooting search's to 1e-9 (both exact periodic orbits to ~1e-12). Where both
    find the same maximum, f_opt agrees to 1e-5 of full stick: the new refinement stops at 1e-6 of full stick, and
    e_d is quadratic there, so f_s within a few xatol gives e_d equal to ~1e-11. Where it finds more (the shooting
    search continued a warm-started orbit along its scan, and misses the from-rest maximum at the edge of full
    stick for (0.7, 5.5, 0.05)), the value is the steady state from rest at f_opt."""
    from frictiondamper_ros.physics.optimum import beyond_paper_range, search_optimal_friction

    new = search_optimal_friction(gamma, r, zeta)
    old = beyond_paper_range.shooting_optimum(gamma, r, zeta)
    full = smd.full_stick_threshold(r, zeta)
    assert new.e_d_max >= old.e_d_max * (1.0 - 1e-9)
    if new.e_d_max <= old.e_d_max * (1.0 + 1e-9):
        assert abs(new.friction_opt - old.friction_opt) <= 1e-5 * full
    assert periodic_orbit(P(new.friction_opt, gamma, r, zeta)).e_d == pytest.approx(new.e_d_max, rel=1e-9)


@pytest.mark.parametrize("point", [P(0.3, 1.0, 0.5, 0.1), P(0.7, 1.0, 0.5, 0.1), P(0.7, 0.7, 0.3, 0.1),
                                   P(2.0, 1.0, 0.5), P(0.9, 0.7, 1.2, 0.5), P(0.3, 1.0, 1.2, 0.01)], ids=str)
def test_evaluation_results_have_every_field(point):
    """Every field of a result is set: rebuilding one through the dataclass __init__ (dataclasses.replace reads every
    field) gives the same values, and an unknown or missing field is refused."""
    import dataclasses

    from frictiondamper_ros.physics import Evaluation

    result = solve_steady_state(point)
    rebuilt = dataclasses.replace(result)
    for field in dataclasses.fields(result):
        assert getattr(rebuilt, field.name) is getattr(result, field.name)
    fields = {f.name: getattr(result, f.name) for f in dataclasses.fields(result)}
    with pytest.raises(TypeError):
        Evaluation(**fields, e_dd=1.0)
    del fields["e_d"]
    with pytest.raises(TypeError):
        Evaluation(**fields)
