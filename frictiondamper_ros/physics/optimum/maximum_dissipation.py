"""The friction of maximum dissipation of a damper (γ, r, ζ): :func:`optimal_friction`, cached per (γ, r, ζ).

The search itself is :func:`.paper_range.paper_range_optimum` for r < 1 (closed forms, Eqs. 23, 24, 35–37, A.9)
and :func:`.beyond_paper_range.beyond_paper_optimum` for r ≥ 1.
"""

from __future__ import annotations

import functools
import math

from frictiondamper_ros.physics import closed_forms as smd
from frictiondamper_ros.physics.optimum.beyond_paper_range import beyond_paper_optimum
from frictiondamper_ros.physics.optimum.paper_range import FrictionOptimum, paper_range_optimum
from frictiondamper_ros.physics.parameters import require_in_range

__all__ = ["optimal_friction", "search_optimal_friction"]


def search_optimal_friction(gamma: float, r: float, zeta: float) -> FrictionOptimum:
    """:func:`optimal_friction` without its argument checks and cache (the search itself, for benchmarks and tests)."""
    if r >= smd.PAPER_MAX_RATIO:
        return beyond_paper_optimum(gamma, r, zeta)
    return paper_range_optimum(gamma, r, zeta)


_optimum_cached = functools.lru_cache(maxsize=4096)(search_optimal_friction)


def optimal_friction(gamma: float = 1.0, r: float = 0.0, zeta: float = 0.0) -> FrictionOptimum:
    """Normalized friction of maximum dissipation and the maximum, for a damper (γ, r, ζ).

    The maximum over f_s of the static-arrest e_d of a damper starting at rest (the top-level e_d of
    :func:`~frictiondamper_ros.physics.steady_state.solve_steady_state`): continuous sliding below min(f_s2, full
    stick), stick-slip from f_s2 up to full stick √((1 − r²)² + (2ζr)²) (which exceeds 1 for a damped damper near r =
    1), zero above. Closed form where the optimum lies in continuous sliding: Eqs. (23), (24) at r = 0, (35) into (32),
    (34) for r < 1 (Eqs. 36, 37 at ζ = 0), with f_d = γ f_s. Numerical where it does not: a bounded Brent search over
    the closed-form stick-slip solutions (ζ ≳ 0.5 near r = 1, Figs. 7, 8; γ < 2/π, Eq. A.10, where for r = 0 the
    stick-slip branch peaks at f_s2 with e_d of Eq. A.9).

    For r ≥ 1 (beyond the paper) a scan of (0, full stick) and a bounded Brent refinement on continuous sliding in
    closed form where it holds and on the symmetric two-lock-up stick-slip orbit (Newton on Eqs. 27–30, continued
    from the static limit of sliding), with the simulator's shooting from rest wherever that orbit is not found;
    the result, if on the stick-slip closed form, is confirmed from rest (the transient from rest reaches that
    orbit, else shooting from rest; a millisecond or a few in all). Where the confirmation fails, and for r > 4
    where other orbits with more lock-ups coexist, the same scan and refinement on the steady state from rest at
    every point (closed forms after a short transient where the transient reaches the symmetric orbit, shooting
    elsewhere: a few milliseconds, tens where the optimum lies among multi-lock-up orbits). Cached per (γ, r, ζ).

    Parameters
    ----------
    gamma : float
        μd / μs in (0, 1].
    r : float
        Frequency ratio ωn/ω0 ≥ 0.
    zeta : float
        Damping ratio in [0, 1).
    """
    gamma = require_in_range("gamma", gamma, 0.0, 1.0, low_inclusive=False)
    r = require_in_range("ratio", r, 0.0, math.inf)
    zeta = require_in_range("damping_ratio", zeta, 0.0, 1.0, high_inclusive=False)
    return _optimum_cached(gamma, r, zeta)
