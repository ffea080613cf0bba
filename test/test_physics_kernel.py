"""The kernel (phase solutions, saltation, monodromy, multipliers) against independent references: solve_ivp for the
phase solutions, central finite differences of the simulator's one-period map for the monodromy product, numpy's
eigenvalue solver for the multipliers; and the module graph of the physics core (no cycles, no private imports)."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from frictiondamper_ros.physics import kernel
from frictiondamper_ros.physics.parameters import OperatingPoint
from frictiondamper_ros.physics.simulation.events import one_period_map
from frictiondamper_ros.physics.simulation.periodic_orbits import periodic_orbit

PHYSICS = Path(kernel.__file__).parent


@pytest.mark.parametrize("zeta", [0.0, 0.3, 0.9])
@pytest.mark.parametrize("r", [0.05, 0.5, 1.5, 4.0])
def test_slip_basis_series_and_closed_form_agree_at_the_switch(r: float, zeta: float) -> None:
    # Either side of r·t = SERIES_LIMIT the two evaluations must meet. The closed form of G1 = (1 − P)/r² cancels
    # there (1 − P ≈ (r t)²/2 = 5e-3, so ~2e-14 relative): 1e-12 leaves room for that and nothing more.
    sc = kernel.slip_constants(r, zeta)
    t = kernel.SERIES_LIMIT / r
    below = kernel.slip_basis(sc, t * (1 - 1e-14))  # the 2e-14 step in t itself moves the basis by < 1e-13
    above = kernel.slip_basis(sc, t * (1 + 1e-14))
    np.testing.assert_allclose(below, above, rtol=1e-12, atol=0.0)


@pytest.mark.parametrize(("r", "zeta"), [(0.0, 0.0), (1e-9, 0.2), (0.4, 0.1), (2.0, 0.6)])
def test_slip_basis_array_matches_scalar(r: float, zeta: float) -> None:
    # Same formulas, numpy's vectorised exp/sin/cos against math's: equal to a few ulps (not bit-identical on all CPUs).
    sc = kernel.slip_constants(r, zeta)
    t = np.linspace(0.0, 9.0, 257)
    vector = np.array(kernel.slip_basis_array(sc, t))
    scalar = np.array([kernel.slip_basis(sc, float(ti)) for ti in t]).T
    np.testing.assert_allclose(vector, scalar, rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize(("r", "zeta", "small"), [(2.155, 0.04, 1), (0.7, 0.0, 3), (0.05, 0.1, 8), (1.3, 0.09, 9)])
def test_slip_basis_array_series_points_one_by_one_or_as_an_array_are_the_same(r: float, zeta: float,
                                                                              small: int) -> None:
    # A few series points (the scan grid's t = 0) are evaluated as floats, more as one array: the same IEEE products
    # and sums in the same order, so the same bits (exact equality), and the closed-form points untouched.
    sc = kernel.slip_constants(r, zeta)
    t = np.concatenate([np.linspace(0.0, 0.99 * kernel.SERIES_LIMIT / r, small),
                        np.linspace(1.01 * kernel.SERIES_LIMIT / r, 7.0, 20)])
    series = np.array(kernel._basis_from_series(sc, t[:small]))
    closed = np.array(kernel.oscillator_basis(sc.a, sc.omega_d, sc.rho, sc.k, t[small:], np.exp, np.sin, np.cos))
    vector = np.array(kernel.slip_basis_array(sc, t))
    assert np.array_equal(vector[:, :small], series)
    assert np.array_equal(vector[:, small:], closed)


@pytest.mark.parametrize(("r", "zeta", "force"), [(0.0, 0.0, 0.7), (0.3, 0.0, -0.4), (0.9, 0.5, 0.8), (3.0, 0.05, -2)])
def test_slip_state_solves_the_slip_equation(r: float, zeta: float, force: float) -> None:
    # Eq. (A.1) integrated by DOP853 at rtol = atol = 1e-12: agreement to 1e-9 (the integrator's global error).
    sc = kernel.slip_constants(r, zeta)
    x0, v0, t_end = 0.3, -0.8, 5.0
    sol = solve_ivp(lambda _t, z: [z[1], force - r * r * z[0] - 2 * zeta * r * z[1]], (0.0, t_end), [x0, v0],
                    method="DOP853", rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(kernel.slip_state(sc, t_end, x0, v0, force), sol.y[:, -1], atol=1e-9)


def test_stick_state_and_required_friction() -> None:
    # Stick: x' = cos τ exactly; F_req balances x'' = −sin τ in Eq. (A.1): −sin τ = F_req − r² x − 2ζ r cos τ.
    sc = kernel.slip_constants(0.7, 0.2)
    x, v = kernel.stick_state(0.4, 0.1, 1.3)
    assert (x, v) == pytest.approx((0.1 + math.sin(1.3) - math.sin(0.4), math.cos(1.3)), abs=1e-15)
    force = kernel.required_friction(sc, 1.3, x)
    assert -math.sin(1.3) == pytest.approx(force - sc.k * x - sc.c * v, abs=1e-15)


def test_saltation_kinds_eq13_and_b11() -> None:
    sc = kernel.slip_constants(0.6, 0.1)
    tau, x = 2.0, 0.3
    v = math.cos(tau)
    # S1 of Eq. (13): exactly [[1, 0], [0, 0]] (the jump of the field cancels the denominator in floating point).
    assert kernel.lockup_saltation(sc, 0.4, 1, tau, x, v) == (1.0, 0.0, 0.0, 0.0)
    # Reversal: diag(1, α) with α = 1 − 2 s f_d / (n·f₋ + sin τ) (Eqs. 16, B.11).
    s00, s01, s10, s11 = kernel.reversal_saltation(sc, 0.4, -1, tau, x, v)
    alpha = 1 - 2 * -0.4 / ((-0.4 - sc.k * x - sc.c * v) + math.sin(tau))
    assert (s00, s01, s10) == (1.0, 0.0, 0.0)
    assert s11 == pytest.approx(alpha, rel=1e-14)
    # Break-away with γ = 1 at F_req = s f_s: the fields are continuous, S2 = I (Eq. 13).
    f_s = kernel.required_friction(sc, tau, x)
    np.testing.assert_allclose(kernel.breakaway_saltation(sc, f_s, 1, tau, x, v), kernel.IDENTITY, atol=1e-15)
    with pytest.raises(ValueError, match="grazes"):
        kernel.saltation((1.0, 0.0), (1.0, 1.0), (0.0, 1.0), 0.0)


def _finite_difference_map(point: OperatingPoint, tau0: float, x: float, v: float, arrest: str, h: float = 1e-6):
    columns = []
    for dx, dv in ((h, 0.0), (0.0, h)):
        plus = one_period_map(point, x + dx, v + dv, tau0, arrest=arrest)
        minus = one_period_map(point, x - dx, v - dv, tau0, arrest=arrest)
        columns.append((np.array(plus) - np.array(minus)) / (2 * h))
    return np.column_stack(columns)


@pytest.mark.parametrize(
    ("point", "arrest"),
    [
        (OperatingPoint(0.3, r=0.5, zeta=0.1), "static"),  # sliding: two reversals
        (OperatingPoint(0.7, r=0.5, zeta=0.1), "static"),  # stick-slip: two lock-ups, two break-aways
        (OperatingPoint(0.7, gamma=0.7, r=0.3, zeta=0.1), "static"),  # γ < 1: break-away saltation is not I
        (OperatingPoint(0.6, gamma=0.7, r=0.3, zeta=0.1), "dynamic"),
        (OperatingPoint(0.9, r=1.5, zeta=0.2), "static"),
    ],
    ids=str,
)
def test_monodromy_is_the_jacobian_of_the_simulated_period_map(point: OperatingPoint, arrest: str) -> None:
    # The kernel's product of transitions and saltations (Eqs. 12, B.3) on a simulated orbit against central finite
    # differences (h = 1e-6) of the simulator's one-period map: truncation O(h²) and rounding O(1e-16/h) ≲ 1e-9;
    # 1e-6 allows for the events moving with the perturbation.
    orbit = periodic_orbit(point, arrest=arrest)
    sc = kernel.slip_constants(point.r, point.zeta)
    m = np.array(kernel.monodromy(sc, point.f_d, orbit.segments)).reshape(2, 2)
    fd = _finite_difference_map(point, orbit.tau_section, orbit.x_section, orbit.v_section, arrest)
    np.testing.assert_allclose(m, fd, atol=1e-6)
    np.testing.assert_allclose(sorted(np.abs(kernel.multipliers(tuple(m.ravel())))),
                               sorted(np.abs(np.linalg.eigvals(fd))), atol=1e-6)


def test_multipliers_against_numpy_and_without_cancellation() -> None:
    rng = np.random.default_rng(7)
    for m in rng.normal(size=(200, 2, 2)):
        ours = np.array(kernel.multipliers(tuple(m.ravel())))
        theirs = np.linalg.eigvals(m)
        theirs = theirs[np.argsort(-np.abs(theirs), kind="stable")]
        # Compared as sets by modulus and value (LAPACK's order of a complex pair is its own): 1e-12 absolute.
        np.testing.assert_allclose(np.sort_complex(ours), np.sort_complex(theirs), atol=1e-12)
        assert abs(ours[0]) >= abs(ours[1])
    # A multiplier 1e-14 next to 1 (the closed-form orbits have such pairs): the small one to 1e-10 relative, which
    # the textbook half-trace ± root formula loses entirely.
    small = kernel.multipliers((1.0, 0.3, 0.0, 1e-14))
    assert small[0] == pytest.approx(1.0, rel=1e-15)
    assert small[1].real == pytest.approx(1e-14, rel=1e-10)


def test_is_stable_and_segment_duration() -> None:
    assert kernel.is_stable((0.9, 0.1), neutral=False)
    assert not kernel.is_stable((1.0, 0.1), neutral=False)
    assert kernel.is_stable((1.0 + 1e-10, 0.1), neutral=True)
    assert not kernel.is_stable((1.0, 1.0), neutral=True)
    segment = kernel.Segment("slip", 1, 0.5, 2.0, 0.0, 1.0, 0.1, 0.2)
    assert segment.duration == 1.5


def _imports(path: Path) -> list[tuple[str, list[str]]]:
    """(module, imported names) of every ``from frictiondamper_ros.physics... import ...`` in ``path``."""
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("frictiondamper_ros.physics"):
            found.append((node.module, [alias.name for alias in node.names]))
    return found


def test_physics_modules_form_no_cycle_and_import_no_private_name() -> None:
    graph: dict[str, set[str]] = {}
    for path in PHYSICS.glob("*.py"):
        if path.name == "__init__.py":
            continue
        deps = set()
        for module, names in _imports(path):
            for name in names:
                assert not name.startswith("_"), f"{path.name} imports the private name {name} from {module}"
                target = f"{module}.{name}" if module == "frictiondamper_ros.physics" else module
                deps.add(target.rsplit(".", 1)[-1])
        graph[path.stem] = deps
    assert graph["kernel"] <= {"parameters"}, "the kernel stands on nothing but the parameters"
    state: dict[str, str] = {}

    def visit(name: str, trail: tuple[str, ...]) -> None:
        if state.get(name) == "done":
            return
        assert state.get(name) != "open", f"import cycle: {' -> '.join((*trail, name))}"
        state[name] = "open"
        for dep in graph.get(name, ()):
            visit(dep, (*trail, name))
        state[name] = "done"

    for module in graph:
        visit(module, ())


@pytest.mark.parametrize(
    "point",
    [OperatingPoint(0.3), OperatingPoint(0.7), OperatingPoint(0.3, r=0.5, zeta=0.1),
     OperatingPoint(0.7, r=0.5, zeta=0.1), OperatingPoint(0.8, gamma=0.7, r=0.5, zeta=0.3),
     OperatingPoint(0.3, r=1.2, zeta=0.01),
     OperatingPoint(0.9, gamma=0.7, r=1.2, zeta=0.5)],
    ids=str,
)
def test_closed_form_orbit_monodromies_against_segments_and_the_simulator(point: OperatingPoint) -> None:
    # The segment-free monodromies of the symmetric orbits (used by the closed-form evaluations) against the general
    # product over the orbit's segments (they square the half period's product, by the symmetry of Eq. 5: the same
    # matrices up to rounding of the phase lengths and of the mirrored events, 1e-12), and
    # against finite differences (h = 1e-6) of the exact simulator's one-period map from the same section (1e-6,
    # as in the test above: truncation, rounding and the events moving with the perturbation).
    from frictiondamper_ros.physics import solve_steady_state
    from frictiondamper_ros.physics.steady_state.evaluation import orbit_segments

    e = solve_steady_state(point)
    assert e.method == "closed form" and e.regime in ("sliding", "stick-slip")
    sc = kernel.slip_constants(point.r, point.zeta)
    if e.regime == "sliding":
        m = kernel.sliding_orbit_monodromy(sc, point.f_d, e.tau1, e.x1)
    else:
        m = kernel.stick_slip_orbit_monodromy(sc, point.f_d, e.tau1, e.tau2, e.x1, e.x2)
    segments = orbit_segments(e)
    np.testing.assert_allclose(m, kernel.monodromy(sc, point.f_d, segments), rtol=1e-12, atol=1e-12)
    arrest = "static" if e.regime == "stick-slip" else "dynamic"
    fd = _finite_difference_map(point, segments[0].tau_start, segments[0].x_start, segments[0].v_start, arrest)
    np.testing.assert_allclose(np.array(m).reshape(2, 2), fd, atol=1e-6)


def test_series_without_leading_zeros_is_the_same_polynomial() -> None:
    # At r = 0 the Taylor polynomials of the slip basis reduce exactly to g = t, g' = 1, G1 = t²/2 (free mass).
    sc = kernel.slip_constants(0.0, 0.0)
    assert (sc.g_series, sc.gp_series, sc.G1_series) == ((1.0, 0.0), (1.0,), (0.5, 0.0, 0.0))
    assert kernel.slip_basis(sc, 0.3) == (1.0, 0.3, 1.0, 0.5 * 0.3 * 0.3)
