"""The damper's steady state at one operating point (non-dimensional): :func:`solve_steady_state` → :class:`Evaluation`.

Regime (stuck, stick-slip, sliding, or the "uncertain" band of Appendix A with both branches), e_d, switching
instants, thresholds and Floquet multipliers, from the closed forms where they hold (:mod:`..closed_forms`) and the
exact simulator's shooting elsewhere (:mod:`..simulation`).

- :mod:`.solver`: :func:`solve_steady_state`, which picks the method, and :func:`continued_energy` (a nearby
  point's e_d continued from an evaluation's orbit);
- :mod:`.evaluation`: its result, :class:`Evaluation`, and the constructors of each regime;
- :mod:`.regimes`: the thresholds between regimes (:func:`regime_boundaries`), numerically for r ≥ 1;
- :mod:`.lockup`: r ≥ 1 stick-slip orbits reached from rest (two or more lock-ups per period).
"""

from frictiondamper_ros.physics.steady_state.evaluation import REGIMES, Evaluation, orbit_segments
from frictiondamper_ros.physics.steady_state.regimes import (
    RegimeBoundaries,
    RegimeThresholds,
    regime_boundaries,
    regime_thresholds,
)
from frictiondamper_ros.physics.steady_state.solver import continued_energy, solve_steady_state

__all__ = [
    "REGIMES",
    "Evaluation",
    "RegimeBoundaries",
    "RegimeThresholds",
    "continued_energy",
    "orbit_segments",
    "regime_boundaries",
    "regime_thresholds",
    "solve_steady_state",
]
