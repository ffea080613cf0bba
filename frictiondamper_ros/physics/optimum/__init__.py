"""The friction of maximum dissipation (non-dimensional): :func:`optimal_friction` (γ, r, ζ) → :class:`FrictionOptimum`.

- :mod:`.maximum_dissipation`: :func:`optimal_friction`, validated and cached per (γ, r, ζ), which picks
  :mod:`.paper_range` (r < 1: the closed forms of Eqs. 23, 24, 35–37 and A.9 where the optimum lies in continuous
  sliding, Brent on the stick-slip closed form elsewhere) or :mod:`.beyond_paper_range` (r ≥ 1: searches on the
  steady state reached from rest, :mod:`..steady_state`);
- :mod:`.seeds`: a damper's exact r ≥ 1 optima over its band, the starting points of ``tracked_optimum`` for a cold
  window.
"""

from frictiondamper_ros.physics.optimum.maximum_dissipation import optimal_friction, search_optimal_friction
from frictiondamper_ros.physics.optimum.paper_range import BranchOptimum, FrictionOptimum

__all__ = ["BranchOptimum", "FrictionOptimum", "optimal_friction", "search_optimal_friction"]
