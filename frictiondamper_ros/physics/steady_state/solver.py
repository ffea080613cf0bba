"""The damper at one operating point: regime, e_d, switching instants, thresholds and stability
(:func:`solve_steady_state`).

Symbols (López, Busturia & Nijmeijer 2004; errata box): τ = ω0 t; ``f_s`` normalized static friction
μs N / (m ω0² X0) and ``gamma`` = μd/μs (Eq. A.1); ``r`` = ωn/ω0; ``zeta`` the damping ratio; ``e_d`` the energy per
cycle normalized by m ω0² X0² (Eqs. 20, 33). The damper slips under f_d = γ f_s and sticks while the friction the
stick needs, F_req = −sin τ + 2ζr cos τ + r² x, satisfies |F_req| ≤ f_s.

Regimes are those of the steady state reached from rest (the damper stuck to the wheel when squeal starts):

- ``"stuck"``: f_s ≥ √((1 − r²)² + (2ζr)²) (= 1 at r = 0, Eq. 2): no relative motion, e_d = 0;
- ``"sliding"``: continuous sliding, below ``friction_threshold`` (Eq. 8 / 38, f_s2 of Eq. A.8 when γ < 1);
- ``"stick-slip"``: two lock-ups per cycle for r < 1 (more are possible for r ≥ 1);
- ``"uncertain"`` (γ < 1 only, Appendix A): both a stick-slip and a continuous-sliding steady state exist, and
  which one the damper settles in depends on the friction law at the instants of zero relative velocity where
  f_d < |F_req| ≤ f_s. Static arrest (stiction re-established there, classical Coulomb) gives the stick-slip branch,
  the lower curve of Fig. 9; dynamic arrest (only f_d available) lets a sliding damper slide through, giving the
  continuous-sliding branch, the upper curve. Both branches are returned (``sliding``, ``stick_slip``); the
  top-level numbers are the stick-slip (static) branch's, the lower, conservative value.

  The paper's band is f_s2 < f_s < f_s1 (Eqs. A.5, A.8): there the stick-slip orbit exists only under static
  arrest. But the sliding branch exists under dynamic arrest for every f_d = γ f_s below the threshold of Eq. (38),
  i.e. up to f_s = f_r,th / γ > f_s1 (0.7672 against f_s1 = 0.7557 for γ = 0.7, r = 0), where it coexists with the
  stick-slip orbit (which re-sticks under either law above f_s1): a damper at rest settles in stick-slip, one
  already sliding keeps sliding, and for r > 0 even the transient from rest can end in sliding (checked against the
  simulator in the tests). So "uncertain" is reported on f_s2 < f_s < min(f_r,th / γ, full stick), and f_s1 is
  given as ``stick_slip_threshold`` (:mod:`.regimes`).

Where the paper's closed forms hold (r < 1) they are used: Eqs. (22)/(34) for sliding, the boundary conditions
(27)–(30) solved by Newton's method on the closed-form slip solution (26) for stick-slip (microseconds to tens of
microseconds). For r ≥ 1 stick-slip, a transient from rest of one to a few base periods by the exact simulator,
and where it reaches the symmetric two-lock-up orbit, that orbit from the same boundary conditions (Newton seeded
with the transient; for the optimum search also symmetric orbits with more lock-ups per period, r ≳ 4, by
Newton on the half-period lock-up map). Elsewhere (other orbits, or a failed Newton solve) the exact simulator's
Newton shooting
(:func:`~frictiondamper_ros.physics.simulation.periodic_orbit`) is used. Floquet multipliers come from the monodromy
matrix built from the switching instants with the saltation matrices of Appendix B (Eqs. 12, 13, 15, B.3).

References
----------
I. López, J. M. Busturia, H. Nijmeijer, "Energy dissipation of a friction damper", J. Sound Vib. 278 (2004) 539–561.
"""

from __future__ import annotations

from frictiondamper_ros.errors import NUMERIC_FAILURES
from frictiondamper_ros.physics import closed_forms as smd
from frictiondamper_ros.physics.parameters import OperatingPoint
from frictiondamper_ros.physics.simulation.periodic_orbits import periodic_orbit
from frictiondamper_ros.physics.steady_state.evaluation import (
    ARREST_MARGIN,
    Evaluation,
    orbit_evaluation,
    sliding_evaluation,
    stick_slip_evaluation,
    stick_slip_stable,
    stuck_evaluation,
    uncertain_evaluation,
    with_dynamic_branch,
)
from frictiondamper_ros.physics.steady_state.lockup import symmetric_orbit_from_rest
from frictiondamper_ros.physics.steady_state.regimes import (
    PAPER_MAX_RATIO,
    RegimeThresholds,
    regime_thresholds,
)

__all__ = ["continued_energy", "solve_steady_state"]


def _shooting(point: OperatingPoint, th: RegimeThresholds) -> Evaluation:
    """Where no closed form holds: the symmetric orbit from rest (r ≥ 1), else Newton shooting from rest."""
    if point.r >= PAPER_MAX_RATIO:
        fast = symmetric_orbit_from_rest(point, th)
        if fast is not None:
            return fast
    static = periodic_orbit(point, arrest="static")
    if point.gamma == 1.0:
        return orbit_evaluation(static, th, "either")
    return with_dynamic_branch(point, th, orbit_evaluation(static, th, "static"))


def _closed_form(point: OperatingPoint, th: RegimeThresholds) -> Evaluation:
    """The paper's closed forms (Eqs. 22, 26–34, 38, A.8); ClosedFormError where they do not hold."""
    f_s, gamma, r, zeta = point.f_s, point.gamma, point.r, point.zeta
    f_d = point.f_d
    if r < PAPER_MAX_RATIO:
        if f_s < th.friction:  # continuous sliding under either arrest law
            return sliding_evaluation(point, smd.sliding_solution(f_d, r, zeta), th, "either")
        sol = smd.stick_slip_solution(f_s, gamma, r, zeta)
        unambiguous = sol.arrest_force <= f_d * (1.0 + ARREST_MARGIN)  # re-sticks under either law (f_s ≥ f_s1)
        if gamma == 1.0:
            return stick_slip_evaluation(point, sol, th, "either")
        stick = stick_slip_evaluation(point, sol, th, "either" if unambiguous else "static")
        try:  # continuous sliding under f_d passes its reversals under dynamic arrest while f_d < Eq. (38)
            slide = sliding_evaluation(point, smd.sliding_solution(f_d, r, zeta), th, "dynamic")
        except smd.ClosedFormError:
            if unambiguous:
                return stick
            slide = orbit_evaluation(periodic_orbit(point, arrest="dynamic"), th, "dynamic")
        return uncertain_evaluation(stick, slide)
    # r ≥ 1: the symmetric continuous-sliding solution, where it exists and passes its reversals under static
    # friction, is the steady state the simulator reaches (checked in test_physics_model.py); anything else shoots.
    return sliding_evaluation(point, smd.sliding_solution(f_d, r, zeta, static_friction=f_s), th, "either")


def solve_steady_state(point: OperatingPoint, *, stick_slip_threshold: bool = True) -> Evaluation:
    """Regime, energy per cycle, switching instants, thresholds and Floquet multipliers at one operating point.

    Parameters
    ----------
    point : OperatingPoint
        Non-dimensional operating point (f_s, γ, r, ζ).
    stick_slip_threshold : bool
        Compute f_s1 (γ < 1, 0 < r < 1: a root search of ~1 ms, cached per (γ, r, ζ)). Pass False when only e_d and
        the regime are needed.

    Returns
    -------
    Evaluation
        ``method`` says whether closed forms or shooting produced it.

    Raises
    ------
    PeriodicOrbitNotFoundError
        Only off the paper's range, when the shooting finds no periodic steady state (quasi-periodic motion).
    """
    if not isinstance(point, OperatingPoint):
        raise ValueError(f"point must be an OperatingPoint, got {type(point).__name__}")
    th = regime_thresholds(point, stick_slip_threshold)
    if point.f_s >= th.full_stick:
        return stuck_evaluation(point, th)
    try:
        return _closed_form(point, th)
    except smd.ClosedFormError:
        return _shooting(point, th)


def continued_energy(nearby: Evaluation, point: OperatingPoint) -> float:
    """The top-level (static-arrest) e_d at ``point``, continued from the evaluation ``nearby`` of a point close to
    it (the same damper: the steps of a forward difference, ~1e-4 relative).

    For r ≥ 1, where ``nearby``'s static-arrest result is the symmetric stick-slip orbit (Eqs. 27–30), that orbit
    is solved for at ``point`` by Newton's method seeded with it (tens of microseconds) and kept when valid and
    stable; where it is a one-period orbit found by shooting, the shooting at ``point`` starts Newton on its
    section state (:func:`_continued_orbit`). The orbit the motion from rest reaches moves continuously with the
    parameters, so a small step stays on it, while ``solve_steady_state`` would run the transient from rest again
    and, for γ < 1, shoot the dynamic-arrest branch, which the top-level e_d does not use (milliseconds).
    Elsewhere :func:`solve_steady_state` (its e_d).
    """
    branch = nearby.stick_slip if nearby.regime == "uncertain" else nearby
    if (branch is not None and branch.regime == "stick-slip" and branch.method == "closed form"
            and point.r >= PAPER_MAX_RATIO and point.f_s < smd.full_stick_threshold(point.r, point.zeta)):
        try:
            sol = smd.stick_slip_solution(point.f_s, point.gamma, point.r, point.zeta,
                                          seed=(branch.tau1, branch.tau2, branch.x1))
            if stick_slip_stable(point, sol):
                return sol.e_d
        except (smd.ClosedFormError, ValueError):  # no valid orbit there, or one grazing a switching boundary
            pass
    continued = None if branch is None else _continued_orbit(branch, point)
    if continued is not None:
        return continued
    return solve_steady_state(point, stick_slip_threshold=False).e_d


def _continued_orbit(branch: Evaluation, point: OperatingPoint) -> float | None:
    """e_d at ``point`` of the static-arrest orbit found by shooting at a nearby point (``branch``, one base period,
    r ≥ 1), by Newton shooting started on its section state; kept only when it converges there to a stable orbit
    of the same regime, period and number of lock-ups (else None: the caller solves from rest)."""
    if (branch.method != "shooting" or branch.section is None or branch.arrest == "dynamic"
            or branch.orbit_periods != 1 or branch.regime != "stick-slip" or point.r < PAPER_MAX_RATIO
            or point.f_s >= smd.full_stick_threshold(point.r, point.zeta)):
        return None
    tau, x, v = branch.section
    try:
        orbit = periodic_orbit(point, arrest="static", x0=x, v0=v, tau0=tau, max_period=1, max_transient_periods=1)
    except NUMERIC_FAILURES:  # no orbit found from there (PeriodicOrbitNotFoundError), or a grazing contact
        return None
    same = (orbit.regime, orbit.periods, orbit.lockups_per_period) == (branch.regime, 1, branch.lockups_per_period)
    return float(orbit.e_d) if same and orbit.stable else None
