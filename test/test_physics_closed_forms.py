"""The paper's closed forms (closed_forms: moving_base, sliding, stick_slip; dimensional.two_mass) against the exact
simulator.

Every closed form is compared with P1's event-driven simulator (``periodic_orbit``, Newton shooting to 1e-12 from a
damper at rest), never with itself; the two-mass substitution with a direct solve_ivp integration of both masses.
Tolerance 1e-7 relative on e_d (the issue's acceptance level): the simulator is exact to ~1e-12 and the closed forms
to ~1e-13, so anything above 1e-9 would already be a real discrepancy.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from frictiondamper_ros.physics import closed_forms as smd
from frictiondamper_ros.physics import optimal_friction
from frictiondamper_ros.physics.closed_forms import moving_base as mb
from frictiondamper_ros.physics.dimensional.two_mass import predict_two_mass, reduced_mass
from frictiondamper_ros.physics.parameters import OperatingPoint
from frictiondamper_ros.physics.simulation import simulate_motion
from frictiondamper_ros.physics.simulation.periodic_orbits import periodic_orbit

REL = 1e-7  # acceptance level of the issue; observed agreement is ~1e-11


def closed_form_energy(f_s: float, gamma: float, r: float, zeta: float) -> tuple[str, float]:
    """(regime, e_d) from the closed forms alone, for a damper starting at rest under static arrest."""
    if f_s >= smd.full_stick_threshold(r, zeta):
        return "stuck", 0.0
    if r == 0.0:
        if f_s < mb.sliding_threshold(gamma):
            return "sliding", mb.sliding_energy(gamma * f_s)
        return "stick-slip", mb.stick_slip_energy(f_s, gamma)
    if f_s < smd.sliding_threshold(gamma, r, zeta):
        return "sliding", smd.sliding_solution(gamma * f_s, r, zeta).e_d
    return "stick-slip", smd.stick_slip_solution(f_s, gamma, r, zeta).e_d


def simulated(f_s: float, gamma: float = 1.0, r: float = 0.0, zeta: float = 0.0, arrest: str = "static"):
    return periodic_orbit(OperatingPoint(f_s, gamma, r, zeta), arrest=arrest)


def assert_energy(expected: float, actual: float, rel: float = REL) -> None:
    assert actual == pytest.approx(expected, rel=rel, abs=1e-12)


def _grid() -> list[tuple[float, float, float, float]]:
    """~120 operating points covering r ∈ [0, 0.98], ζ ∈ [0, 0.95], f ∈ (0, 1), γ ∈ [0.3, 1], every regime.

    Half of the friction values are placed inside each point's stick-slip range [f_s2, full stick), where the
    closed form is a Newton solve and hardest to get right; the rest anywhere in (0, 1).
    """
    rng = np.random.default_rng(20040539)
    points = []
    corners = [(0.0, 0.0), (0.0, 0.95), (0.98, 0.0), (0.98, 0.95), (0.5, 0.5), (1e-6, 0.3)]
    for k in range(120):
        if k < 4 * len(corners):
            r, zeta = corners[k % len(corners)]
        else:
            r, zeta = float(rng.uniform(0.0, 0.98)), float(rng.uniform(0.0, 0.95))
        gamma = 1.0 if k % 3 == 0 else float(rng.uniform(0.3, 1.0))
        low = mb.sliding_threshold(gamma) if r == 0.0 else smd.sliding_threshold(gamma, r, zeta)
        high = min(smd.full_stick_threshold(r, zeta), 1.0)
        if k % 2 == 0 and low < high:
            f_s = float(low + (high - low) * rng.uniform(0.02, 0.98))
        else:
            f_s = float(rng.uniform(0.01, 0.99))
        points.append((f_s, gamma, r, zeta))
    return points


GRID = _grid()


def test_grid_covers_every_regime():
    regimes = {closed_form_energy(*p)[0] for p in GRID}
    assert regimes == {"stuck", "sliding", "stick-slip"}


@pytest.mark.parametrize(("f_s", "gamma", "r", "zeta"), GRID)
def test_closed_forms_match_simulator_on_grid(f_s, gamma, r, zeta):
    regime, e_d = closed_form_energy(f_s, gamma, r, zeta)
    orbit = simulated(f_s, gamma, r, zeta)
    assert orbit.regime == regime
    assert_energy(e_d, orbit.e_d)


@settings(max_examples=30, deadline=None, derandomize=True)
@given(
    r=st.floats(0.0, 0.98),
    zeta=st.floats(0.0, 0.95),
    gamma=st.floats(0.3, 1.0),
    u=st.floats(0.001, 0.999),
)
def test_closed_forms_match_simulator_hypothesis(r, zeta, gamma, u):
    f_s = u  # f ∈ (0, 1)
    regime, e_d = closed_form_energy(f_s, gamma, r, zeta)
    orbit = simulated(f_s, gamma, r, zeta)
    assert orbit.regime == regime
    assert_energy(e_d, orbit.e_d)


# --------------------------------------------------------------------------------------------------------------------
# Mass on a moving base: the printed numbers


def test_eq8_threshold_is_the_simulated_onset_of_sliding():
    assert round(mb.FRICTION_THRESHOLD, 4) == 0.5370
    assert simulated(mb.FRICTION_THRESHOLD * (1 - 1e-6)).regime == "sliding"
    assert simulated(mb.FRICTION_THRESHOLD * (1 + 1e-6)).regime == "stick-slip"


def test_eqs_23_24_optimum_by_brute_force_maximization_of_the_simulator():
    result = minimize_scalar(lambda f: -simulated(f).e_d, bounds=(0.3, 0.53), method="bounded",
                             options={"xatol": 1e-10})
    # e_d is quadratic near its maximum: 1e-10 in f gives ~1e-16 in e_d; the maximizer itself only to ~1e-6.
    assert -result.fun == pytest.approx(4.0 / math.pi, rel=1e-10)
    assert result.x == pytest.approx(math.sqrt(2.0) / math.pi, abs=2e-6)
    assert round(mb.OPTIMUM_FRICTION, 4) == 0.4502
    assert round(mb.MAX_ENERGY, 4) == 1.2732


def test_eq20_stick_slip_and_eq22_sliding_against_simulator():
    for f in (0.05, 0.3, 0.5):
        assert_energy(mb.sliding_energy(f), simulated(f).e_d)
        assert_energy(mb.sliding_energy_from_angle(mb.sliding_crossing_instant(f)), simulated(f).e_d)
    for f in (0.55, 0.7, 0.9, 0.99):
        orbit = simulated(f)
        assert_energy(mb.stick_slip_energy(f), orbit.e_d)
        breakaways = [s.tau_start % (2 * math.pi) for s in orbit.segments if s.kind == "slip" and s.direction == -1]
        assert min(abs(t - mb.breakaway_instant(f)) for t in breakaways) < 1e-9


def test_appendix_a_numbers_for_gamma_0_7():
    f_s1, f_s2 = mb.stick_slip_threshold(0.7), mb.sliding_threshold(0.7)
    assert round(f_s1, 5) == 0.75570
    assert round(f_s2, 5) == 0.67282
    # Inside (f_s2, f_s1) the arrest law decides the orbit; just outside both give the same one.
    for f, differ in ((f_s2 * (1 - 1e-6), False), (f_s2 * (1 + 1e-6), True), (0.5 * (f_s1 + f_s2), True),
                      (f_s1 * (1 - 1e-6), True), (f_s1 * (1 + 1e-6), False)):
        static, dynamic = simulated(f, 0.7), simulated(f, 0.7, arrest="dynamic")
        assert (abs(static.e_d - dynamic.e_d) > 1e-6) is differ, f
        if differ:
            assert (static.regime, dynamic.regime) == ("stick-slip", "sliding")
            assert_energy(mb.stick_slip_energy(f, 0.7), static.e_d)
            assert_energy(mb.sliding_energy(0.7 * f), dynamic.e_d)


def test_eq_a6_gamma_min_0_44_separates_stick_slip_from_sliding():
    gamma_min = mb.gamma_min_stick_slip()
    assert round(gamma_min, 2) == 0.44
    assert mb.stick_slip_threshold(gamma_min - 1e-3) is None
    above = gamma_min + 0.01
    f_s1 = mb.stick_slip_threshold(above)
    assert f_s1 is not None
    assert f_s1 < 1.0
    # Dynamic arrest sticks unambiguously above f_s1 (stick-slip); below γ_min it never does, up to full stick.
    assert simulated(0.5 * (f_s1 + 1.0), above, arrest="dynamic").regime == "stick-slip"
    for f in (0.9, 0.99, 0.999):
        assert simulated(f, gamma_min - 0.01, arrest="dynamic").regime == "sliding"


def test_eq_a9_energy_at_f_s2_and_the_stick_slip_branch_peaks_there():
    for gamma in (0.5, 0.6):
        f_s2 = mb.sliding_threshold(gamma)
        for arrest in ("static", "dynamic"):
            assert_energy(mb.energy_at_sliding_threshold(gamma), simulated(f_s2, gamma, arrest=arrest).e_d)
        # Brute-force scan of the static-arrest (stick-slip) branch above f_s2: never above Eq. (A.9).
        scan = [simulated(f, gamma).e_d for f in np.linspace(f_s2, 0.999, 25)[1:]]
        assert max(scan) < mb.energy_at_sliding_threshold(gamma)


def test_eq_a10_gamma_min_2_over_pi_for_the_sliding_optimum():
    assert abs(mb.GAMMA_MIN_SLIDING_OPTIMUM - 0.6366) < 1e-4
    for gamma, unique in ((2 / math.pi + 0.01, True), (2 / math.pi - 0.01, False)):
        f_opt = mb.OPTIMUM_FRICTION / gamma  # Eq. (23) with f_d = γ f_s
        orbit = simulated(f_opt, gamma)  # static arrest: the conservative law
        if unique:
            assert orbit.regime == "sliding"
            assert_energy(4 / math.pi, orbit.e_d)
        else:
            assert orbit.regime == "stick-slip"
            assert orbit.e_d < 4 / math.pi - 1e-3
            assert_energy(4 / math.pi, simulated(f_opt, gamma, arrest="dynamic").e_d)


# --------------------------------------------------------------------------------------------------------------------
# Spring-mass-damper (Sec. 4, Appendix B)


def printed_B(r: float, z: float) -> float:
    """Eq. (B.12) as printed."""
    wd, a = r * math.sqrt(1 - z * z), z * r * math.pi
    return 0.5 * wd * (math.exp(a) + math.exp(-a) + 2 * math.cos(wd * math.pi)) / math.sin(wd * math.pi)


def printed_C(r: float, z: float) -> float:
    """Eq. (B.13) as printed."""
    wd, a = r * math.sqrt(1 - z * z), z * r * math.pi
    s = math.sin(wd * math.pi)
    return wd * (math.exp(a) + math.cos(wd * math.pi) + z / math.sqrt(1 - z * z) * s) / s


@pytest.mark.parametrize(("r", "zeta"), [(0.3, 0.0), (0.5, 0.2), (0.8, 0.5), (0.95, 0.9), (0.98, 0.05)])
def test_b12_b13_and_eq38_threshold_against_simulator(r, zeta):
    assert smd.B(r, zeta) == pytest.approx(printed_B(r, zeta), rel=1e-12)
    assert smd.C(r, zeta) == pytest.approx(printed_C(r, zeta), rel=1e-12)
    f_th = smd.friction_threshold(r, zeta)
    assert f_th == pytest.approx(printed_B(r, zeta) / math.sqrt(1 + printed_C(r, zeta) ** 2), rel=1e-12)
    assert simulated(f_th * (1 - 1e-6), 1.0, r, zeta).regime == "sliding"
    assert simulated(f_th * (1 + 1e-6), 1.0, r, zeta).regime == "stick-slip"


@pytest.mark.parametrize(("gamma", "r", "zeta"), [(0.7, 0.3, 0.1), (0.5, 0.6, 0.3), (0.8, 0.9, 0.5)])
def test_generalized_a8_a5_thresholds_are_the_simulated_regime_boundaries(gamma, r, zeta):
    f_s2 = smd.sliding_threshold(gamma, r, zeta)
    f_s1 = smd.stick_slip_threshold(gamma, r, zeta)
    assert f_s2 < f_s1
    assert simulated(f_s2 * (1 - 1e-6), gamma, r, zeta).regime == "sliding"
    assert simulated(f_s2 * (1 + 1e-6), gamma, r, zeta).regime == "stick-slip"
    # f_s1 (A.4): the simulated stick-slip orbit re-sticks with |F_req| above f_d just below f_s1, below it above.
    for f, above in ((f_s1 * (1 - 1e-6), True), (f_s1 * (1 + 1e-6), False)):
        orbit = simulated(f, gamma, r, zeta)
        assert orbit.regime == "stick-slip"
        arrests = [s for s, nxt in zip(orbit.segments[:-1], orbit.segments[1:], strict=True)
                   if s.kind == "slip" and nxt.kind == "stick"]
        for seg in arrests:
            f_req = -math.sin(seg.tau_end) + 2 * zeta * r * math.cos(seg.tau_end) + r * r * seg.x_end
            assert (abs(f_req) > gamma * f) is above


@pytest.mark.parametrize(("r", "zeta"), [(0.0, 0.0), (0.3, 0.1)])
def test_sliding_branch_coexists_with_stick_slip_up_to_f_th_over_gamma(r, zeta):
    """Above the paper's f_s1 the sliding branch survives under dynamic arrest until f_d reaches Eq. (38)."""
    gamma = 0.7
    f_s1 = smd.stick_slip_threshold(gamma, r, zeta) if r else mb.stick_slip_threshold(gamma)
    f_up = (smd.friction_threshold(r, zeta) if r else mb.FRICTION_THRESHOLD) / gamma
    assert f_s1 < f_up < 1.0
    for f, persists in ((0.5 * (f_s1 + f_up), True), (f_up * 1.002, False)):
        point = OperatingPoint(f, gamma, r, zeta)
        # Start on the sliding orbit with friction f_d = γ f (closed form just below f_up, continued above).
        sol = smd.sliding_solution(gamma * min(f, f_up * 0.999), r, zeta)
        run = simulate_motion(point, x0=sol.x1, v0=math.cos(sol.tau1) - 1e-9, tau0=sol.tau1, periods=60,
                              arrest="dynamic")
        last = run.segments[-20:]
        if persists:
            assert all(seg.kind == "slip" for seg in last)
            assert_energy(smd.sliding_solution(gamma * f, r, zeta).e_d, run.energy_per_period()[-1])
        else:
            assert any(seg.kind == "stick" for seg in last)
        # The stick-slip orbit from rest under static arrest is there too (and re-sticks under either law).
        assert simulated(f, gamma, r, zeta).regime == "stick-slip"


@pytest.mark.parametrize(("r", "zeta"), [(0.2, 0.0), (0.5, 0.1), (0.5, 0.5), (0.9, 0.3), (0.7, 0.45)])
def test_eq35_optimum_by_brute_force_maximization_of_the_simulator(r, zeta):
    so = smd.sliding_optimum(r, zeta)
    assert 0.0 < so.tau1 < 0.5 * math.pi  # the atan2 root of tan 2θ in (0°, 90°)
    f_th = smd.friction_threshold(r, zeta)
    assert so.in_sliding
    assert so.f_d < f_th
    result = minimize_scalar(lambda f: -simulated(f, 1.0, r, zeta).e_d, bounds=(0.2 * so.f_d, f_th),
                             method="bounded", options={"xatol": 1e-10})
    assert -result.fun == pytest.approx(so.e_d, rel=1e-9)
    assert result.x == pytest.approx(so.f_d, abs=1e-5)
    assert smd.sliding_energy_from_angle(so.tau1, r, zeta) == pytest.approx(so.e_d, rel=1e-12)


@pytest.mark.parametrize("r", [0.1, 0.4, 0.7, 0.9])
def test_eqs_36_37_undamped_optimum(r):
    f_opt, e_max = smd.undamped_optimum_friction(r), smd.undamped_max_energy(r)
    assert smd.optimum_angle(r, 0.0) == pytest.approx(math.pi / 4, abs=1e-12)
    assert_energy(e_max, simulated(f_opt, 1.0, r, 0.0).e_d)
    # Neighbouring frictions dissipate less (it is a maximum of the simulated curve).
    assert simulated(f_opt * 0.99, 1.0, r, 0.0).e_d < e_max
    assert simulated(f_opt * 1.01, 1.0, r, 0.0).e_d < e_max


def test_fig7_zeta_up_to_half_the_sliding_optimum_is_below_the_threshold():
    for zeta in (0.0, 0.1, 0.25, 0.4, 0.5):
        for r in np.linspace(0.02, 0.98, 17):
            so = smd.sliding_optimum(float(r), zeta)
            assert so.in_sliding
            assert so.f_d < smd.friction_threshold(float(r), zeta)
    for r, zeta in ((0.3, 0.5), (0.9, 0.5)):  # the simulator agrees that it is a sliding steady state
        so = smd.sliding_optimum(r, zeta)
        orbit = simulated(so.f_d, 1.0, r, zeta)
        assert orbit.regime == "sliding"
        assert_energy(so.e_d, orbit.e_d)


def _scan_maximum(r: float, zeta: float, low: float, high: float) -> tuple[float, float]:
    """Brute-force maximum of the simulated e_d(f): 40-point scan, then bounded Brent around the best point."""
    grid = np.linspace(low, high, 42)[1:-1]
    values = [simulated(float(f), 1.0, r, zeta).e_d for f in grid]
    k = int(np.argmax(values))
    result = minimize_scalar(lambda f: -simulated(f, 1.0, r, zeta).e_d, bounds=(grid[max(k - 1, 0)],
                             grid[min(k + 1, len(grid) - 1)]), method="bounded", options={"xatol": 1e-10})
    return float(result.x), float(-result.fun)


@pytest.mark.parametrize(("r", "zeta"), [(0.95, 0.7), (0.9, 0.9)])
def test_fig7_8_high_damping_near_r_1_optimum_in_stick_slip_found_numerically(r, zeta):
    so = smd.sliding_optimum(r, zeta)
    assert not so.in_sliding  # below the identity line of Fig. 7
    opt = optimal_friction(1.0, r, zeta)
    assert opt.method == "numerical (stick-slip)"
    assert opt.regime == "stick-slip"
    f_scan, e_scan = _scan_maximum(r, zeta, 0.0, min(smd.full_stick_threshold(r, zeta), 1.0))
    assert opt.e_d_max == pytest.approx(e_scan, rel=1e-9)
    assert opt.friction_opt == pytest.approx(f_scan, abs=1e-4)  # the maximizer is determined to ~sqrt(1e-9)
    assert simulated(opt.friction_opt, 1.0, r, zeta).regime == "stick-slip"


def test_fig8_zeta_0_9_maximum_near_r_1_exceeds_4_over_pi():
    opt = optimal_friction(1.0, 0.98, 0.9)
    assert opt.e_d_max > 4 / math.pi
    assert_energy(opt.e_d_max, simulated(opt.friction_opt, 1.0, 0.98, 0.9).e_d)
    assert optimal_friction(1.0, 0.02, 0.9).e_d_max < opt.e_d_max  # "higher for ωn/ω0 ≅ 1 than for ≅ 0"


# --------------------------------------------------------------------------------------------------------------------
# r → 0: Sec. 4 reduces continuously to Sec. 3 (the r = 0 code path is the moving-base closed form)


@pytest.mark.parametrize("r", [1e-9, 1e-6, 1e-3])
@pytest.mark.parametrize("zeta", [0.0, 0.5, 0.95])
def test_r_to_zero_limit_is_continuous_with_the_moving_base(r, zeta):
    # Differences scale like r (damping term 2ζr) or r² (spring): bounded by 10·r.
    tol = 10.0 * r
    assert smd.friction_threshold(r, zeta) == pytest.approx(mb.FRICTION_THRESHOLD, abs=tol)
    assert smd.sliding_threshold(0.7, r, zeta) == pytest.approx(mb.sliding_threshold(0.7), abs=tol)
    assert smd.stick_slip_threshold(0.7, r, zeta) == pytest.approx(mb.stick_slip_threshold(0.7), abs=tol)
    assert smd.sliding_optimum(r, zeta).e_d == pytest.approx(mb.MAX_ENERGY, abs=tol)
    assert smd.sliding_optimum(r, zeta).f_d == pytest.approx(mb.OPTIMUM_FRICTION, abs=tol)
    for f in (0.2, 0.45):
        assert smd.sliding_solution(f, r, zeta).e_d == pytest.approx(mb.sliding_energy(f), abs=tol)
    for f, gamma in ((0.6, 1.0), (0.9, 1.0), (0.8, 0.7)):
        assert smd.stick_slip_solution(f, gamma, r, zeta).e_d == pytest.approx(mb.stick_slip_energy(f, gamma),
                                                                              abs=tol)
    # And the small-r closed form is still the simulator's answer.
    assert_energy(smd.stick_slip_solution(0.8, 0.7, r, zeta).e_d, simulated(0.8, 0.7, r, zeta).e_d)


@pytest.mark.parametrize(("f_s", "gamma", "r", "zeta"),
                         [(0.8, 1.0, 1.5, 0.1), (0.9, 0.7, 1.2, 0.5), (1.2, 0.6, 1.5, 0.01), (4.0, 1.0, 3.0, 0.1),
                          (1.0, 1.0, 1.05, 0.9)])
def test_symmetric_stick_slip_beyond_r_1_is_the_simulated_orbit(f_s, gamma, r, zeta):
    """Eqs. (27)–(30) hold for r ≥ 1 too; there the solution is found by continuation from the static limit of
    continuous sliding (or from a seed). At these points it is the orbit the simulator reaches from rest."""
    orbit = simulated(f_s, gamma, r, zeta)
    assert (orbit.regime, orbit.lockups_per_period, orbit.periods) == ("stick-slip", 2, 1)
    segments = orbit.segments  # a whole slip phase (stick before and after it), mirrored if it slips forward
    slip = next(s for b, s, a in zip(segments, segments[1:], segments[2:], strict=False)
                if b.kind == "stick" and s.kind == "slip" and a.kind == "stick")
    shift, sign = (0.0, 1.0) if slip.direction == -1 else (math.pi, -1.0)
    breakaway = (slip.tau_start - shift, slip.tau_end - shift, sign * slip.x_start)
    for seed in (None, breakaway):
        sol = smd.stick_slip_solution(f_s, gamma, r, zeta, seed=seed)
        assert_energy(sol.e_d, orbit.e_d)
        assert math.cos(sol.tau1 - breakaway[0]) == pytest.approx(1.0, abs=1e-12)  # the same instant mod 2π
        assert sol.tau2 - sol.tau1 == pytest.approx(breakaway[1] - breakaway[0], abs=1e-9)
        assert sol.x1 == pytest.approx(breakaway[2], abs=1e-9)
    with pytest.raises(ValueError, match=r"friction must be in \(0, "):
        smd.stick_slip_solution(smd.full_stick_threshold(r, zeta), gamma, r, zeta)


def test_propagator_series_and_closed_form_agree_at_the_switch():
    # h = ∫ g1 switches from its Taylor series to (1 − g0)/r² at r t = kernel.SERIES_LIMIT = 0.1: both sides agree.
    for zeta in (0.0, 0.4, 0.9):
        for r, t in ((0.1, 0.999999), (0.1, 1.000001), (0.05, 1.9999999), (0.05, 2.0000001)):
            _, _, h = smd.propagator(r, zeta, t)
            g0, _, _ = smd.propagator(r, zeta, t)
            assert h == pytest.approx((1 - g0) / r**2, rel=1e-10)


# --------------------------------------------------------------------------------------------------------------------
# Two masses (Fig. 6, Eq. 25): the reduced-mass substitution against a direct integration of both masses


def _simulate_two_masses(M: float, m: float, F: float, omega: float, Fr: float, periods: int = 40) -> float:
    """Energy dissipated in the last excitation period by the wheel/damper pair, integrated directly.

    Slip: M x1'' = F sin ωt − Fr s, m x2'' = Fr s with s = sign(x1' − x2'); stick: (M + m) x'' = F sin ωt while
    the friction the damper needs, |m F sin ωt / (M + m)|, stays ≤ Fr. Events located by solve_ivp (DOP853).
    The state carries the dissipated energy Fr ∫|x1' − x2'| dt as a fifth component.
    """
    period = 2 * math.pi / omega
    state = {"t": 0.0, "y": np.zeros(5), "stuck": True, "s": 1.0}

    def need(tt: float) -> float:
        return m * F * math.sin(omega * tt) / (M + m)

    def stick(tt, yy):
        a = F * math.sin(omega * tt) / (M + m)
        return [yy[1], a, yy[3], a, 0.0]

    def release(tt, yy):
        return abs(need(tt)) - Fr

    def arrest_down(tt, yy):  # slip with s = +1 (wheel faster) ends when x1' − x2' falls through 0
        return yy[1] - yy[3]

    def arrest_up(tt, yy):
        return yy[1] - yy[3]

    release.terminal, release.direction = True, 1
    arrest_down.terminal, arrest_down.direction = True, -1
    arrest_up.terminal, arrest_up.direction = True, 1

    def run_until(target: float) -> None:
        while state["t"] < target:
            t, y = state["t"], state["y"]
            if state["stuck"]:
                sol = solve_ivp(stick, (t, target), y, events=release, method="DOP853", rtol=1e-12, atol=1e-14)
                if sol.t_events[0].size == 0:
                    state["t"], state["y"] = target, sol.y[:, -1]
                    return
                t_event = sol.t_events[0][0]
                state.update(t=t_event, y=sol.y_events[0][0], stuck=False, s=math.copysign(1.0, need(t_event)))
            else:
                s = state["s"]
                sol = solve_ivp(lambda tt, yy, s=s: [yy[1], (F * math.sin(omega * tt) - Fr * s) / M, yy[3],
                                                Fr * s / m, Fr * abs(yy[1] - yy[3])],
                                (t, target), y, events=arrest_down if s > 0 else arrest_up, method="DOP853",
                                rtol=1e-12, atol=1e-14)
                if sol.t_events[0].size == 0:
                    state["t"], state["y"] = target, sol.y[:, -1]
                    return
                t_event, y_event = sol.t_events[0][0], sol.y_events[0][0].copy()
                if abs(need(t_event)) <= Fr:
                    y_event[3] = y_event[1]
                    state.update(t=t_event, y=y_event, stuck=True)
                else:
                    state.update(t=t_event, y=y_event, s=-s)

    run_until((periods - 1) * period)
    before = float(state["y"][4])
    run_until(periods * period)
    return float(state["y"][4]) - before


@pytest.mark.parametrize("friction_ratio", [0.25, 0.45, 0.8])
def test_two_mass_substitution_against_direct_integration(friction_ratio):
    M, m, F, omega = 300.0, 20.0, 5000.0, 2 * math.pi * 50.0
    Fr = friction_ratio * F * m / (M + m)  # f_r = friction_ratio
    prediction = predict_two_mass(M, m, F, omega, Fr)
    assert prediction.f_r == pytest.approx(friction_ratio, rel=1e-14)
    direct = _simulate_two_masses(M, m, F, omega, Fr)
    # solve_ivp at rtol 1e-12 over 40 periods: ~1e-8 relative on the last period's energy.
    assert direct == pytest.approx(prediction.energy_per_cycle, rel=1e-6)


def test_eq25_maximum_and_reduced_mass():
    M, m, F, omega = 300.0, 20.0, 5000.0, 2 * math.pi * 50.0
    assert reduced_mass(M, m) == pytest.approx(M * m / (M + m))
    prediction = predict_two_mass(M, m, F, omega, mb.OPTIMUM_FRICTION * F * m / (M + m))
    assert prediction.max_energy_per_cycle == pytest.approx(4 / math.pi * F**2 / (omega**2 * M) / (1 + M / m))
    assert prediction.energy_per_cycle == pytest.approx(prediction.max_energy_per_cycle, rel=1e-12)
    direct = _simulate_two_masses(M, m, F, omega, prediction.optimal_friction_force)
    assert direct == pytest.approx(prediction.max_energy_per_cycle, rel=1e-6)
    with pytest.raises(ValueError, match=r"wheel_mass must be in \(0, inf\) kg, got -1"):
        reduced_mass(-1, 2)


def test_sliding_half_cycle_test_matches_the_relative_velocity_of_the_slip() -> None:
    """sliding_solution tests its half cycle on one comparison (the relative velocity of continuous sliding is
    f_d P(t) − sin τ1 sin t at fixed (r, ζ), sliding._sliding_half_cycle_slope); the decision must be the one its 63
    sample points give, here from the slip motion by solve_ivp (x'' + 2ζr x' + r² x = −f_d from x1 = q f_d and
    cos τ1 = f_d / B at τ1, Eqs. 31, 32), on both sides of r = 1."""
    from frictiondamper_ros.physics.closed_forms.sliding import _sliding_half_cycle_slope

    rng = np.random.default_rng(24)
    t = np.arange(1, 64) / 64.0 * math.pi
    decided = {True: 0, False: 0}
    for _ in range(100):
        r = float(rng.choice([rng.uniform(0.05, 1.0), rng.uniform(1.0, 6.0)]))
        zeta = float(rng.uniform(0.0, 0.3))
        try:
            b = smd.B(r, zeta)
        except smd.ClosedFormError:
            continue
        f_d = abs(b) * float(rng.uniform(0.01, 0.99))
        tau1 = math.acos(f_d / b)
        x1 = (smd.C(r, zeta) - 2.0 * zeta * r - b) / (b * r * r) * f_d  # q f_d, q from C = B (1 + r² q) + 2ζr
        k, c = r * r, 2.0 * zeta * r
        motion = solve_ivp(lambda _, y, f=f_d, k=k, c=c: (y[1], -f - k * y[0] - c * y[1]), (0.0, math.pi),
                           (x1, math.cos(tau1)), t_eval=t, rtol=1e-10, atol=1e-11)
        relative = np.cos(tau1 + t) - motion.y[1]
        if abs(relative.max()) < 1e-7:
            continue  # grazing: within the integration error of zero
        passes = bool(relative.max() < 0.0)
        assert (f_d * _sliding_half_cycle_slope(r, zeta) < math.sin(tau1)) == passes, (r, zeta, f_d)
        decided[passes] += 1
    assert min(decided.values()) >= 15, decided  # both outcomes occur in the sample


def test_batched_half_cycle_test_gives_the_single_verdicts():
    """The 63-point slip test for many roots at once (the f_s2 scan's) against the one for a single root, on real
    stick-slip roots and on slips moved towards and across the sign change of the relative velocity (τ1, x1, span
    perturbed): the same verdict each time (the values differ at most in their last bit, see _half_cycles_hold)."""
    from frictiondamper_ros.physics.closed_forms.sliding import _check_half_cycle, _half_cycle_terms, _half_cycles_hold

    rng = np.random.default_rng(24)
    verdicts = {True: 0, False: 0}
    for _ in range(400):
        gamma, r, zeta = rng.uniform(0.5, 1.0), rng.uniform(0.02, 0.98), rng.uniform(0.0, 0.3)
        f_lo, f_hi = smd.sliding_threshold(gamma, r, zeta), smd.full_stick_threshold(r, zeta)
        if not f_lo < f_hi:
            continue
        sol = smd.stick_slip_solution(f_lo + rng.uniform(0.05, 0.95) * (f_hi - f_lo), gamma, r, zeta)
        f_d = gamma * sol.f_s
        tau1, x1, span = (sol.tau1 + rng.normal(0.0, 0.05), sol.x1 * (1.0 + rng.normal(0.0, 0.1)),
                          (sol.tau2 - sol.tau1) * (1.0 + abs(rng.normal(0.0, 0.1))))
        try:
            _check_half_cycle(f_d, r, zeta, tau1, x1, span)
            single = True
        except smd.ClosedFormError:
            single = False
        assert _half_cycles_hold([_half_cycle_terms(f_d, r, zeta, tau1, x1, span)]) is single
        verdicts[single] += 1
    assert min(verdicts.values()) > 50  # both verdicts are exercised


@pytest.mark.parametrize(("gamma", "r", "zeta"), [(0.6357, 0.0256, 0.088), (0.54, 0.2664, 0.0414), (1.0, 0.7, 0.05)])
def test_continued_stick_slip_energies_are_the_chained_solutions(gamma, r, zeta):
    """The f_s2 scan's batch against stick_slip_solution seeded with each previous root: the same e_d, bit for bit,
    up to and including the first that is not below the bound."""
    f_lo, f_hi = smd.sliding_threshold(gamma, r, zeta), smd.full_stick_threshold(r, zeta)
    frictions = [f_lo + (f_hi - f_lo) * k / 16 for k in range(1, 16)]
    first = smd.stick_slip_solution(f_lo + 1e-6 * (f_hi - f_lo), gamma, r, zeta)
    seed, chained = (first.tau1, first.tau2, first.x1), []
    for f_s in frictions:
        sol = smd.stick_slip_solution(f_s, gamma, r, zeta, seed=seed)
        seed = (sol.tau1, sol.tau2, sol.x1)
        chained.append(sol.e_d)
    start = (first.tau1, first.tau2, first.x1)
    assert smd.continued_stick_slip_energies(frictions, gamma, r, zeta, start, math.inf) == chained
    bound = chained[5]  # stops at the first e_d not below it
    stop = next(k for k, e in enumerate(chained) if not e < bound)
    assert smd.continued_stick_slip_energies(frictions, gamma, r, zeta, start, bound) == chained[:stop + 1]
    assert smd.continued_stick_slip_energies(frictions, gamma, 1.2, zeta, start, math.inf) is None  # r < 1 only
