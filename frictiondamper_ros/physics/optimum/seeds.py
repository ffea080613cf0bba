"""Exact r ≥ 1 optima of one damper (γ, ζ) precomputed over the frequency ratios its band allows: the starting points
of :func:`~frictiondamper_ros.physics.optimum.beyond_paper_range.tracked_optimum` for a cold window (the first
window of a new squeal), which otherwise pays a global optimum search (3 to over 100 ms).

The non-dimensional optimum depends on (γ, r, ζ) only, not on the amplitude or the normal force, so one damper
needs one curve over r. Its nodes are the global search's own results
(:func:`~frictiondamper_ros.physics.optimum.search_optimal_friction`) on a geometric grid of r, close enough that
every r of the range lies within ``tracked_optimum``'s step of a node.

A stick-slip node also carries the curvature of e_d(f_s) at its maximum
(:func:`~frictiondamper_ros.physics.optimum.beyond_paper_range.with_curvature`), the first Newton step of the
tracking from it; a continuous-sliding node (γ < 1) the orbit just under full stick that the tracking compares it
with (:func:`~frictiondamper_ros.physics.optimum.beyond_paper_range.with_edge_seed`).

Error bound: none is introduced. A node is never returned as the optimum at another r; it is only the previous
optimum that ``tracked_optimum`` continues from, with the same local refinement and confirmation from rest as
along a sweep (checked against the search in test_physics_tracking.py), and where it declines (a change of kind,
a maximum outside its bracket, r > ``FAST_MAX_RATIO``) the caller searches afresh, as without seeds.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

from frictiondamper_ros.errors import NUMERIC_FAILURES, ComputationError
from frictiondamper_ros.physics import closed_forms as smd
from frictiondamper_ros.physics.optimum.beyond_paper_range import (
    FAST_MAX_RATIO,
    TRACKING_MAX_STEP,
    with_curvature,
    with_edge_seed,
)
from frictiondamper_ros.physics.optimum.maximum_dissipation import search_optimal_friction
from frictiondamper_ros.physics.optimum.paper_range import FrictionOptimum

__all__ = ["NODE_RATIO", "OptimumSeeds", "optimum_seeds"]

#: Ratio of consecutive nodes in r: every r of the range lies within ~1 % (half a node step, relative) of a node,
#: inside ``TRACKING_MAX_STEP`` (2 %), and the tracked maximum's local bracket stays narrow (it scales with the step).
NODE_RATIO = 1.0 + TRACKING_MAX_STEP


@dataclass(frozen=True)
class OptimumSeeds:
    """Exact optima of a damper (γ, ζ) at geometrically spaced r in [1, ``FAST_MAX_RATIO``] (ascending ``nodes``;
    empty when the damper's band has no r there)."""

    gamma: float
    zeta: float
    nodes: tuple[FrictionOptimum, ...] = ()

    def nearest(self, r: float) -> FrictionOptimum | None:
        """The node closest to r in relative terms, if within ``TRACKING_MAX_STEP`` of it, else None."""
        ratios = [node.r for node in self.nodes]
        k = bisect.bisect_left(ratios, r)
        near = [self.nodes[i] for i in (k - 1, k) if 0 <= i < len(self.nodes)]
        if not near:
            return None
        best = min(near, key=lambda node: abs(math.log(r / node.r)))
        return best if abs(r - best.r) <= TRACKING_MAX_STEP * best.r else None


def optimum_seeds(gamma: float, zeta: float, r_low: float, r_high: float) -> OptimumSeeds:
    """The optima of (γ, ζ) at r = max(1, r_low) × ``NODE_RATIO``^k up to min(r_high, ``FAST_MAX_RATIO``) (the last
    node at or just past it, so that r_high is covered), each by the global search: 0.1 to a few seconds per damper
    on this machine (up to ~70 nodes: a 2000 Hz ring under a 400 Hz band edge), measured by
    ``benchmarks/bench_model.py --worst``."""
    low = max(r_low, smd.PAPER_MAX_RATIO)
    high = min(r_high, FAST_MAX_RATIO)
    if not (math.isfinite(low) and math.isfinite(high)) or low > high:
        return OptimumSeeds(gamma, zeta)
    count = math.ceil(math.log(high / low) / math.log(NODE_RATIO) - 1e-12) + 1
    nodes = []
    for r in dict.fromkeys(min(low * NODE_RATIO**k, FAST_MAX_RATIO) for k in range(count)):
        try:
            nodes.append(with_edge_seed(with_curvature(search_optimal_friction(gamma, r, zeta))))
        except (*NUMERIC_FAILURES, ComputationError):  # no node there: a window at that r searches, as before
            continue
    return OptimumSeeds(gamma, zeta, tuple(nodes))
