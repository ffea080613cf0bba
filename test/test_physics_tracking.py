"""The r ≥ 1 optimum continued from a nearby r (issue 24 item 1) agrees with the global search it replaces.

Tolerances: both results are maxima of the same objective (the static-arrest e_d from rest) refined by bounded
Brent with xatol = 1e-6 of full stick, or the same edge point 1e-9 under full stick. e_d is quadratic at an interior
maximum, so an f_s error of 1e-6 × full stick leaves ~1e-12 relative in e_d: 1e-9 relative is asserted for e_d_max.
f_opt itself is only known to xatol, and full stick / f_opt ≤ 3 at these points: 1e-5 relative.
"""

from __future__ import annotations

import math

import pytest

from frictiondamper_ros.physics.dimensional import Damper, Excitation, predict, predict_with_uncertainty
from frictiondamper_ros.physics.dimensional import damper as dimensional
from frictiondamper_ros.physics.optimum import maximum_dissipation
from frictiondamper_ros.physics.optimum.beyond_paper_range import TRACKING_MAX_STEP, tracked_optimum
from frictiondamper_ros.physics.parameters import OperatingPoint
from frictiondamper_ros.physics.steady_state import continued_energy, solve_steady_state

E_TOL = 1e-9
F_TOL = 1e-5

#: (γ, r, ζ): the former worst points of bench_model.py --worst (the sweep's, 467 Hz against the default 800 Hz
#: ring, an edge optimum; the cold grid's, r = 2.44 ζ = 0.006, whose search shoots long transients), an interior
#: stick-slip optimum (γ = 1) and a continuous-sliding optimum in closed form (Eq. 35).
POINTS = [
    (0.7, 800.0 / 467.0, 0.01),
    (0.585, 2.4362, 0.006),
    (1.0, 2.0, 0.05),
    (0.7, 1.2, 0.01),
]


def _agrees(tracked, reference) -> None:
    assert tracked.regime == reference.regime
    assert tracked.method == reference.method
    assert math.isclose(tracked.e_d_max, reference.e_d_max, rel_tol=E_TOL)
    assert math.isclose(tracked.friction_opt, reference.friction_opt, rel_tol=F_TOL)


@pytest.mark.parametrize(("gamma", "r", "zeta"), POINTS)
@pytest.mark.parametrize("step", [-1e-4, 5e-3])
def test_tracked_optimum_agrees_with_the_search(gamma, r, zeta, step):
    previous = maximum_dissipation.search_optimal_friction(gamma, r, zeta)
    moved = r * (1.0 + step)
    tracked = tracked_optimum(previous, moved)
    if previous.method == "closed form (Eq. 35)" and abs(step) > 2e-4:
        assert tracked is None  # sliding optima are continued over a frequency secant's step only
        return
    assert tracked is not None
    _agrees(tracked, maximum_dissipation.search_optimal_friction(gamma, moved, zeta))


@pytest.mark.parametrize(("gamma", "zeta", "r_start", "step"), [
    (0.7, 0.01, 1.45, 5e-3),  # the default ring's edge optimum
    (1.0, 0.05, 2.0, 5e-3),  # an interior stick-slip optimum
    (0.9, 0.0, 1.3585, 1e-3),  # across r ≈ 1.359, where a stick-slip maximum overtakes the sliding one
])
def test_tracking_along_a_sweep(gamma, zeta, r_start, step):
    """A chain of continuations, each from the last result (or, where tracking gives up, from the search), as
    the monitor runs them along a slow sweep: every optimum is the search's."""
    previous, r = maximum_dissipation.search_optimal_friction(gamma, r_start, zeta), r_start
    for _ in range(12):
        r *= 1.0 + step
        reference = maximum_dissipation.search_optimal_friction(gamma, r, zeta)
        tracked = tracked_optimum(previous, r)
        if tracked is not None:
            _agrees(tracked, reference)
        previous = tracked or reference


def test_tracking_gives_up_where_it_cannot_continue():
    previous = maximum_dissipation.search_optimal_friction(1.0, 2.0, 0.05)
    assert tracked_optimum(previous, 2.0 * (1.0 + 2.0 * TRACKING_MAX_STEP)) is None  # too far
    far = maximum_dissipation.search_optimal_friction(1.0, 4.5, 0.05)  # beyond FAST_MAX_RATIO: other orbits coexist
    assert tracked_optimum(far, 4.5 * (1.0 + 1e-4)) is None


def test_warm_window_predicts_what_the_search_does(monkeypatch):
    """The monitor passes the previous window's prediction: the next window's optimum and its σ match the slow path
    (every optimum, the frequency secant's too, searched afresh). The σ are forward differences over 0.05 Hz of
    optima found to xatol, so they agree to 1e-3 relative, not better."""
    ring, force, amplitude = Damper(2.0, 800.0, 0.01, 0.5, 0.35), 1500.0, 3e-7
    previous, _ = predict_with_uncertainty(ring, Excitation(467.0, amplitude), force, 0.05, 6e-10)
    warm, warm_sigma = predict_with_uncertainty(ring, Excitation(467.5, amplitude), force, 0.05, 6e-10,
                                                previous=previous)
    monkeypatch.setattr(dimensional, "tracked_optimum", lambda *args, **kwargs: None)
    maximum_dissipation._optimum_cached.cache_clear()
    dimensional._optimum.cache_clear()
    slow, slow_sigma = predict_with_uncertainty(ring, Excitation(467.5, amplitude), force, 0.05, 6e-10)
    assert math.isclose(warm.max_power, slow.max_power, rel_tol=E_TOL)
    assert math.isclose(warm.optimal_normal_force, slow.optimal_normal_force, rel_tol=F_TOL)
    assert math.isclose(warm_sigma.max_power, slow_sigma.max_power, rel_tol=1e-3)
    assert math.isclose(warm_sigma.optimal_normal_force, slow_sigma.optimal_normal_force, rel_tol=1e-3)


def test_f_s2_optimum_slope_is_the_derivative_of_the_search():
    """r < 1 with the optimum at f_s2 (γ < 1, the stick-slip e_d falling from the end of sliding): its frequency
    slope from the closed forms (no second search) against central differences (step 1e-6 f) of the searched
    optimum, the slow path. Both are derivatives of the same closed forms: 2e-6 relative, as for Eq. (35)."""
    ring = Damper(2.0, 100.0, 0.088, 0.5, 0.5 * 0.6357)
    frequency, amplitude, force, sigma_f = 3900.0, 1e-6, 100.0, 0.05
    prediction, uncertainty = predict_with_uncertainty(ring, Excitation(frequency, amplitude), force, sigma_f, 0.0)
    assert prediction.optimum.method == "closed form (f_s2, Eq. A.8 generalized)"
    step = 1e-6 * frequency
    up, down = (predict(ring, Excitation(frequency + s, amplitude), force) for s in (step, -step))
    for name in ("optimal_normal_force", "max_power"):
        slope = (getattr(up, name) - getattr(down, name)) / (2.0 * step)
        assert math.isclose(getattr(uncertainty, name), abs(slope) * sigma_f, rel_tol=2e-6)


#: r ≥ 1 stick-slip operating points (f_s, γ, r, ζ): the sweep benchmark's worst window (400 Hz against the
#: default ring, "uncertain": a symmetric stick-slip orbit from rest and a shot dynamic branch), and stick-slip
#: points with γ = 1 and at r ≈ 3.
STICK_SLIP_POINTS = [
    (0.625, 0.7, 2.0, 0.01),
    (0.8, 1.0, 1.5, 0.05),
    (2.5, 0.9, 3.0, 0.02),
]


@pytest.mark.parametrize(("f_s", "gamma", "r", "zeta"), STICK_SLIP_POINTS)
@pytest.mark.parametrize("step", [1e-4, -2e-3])
def test_continued_energy_is_the_steady_state_from_rest(f_s, gamma, r, zeta, step):
    """The secant's energy continued from the base orbit against solve_steady_state() from rest at the shifted
    point: the same symmetric orbit, both Newton solutions converged to ~1e-13, so 1e-10 relative."""
    base = solve_steady_state(OperatingPoint(f_s, gamma, r, zeta), stick_slip_threshold=False)
    assert (base.stick_slip or base).method == "closed form"
    shifted = OperatingPoint(f_s * (1.0 + step), gamma, r * (1.0 - step), zeta)
    reference = solve_steady_state(shifted, stick_slip_threshold=False)
    assert math.isclose(continued_energy(base, shifted), reference.e_d, rel_tol=1e-10)


@pytest.mark.parametrize(("gamma", "r", "zeta"),
                         [(0.6357, 0.0256, 0.088), (0.526, 0.4292, 0.105), (0.458, 0.5586, 0.21)])
def test_f_s2_scan_gives_the_bounded_search_result(gamma, r, zeta, monkeypatch):
    """The scan that decides the f_s2 edge optimum before any Brent search returns what the search returned: the
    same closed forms, bit for bit (the search then takes its own path, with its own Newton seeds)."""
    from frictiondamper_ros.physics.optimum import paper_range

    fast = paper_range.paper_range_optimum(gamma, r, zeta)
    monkeypatch.setattr(paper_range, "_falls_from_f_s2", lambda *args: False)
    slow = paper_range.paper_range_optimum(gamma, r, zeta)
    assert (fast.friction_opt, fast.e_d_max, fast.method) == (slow.friction_opt, slow.e_d_max, slow.method)


def test_f_s2_slope_gives_up_at_the_end_of_the_paper_range():
    """Where the central difference would step past r = 1 (closed forms undefined), no slope: the caller falls back
    to the forward difference of the searched optimum."""
    r = 1.0 - 1e-7
    assert dimensional._f_s2_optimum_slope(0.6, r, 0.05) is None
    assert dimensional._f_s2_optimum_slope(0.6, 0.5, 0.05) is not None


# -- a cold window seeded with the damper's precomputed optima (damper_optimum_seeds) ----------------------------


def test_optimum_seeds_cover_the_band_within_a_tracking_step():
    from frictiondamper_ros.physics.optimum.seeds import optimum_seeds

    seeds = optimum_seeds(0.7, 0.01, 0.08, 2.0)  # an 800 Hz ring under a 400-10000 Hz band: r ≥ 1 up to 2
    assert seeds.nodes[0].r == 1.0 and seeds.nodes[-1].r >= 2.0
    for k in range(201):
        r = 1.0 + k / 200.0
        node = seeds.nearest(r)
        assert node is not None and abs(r - node.r) <= 0.5 * TRACKING_MAX_STEP * node.r * (1.0 + 1e-12)
    assert seeds.nearest(0.9) is None and seeds.nearest(2.2) is None
    assert not optimum_seeds(0.7, 0.01, 0.05, 0.9).nodes  # r < 1 only: closed forms, nothing to precompute


@pytest.mark.parametrize("damper", [Damper(2.0, 800.0, 0.01, 0.5, 0.35), Damper(1.0, 1500.0, 0.05, 0.4, 0.4)])
def test_a_seeded_cold_window_gives_the_searched_optimum_without_a_search(damper, monkeypatch):
    band = (400.0, 10000.0)
    seeds = dimensional.damper_optimum_seeds(damper, band)
    force, amplitude = 800.0, 3e-7
    frequencies = [damper.natural_frequency / r for r in (1.003, 1.21, 1.377, 1.61, 1.87, 1.995)]
    cold = [predict_with_uncertainty(damper, Excitation(f, amplitude), force, 0.05, 6e-10) for f in frequencies]
    searched = []

    def search(gamma, r, zeta):  # the seeded path searches only where tracking declines
        searched.append(r)
        return maximum_dissipation.search_optimal_friction(gamma, r, zeta)

    monkeypatch.setattr(dimensional, "_optimum", search)
    for f, (reference, sigma) in zip(frequencies, cold, strict=True):
        searched.clear()
        seeded, seeded_sigma = predict_with_uncertainty(damper, Excitation(f, amplitude), force, 0.05, 6e-10,
                                                        seeds=seeds)
        _agrees(seeded.optimum, reference.optimum)
        assert seeded.energy_per_cycle == reference.energy_per_cycle  # the operating point is not touched
        # the optimum's σ are forward differences from the optimum: same to the optimum's own tolerance over the
        # step (σ_f / f ~ 1e-4 moves f_opt by ~1e-4 f_opt, known to 1e-5 relative of itself)
        assert math.isclose(seeded_sigma.max_power, sigma.max_power, rel_tol=1e-3, abs_tol=1e-9 * seeded.max_power)
        # continuous-sliding optima (Eq. 35) are searched (their rival, a stick-slip maximum, is not tracked); every
        # stick-slip one is continued from its node
        assert bool(searched) == (reference.optimum.method == "closed form (Eq. 35)")


#: (f_s, γ, r, ζ) where the static-arrest steady state from rest is a one-period orbit found by shooting ("uncertain":
#: the dynamic-arrest branch is shot too), the slowest windows of bench_model.py --worst's seeded cold grid.
SHOOTING_POINTS = [(1.062, 0.949, 2.024, 0.0), (0.8928, 0.516, 2.471, 0.0714), (1.238, 0.742, 3.840, 0.0076)]


@pytest.mark.parametrize(("f_s", "gamma", "r", "zeta"), SHOOTING_POINTS)
def test_a_shooting_orbit_is_continued_from_its_section(f_s, gamma, r, zeta, monkeypatch):
    from frictiondamper_ros.physics.steady_state import solver

    base = solve_steady_state(OperatingPoint(f_s, gamma, r, zeta), stick_slip_threshold=False)
    assert base.stick_slip.method == "shooting" and base.stick_slip.section is not None
    moved = [OperatingPoint(f_s * (1.0 + d), gamma, r * (1.0 - 0.5 * d), zeta) for d in (1e-4, -2e-3)]
    from_rest = [solve_steady_state(p, stick_slip_threshold=False).e_d for p in moved]

    def no_solve(*args, **kwargs):
        raise AssertionError("solved from rest instead of continued")

    monkeypatch.setattr(solver, "solve_steady_state", no_solve)
    for point, reference in zip(moved, from_rest, strict=True):
        # Newton shooting converges to 1e-12 (relative state): e_d to ~1e-12 relative, 1e-10 asserted
        assert math.isclose(continued_energy(base, point), reference, rel_tol=1e-10)


def test_the_local_maximum_by_the_energy_gradient_is_brents(monkeypatch):
    from frictiondamper_ros.physics.optimum import beyond_paper_range

    previous = maximum_dissipation.search_optimal_friction(1.0, 2.0, 0.05)  # an interior stick-slip optimum
    by_gradient = tracked_optimum(previous, 2.0 * (1.0 + 5e-3))
    monkeypatch.setattr(beyond_paper_range, "_stationary_point", lambda *args: None)  # the former local Brent
    by_brent = tracked_optimum(previous, 2.0 * (1.0 + 5e-3))
    _agrees(by_gradient, by_brent)


@pytest.mark.parametrize(("gamma", "r", "zeta"), [(0.783, 1.02, 0.0185), (0.8, 1.05, 0.02)])
@pytest.mark.parametrize("step", [-1e-4, 1.5e-4])
def test_a_sliding_optimum_carries_the_orbit_under_full_stick_it_is_compared_with(gamma, r, zeta, step):
    # A continuous-sliding optimum (Eq. 35, γ < 1) is tracked only after the stick-slip orbit just under full stick,
    # its rival, is solved for: from the edge orbit the node carries (with_edge_seed) instead of from scratch. That
    # orbit is the simulator's (Newton shooting from rest: e_d to 1e-9, both converged to ~1e-13), and the tracked
    # optimum is the same as without it (the seed changes only where Newton starts: 1e-9 on the carried orbit).
    from frictiondamper_ros.physics import closed_forms as smd
    from frictiondamper_ros.physics.optimum.beyond_paper_range import BELOW_FULL_STICK, with_edge_seed
    from frictiondamper_ros.physics.simulation import periodic_orbit

    node = maximum_dissipation.search_optimal_friction(gamma, r, zeta)
    assert node.method == "closed form (Eq. 35)" and node.orbit_seed is None
    seeded = with_edge_seed(node)
    top = smd.full_stick_threshold(r, zeta) * (1.0 - BELOW_FULL_STICK)
    edge = smd.stick_slip_solution(top, gamma, r, zeta, seed=seeded.orbit_seed)
    exact = periodic_orbit(OperatingPoint(top, gamma, r, zeta), arrest="static")
    assert math.isclose(edge.e_d, exact.e_d, rel_tol=1e-9)
    with_seed, without = tracked_optimum(seeded, r * (1.0 + step)), tracked_optimum(node, r * (1.0 + step))
    assert with_seed is not None and without is not None
    assert (with_seed.friction_opt, with_seed.e_d_max, with_seed.method) == (
        without.friction_opt, without.e_d_max, without.method)
    assert with_seed.orbit_seed == pytest.approx(without.orbit_seed, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize(("gamma", "r", "zeta"), [(1.0, 2.0, 0.05), (0.9, 1.5, 0.03), (0.8, 3.2, 0.07)])
@pytest.mark.parametrize("step", [1e-4, -1e-4, 2e-4])
def test_stepped_optimum_is_the_converged_tracking_to_its_bound(gamma, r, zeta, step):
    """A frequency secant's optimum as one Newton step (stepped_optimum) against the converged secant iterations of
    tracked_optimum from the same interior stick-slip maximum: what the optimum's σ use is the forward difference
    over the step, asserted to 1e-4 of that difference for f_opt (measured ≤ 4e-5, quadratic in the step) and to
    1e-8 of it for e_d_max (measured ≤ 4e-9; e_d is flat at the maximum)."""
    from frictiondamper_ros.physics.optimum.beyond_paper_range import stepped_optimum, with_curvature

    previous = with_curvature(maximum_dissipation.search_optimal_friction(gamma, r, zeta))
    moved = r * (1.0 + step)
    converged, stepped = tracked_optimum(previous, moved, confirm=False), stepped_optimum(previous, moved)
    assert converged is not None and stepped is not None
    assert (stepped.regime, stepped.method) == (converged.regime, converged.method)
    assert abs(stepped.friction_opt - converged.friction_opt) <= 1e-4 * abs(converged.friction_opt
                                                                           - previous.friction_opt)
    assert abs(stepped.e_d_max - converged.e_d_max) <= 1e-8 * abs(converged.e_d_max - previous.e_d_max)


def test_stepped_optimum_declines_beyond_a_secant_step():
    from frictiondamper_ros.physics.optimum.beyond_paper_range import STEPPED_MAX_STEP, stepped_optimum, with_curvature

    previous = with_curvature(maximum_dissipation.search_optimal_friction(1.0, 2.0, 0.05))
    assert stepped_optimum(previous, 2.0 * (1.0 + 2.0 * STEPPED_MAX_STEP)) is None
    assert stepped_optimum(previous, 2.0 * (1.0 + 0.5 * STEPPED_MAX_STEP)) is not None


@pytest.mark.parametrize("step", [1e-4, -1e-4])
def test_stepped_optimum_at_the_edge_is_the_tracked_one(step):
    """An edge optimum under full stick (the default ring at 467 Hz, γ = 0.7): the frequency secant's step solves
    the orbit at the new edge once, from the same seed as tracked_optimum, so the same point and e_d bit for bit."""
    from frictiondamper_ros.physics.optimum.beyond_paper_range import stepped_optimum

    previous = maximum_dissipation.search_optimal_friction(0.7, 800.0 / 467.0, 0.01)
    moved = previous.r * (1.0 + step)
    converged, stepped = tracked_optimum(previous, moved, confirm=False), stepped_optimum(previous, moved)
    assert converged is not None and stepped is not None
    assert (stepped.friction_opt, stepped.e_d_max, stepped.method) == (converged.friction_opt, converged.e_d_max,
                                                                       converged.method)


@pytest.mark.parametrize(("gamma", "r", "zeta"), [(1.0, 2.0, 0.05), (0.9, 1.5, 0.03)])
def test_precomputed_friction_slope_is_the_derivative_of_the_search(gamma, r, zeta):
    """with_curvature's d f_opt/dr (the tracking's first point from a node) against central differences of the
    searched optimum over ±1e-3 r: the searched f_opt is known to 1e-6 of full stick (xatol), so 1e-2 relative."""
    from frictiondamper_ros.physics.optimum.beyond_paper_range import with_curvature

    node = with_curvature(maximum_dissipation.search_optimal_friction(gamma, r, zeta))
    assert node.friction_slope is not None and node.energy_curvature < 0.0
    step = 1e-3 * r
    up, down = (maximum_dissipation.search_optimal_friction(gamma, r + s, zeta) for s in (step, -step))
    assert math.isclose(node.friction_slope, (up.friction_opt - down.friction_opt) / (2.0 * step), rel_tol=1e-2)
