"""The friction of maximum dissipation: its result types, and the search in the paper's range r < 1.

Closed form where the optimum lies in continuous sliding: Eqs. (23), (24) at r = 0, (35) into (32), (34) for
r < 1 (Eqs. 36, 37 at ζ = 0), with f_d = γ f_s; elsewhere a bounded Brent search over the closed-form stick-slip
solutions (Figs. 7, 8), or the edge f_s2 of Eq. (A.8) (Eq. A.9 at r = 0). :mod:`.beyond_paper_range` searches
r ≥ 1; :func:`.maximum_dissipation.optimal_friction` is the entry point.

References
----------
I. López, J. M. Busturia, H. Nijmeijer, "Energy dissipation of a friction damper", J. Sound Vib. 278 (2004) 539–561.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from scipy.optimize import minimize_scalar

from frictiondamper_ros.physics import closed_forms as smd
from frictiondamper_ros.physics.closed_forms import moving_base
from frictiondamper_ros.physics.parameters import OperatingPoint
from frictiondamper_ros.physics.simulation.periodic_orbits import periodic_orbit

__all__ = ["BELOW_FULL_STICK", "BranchOptimum", "FrictionOptimum", "f_s2_optimum", "paper_range_optimum"]


@dataclass(frozen=True)
class BranchOptimum:
    """Optimum of one branch of the e_d(f_s) curve (Fig. 9 for γ < 1).

    Attributes
    ----------
    friction_opt : float
        Normalized static friction f_s of maximum dissipation.
    e_d_max : float
        The maximum normalized energy per cycle.
    regime : str
        Regime at the optimum ("sliding" or "stick-slip").
    method : str
        "closed form (Eq. …)" or "numerical (…)".
    orbit_seed : tuple of float or None
        As for :class:`FrictionOptimum` (the r ≥ 1 searches on the symmetric stick-slip orbit; not compared).
    """

    friction_opt: float
    e_d_max: float
    regime: str
    method: str
    orbit_seed: tuple[float, float, float] | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class FrictionOptimum:
    """Friction maximizing the dissipation for given (γ, r, ζ), Eqs. (23), (24), (35)–(37), (A.9), Figs. 7–9.

    Attributes
    ----------
    gamma, r, zeta : float
        The damper's friction ratio, frequency ratio and damping ratio.
    friction_opt : float
        The design value of the normalized static friction f_s (the conservative one when ``ambiguous``).
    e_d_max : float
        The normalized energy per cycle at ``friction_opt``.
    regime : str
        Regime at the optimum.
    method : str
        "closed form (Eqs. 23, 24)" (r = 0), "closed form (Eq. 35)", "closed form (Eq. A.9)", "closed form (f_s2, Eq.
        A.8 generalized)", "numerical (stick-slip)" (bounded search on the closed-form stick-slip solutions), "closed
        form (Eq. 34, just below full stick)"; for r ≥ 1 "numerical (closed forms)", "numerical (closed forms, confirmed
        by the transient from rest)" (or "… by shooting"), "numerical (closed forms, from the transient from rest)",
        "numerical (lock-up map, from the transient from rest)" (symmetric orbits with four or more lock-ups per period,
        r ≳ 4) or "numerical (shooting)" (see :func:`optimal_friction`). Where e_d(f_s) rises up to full stick (γ < 1:
        the damper breaks away at f_s but slips under γ f_s; or f_s2 ≥ full stick — γ < 1 with little damping, e.g. γ =
        0.3, ζ = 0 from r ≈ 0.35, γ ≤ 0.78 near r = 1 — continuous sliding up to there), the supremum is not attained —
        at full stick a damper at rest never slips — and ``friction_opt`` is 1e-9 (relative) below full stick, with the
        e_d there.
    ambiguous : bool
        True when γ < 1 and the continuous-sliding optimum lies in the uncertain band (γ < 2/π at r = 0, Eq. A.10):
        the two branches then have different optima.
    sliding_branch, stick_slip_branch : BranchOptimum or None
        When ambiguous: the optimum of the continuous-sliding branch (dynamic arrest, Eq. 24/35 with f_d = γ f_s)
        and of the stick-slip branch (static arrest; at f_s2 with e_d of Eq. A.9 for r = 0). For small γ
        (≲ 0.45 at r = 0) the sliding-branch optimum lies at or above full stick: only a damper that is already
        sliding (under dynamic arrest) can reach it; one starting at rest stays stuck there.
    design_branch : str
        Which branch ``friction_opt`` follows: "unique", or "stick-slip" when ambiguous — conservative because the
        static-arrest curve lies below the dynamic one everywhere, so its maximum is achieved whichever law holds.
        "stick-slip" names that static-arrest branch (a damper starting at rest); where f_s2 ≥ full stick it slides
        up to full stick, and ``stick_slip_branch.regime`` is "sliding".
    orbit_seed : tuple of float or None
        (τ1, τ2, x1) of a symmetric stick-slip orbit at or next to the optimum (for a continuous-sliding optimum of
        Eq. 35 with γ < 1 at r ≥ 1, the orbit just under full stick that it is compared with), kept by
        :func:`~frictiondamper_ros.physics.optimum.beyond_paper_range.tracked_optimum` as the Newton seed of the
        next continuation (not compared).
    energy_curvature : float or None
        ∂²e_d/∂f_s² at a stick-slip maximum located as the root of ∂e_d/∂f_s (the last secant slope of
        :func:`~frictiondamper_ros.physics.optimum.beyond_paper_range.tracked_optimum`), its Newton step at a
        nearby r (not compared).
    friction_slope : float or None
        d f_opt/dr there, where precomputed
        (:func:`~frictiondamper_ros.physics.optimum.beyond_paper_range.with_curvature`): the tracking's first point
        at a nearby r (not compared).
    """

    gamma: float
    r: float
    zeta: float
    friction_opt: float
    e_d_max: float
    regime: str
    method: str
    ambiguous: bool = False
    sliding_branch: BranchOptimum | None = None
    stick_slip_branch: BranchOptimum | None = None
    design_branch: str = "unique"
    orbit_seed: tuple[float, float, float] | None = field(default=None, compare=False, repr=False)
    energy_curvature: float | None = field(default=None, compare=False, repr=False)
    friction_slope: float | None = field(default=None, compare=False, repr=False)


def _static_energy(f_s: float, gamma: float, r: float, zeta: float, seed: list) -> float:
    """e_d of the static-arrest steady state at f_s ≥ f_s2 (stick-slip), warm-starting Newton from ``seed``."""
    try:
        sol = smd.stick_slip_solution(f_s, gamma, r, zeta, seed=seed[0])
        seed[0] = (sol.tau1, sol.tau2, sol.x1)
        return sol.e_d
    except smd.ClosedFormError:
        return periodic_orbit(OperatingPoint(f_s, gamma, r, zeta), arrest="static").e_d


def _sliding_edge_energy(f_d: float, r: float, zeta: float) -> float:
    """e_d of continuous sliding (Eq. 34, Eq. 22 at r = 0) at an end of its range, without the existence checks.

    At f_s2 the check that the reversal passes under static friction holds with equality, so the checked solution
    may fail there by roundoff; the closed form is continuous, and so is the static-arrest e_d(f_s) (the stick
    phase of the stick-slip branch vanishes at f_s2).
    """
    if r == 0.0:
        return 4.0 * f_d * math.sqrt(max(0.0, 1.0 - 0.25 * math.pi**2 * f_d * f_d))
    b = smd.B(r, zeta)
    return smd.sliding_energy_from_angle(math.acos(min(f_d / b, 1.0)), r, zeta)


#: Where the static-arrest e_d(f_s) rises up to full stick, the optimum is reported this far (relative) below it:
#: at full stick a damper at rest never slips (e_d = 0), so the supremum itself is not attained.
BELOW_FULL_STICK = 1e-9


#: Points of the scan of [f_s2, full stick) that decides, before any Brent search, that the stick-slip e_d falls
#: from its value at f_s2 (the edge optimum of Eq. A.9 and its generalization): the same number as the r ≥ 1 scan.
_EDGE_SCAN_POINTS = 16


def _falls_from_f_s2(e_lo: float, gamma: float, r: float, zeta: float, f_lo: float, top: float,
                     seed: list) -> bool:
    """Whether the static-arrest e_d falls from ``e_lo`` at f_s2: lower just above f_s2 (1e-6 of the range, where
    a bounded Brent search on a curve falling there converges to f_s2 in ~35 solves) and at every point of an
    even scan of the range, so that the maximum is e_lo at f_s2 for any curve that Brent would have refined (a
    curve rising again above e_lo between scan points, narrower than 1/16 of the range, is not told apart: Brent,
    started at the golden-section points, would not find such a peak either). 17 solves instead of ~35; the scan's
    Newton solves continued from the first one's root with their slips tested in one batch
    (:func:`~frictiondamper_ros.physics.closed_forms.continued_stick_slip_energies`), else one by one."""
    width = top - f_lo
    if not _static_energy(f_lo + 1e-6 * width, gamma, r, zeta, seed) < e_lo:
        return False
    grid = [f_lo + width * k / _EDGE_SCAN_POINTS for k in range(1, _EDGE_SCAN_POINTS)]
    if seed[0] is not None:
        energies = smd.continued_stick_slip_energies(grid, gamma, r, zeta, seed[0], e_lo)
        if energies is not None:
            return len(energies) == len(grid) and energies[-1] < e_lo
    return all(_static_energy(f_s, gamma, r, zeta, seed) < e_lo for f_s in grid)


def f_s2_optimum(gamma: float, r: float, zeta: float) -> tuple[float, float]:
    """(f_s2, e_d there) for 0 < r < 1: the optimum "closed form (f_s2, Eq. A.8 generalized)", where the
    stick-slip e_d falls from the end of continuous sliding (Eq. A.8 generalized, e_d of Eq. 34 with f_d = γ f_s2)."""
    f_s2 = smd.sliding_threshold(gamma, r, zeta)
    return f_s2, _sliding_edge_energy(gamma * f_s2, r, zeta)


def _stick_slip_optimum(gamma: float, r: float, zeta: float, f_lo: float, f_hi: float) -> BranchOptimum:
    """Maximum over [f_s2, full stick) of the static-arrest e_d (stick-slip), by bounded Brent search.

    ``f_lo`` is f_s2 (Eq. A.8 generalized) and ``f_hi`` full stick, √((1 − r²)² + (2ζr)²), which exceeds 1 for a
    damped damper near r = 1. For γ < 1 the stick-slip e_d stays positive up to full stick (the block breaks away
    at f_s but slips under γ f_s), so the maximum may lie at its edge.
    """
    # Both branches meet at f_s2, the end of the sliding range.
    e_lo = (moving_base.energy_at_sliding_threshold(gamma) if r == 0.0
            else _sliding_edge_energy(gamma * f_lo, r, zeta))
    seed: list = [None]
    width = f_hi - f_lo
    top = f_hi * (1.0 - BELOW_FULL_STICK)
    if _falls_from_f_s2(e_lo, gamma, r, zeta, f_lo, top, [None]):  # its own seed: Brent's path stays as it was
        method = "closed form (Eq. A.9)" if r == 0.0 else "closed form (f_s2, Eq. A.8 generalized)"
        return BranchOptimum(f_lo, e_lo, "stick-slip", method)
    result = minimize_scalar(
        lambda f: -_static_energy(f, gamma, r, zeta, seed),
        bounds=(f_lo + 1e-9 * width, top),
        method="bounded",
        options={"xatol": 1e-10 * max(1.0, f_hi)},
    )
    f_best, e_best = float(result.x), float(-result.fun)
    if top - f_best < 1e-3 * width:  # rising up to full stick (γ < 1): the edge itself, not Brent's last point
        e_top = _static_energy(top, gamma, r, zeta, seed)
        if e_top > e_best:
            f_best, e_best = top, e_top
    if e_lo >= e_best:
        method = "closed form (Eq. A.9)" if r == 0.0 else "closed form (f_s2, Eq. A.8 generalized)"
        return BranchOptimum(f_lo, e_lo, "stick-slip", method)
    return BranchOptimum(f_best, e_best, "stick-slip", "numerical (stick-slip)")


def _sliding_edge_optimum(gamma: float, r: float, zeta: float, full: float) -> BranchOptimum:
    """f_s2 ≥ full stick (γ < 1 with little damping, see :class:`FrictionOptimum`): a damper at rest slides continuously
    up to full stick.

    The sliding e_d(γ f_s) rises up to there (its own optimum lies beyond), so the maximum is its value just below
    full stick.
    """
    f_opt = full * (1.0 - BELOW_FULL_STICK)
    e_d = smd.sliding_solution(gamma * f_opt, r, zeta).e_d
    return BranchOptimum(f_opt, e_d, "sliding", "closed form (Eq. 34, just below full stick)")


def paper_range_optimum(gamma: float, r: float, zeta: float) -> FrictionOptimum:
    """r < 1: the static-arrest e_d(f_s) is continuous sliding below min(f_s2, full stick), stick-slip up to full
    stick, zero above. The sliding part peaks at Eq. (35) (unimodal in τ1, Eq. 34), the rest by Brent search."""
    so = smd.sliding_optimum(r, zeta)
    sliding_method = "closed form (Eqs. 23, 24)" if r == 0.0 else "closed form (Eq. 35)"
    f_s2 = moving_base.sliding_threshold(gamma) if r == 0.0 else smd.sliding_threshold(gamma, r, zeta)
    full = smd.full_stick_threshold(r, zeta)
    f_so = so.f_d / gamma
    if so.in_sliding and f_so < min(f_s2, full):
        return FrictionOptimum(gamma, r, zeta, f_so, so.e_d, "sliding", sliding_method)
    if f_s2 < full:
        design = _stick_slip_optimum(gamma, r, zeta, f_s2, full)
    else:
        design = _sliding_edge_optimum(gamma, r, zeta, full)
    if gamma == 1.0 or not so.in_sliding:
        return FrictionOptimum(gamma, r, zeta, design.friction_opt, design.e_d_max, design.regime, design.method)
    slide = BranchOptimum(f_so, so.e_d, "sliding", sliding_method + " with f_d = γ f_s")
    return FrictionOptimum(
        gamma, r, zeta, design.friction_opt, design.e_d_max, design.regime, design.method, ambiguous=True,
        sliding_branch=slide, stick_slip_branch=design, design_branch="stick-slip",
    )
