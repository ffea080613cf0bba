"""Physics core: the friction-damper paper in closed form and an exact simulator. No ROS import.

López, Busturia & Nijmeijer, "Energy dissipation of a friction damper", J. Sound Vib. 278 (2004) 539–561.

Subpackages, each with its public API in ``__all__`` (top to bottom: each imports only those below it, checked by
``lint-imports``; docs/architecture.md):

- :mod:`.coupled`: the wheel as a mode of its own with the ring acting back on it: does a normal force stop the
  squeal (SI units)?
- :mod:`.dimensional`: the damper in SI units, :class:`Damper`, :class:`Excitation`, :func:`predict` →
  :class:`DamperPrediction`, :func:`optimal` → :class:`DamperOptimum`; the two-mass system of Fig. 6 / Eq. (25).
- :mod:`.optimum`: :func:`optimal_friction` (γ, r, ζ → :class:`FrictionOptimum`), the friction of maximum
  dissipation, Eqs. (23), (35)–(37), (A.9), searched numerically for r ≥ 1.
- :mod:`.steady_state`: :func:`solve_steady_state` (:class:`OperatingPoint` → :class:`Evaluation`): regime (stuck,
  stick-slip, sliding, or the "uncertain" band of Appendix A with both branches), e_d, switching instants,
  thresholds (:func:`regime_boundaries`), Floquet multipliers; closed forms where they hold, shooting elsewhere.
- :mod:`.closed_forms` | :mod:`.simulation`: the paper's closed forms (the moving base of Secs. 2–3, the
  spring-mass-damper of Sec. 4 / App. B) and, independent of them, the exact event-driven simulator
  (:func:`simulate_motion`, :func:`periodic_orbit`, Floquet analysis) they are checked against.
- :mod:`.kernel` | :mod:`.parameters`: every phase formula once; the non-dimensional operating point (f_s, γ, r, ζ)
  and input validation.

The brute-force ``solve_ivp`` baseline used by the tests and benchmarks is ``test/reference.py``, not part of the
package.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from frictiondamper_ros.lazy_api import lazy_api

#: Each name of the top-level API -> the subpackage that defines it. Loaded on first use (PEP 562), so that
#: ``import frictiondamper_ros.physics.parameters`` (the CLI's argument checks) does not load scipy.optimize.
_API = {
    "BranchOptimum": "optimum",
    "Damper": "dimensional",
    "DamperOptimum": "dimensional",
    "DamperPrediction": "dimensional",
    "Evaluation": "steady_state",
    "Excitation": "dimensional",
    "FrictionOptimum": "optimum",
    "OperatingPoint": "parameters",
    "PeriodicOrbit": "simulation",
    "RegimeBoundaries": "steady_state",
    "Trajectory": "simulation",
    "TwoMassPrediction": "dimensional",
    "optimal": "dimensional",
    "optimal_friction": "optimum",
    "periodic_orbit": "simulation",
    "predict": "dimensional",
    "predict_two_mass": "dimensional",
    "regime_boundaries": "steady_state",
    "simulate_motion": "simulation",
    "solve_steady_state": "steady_state",
}

if TYPE_CHECKING:
    from frictiondamper_ros.physics.dimensional import (
        Damper,
        DamperOptimum,
        DamperPrediction,
        Excitation,
        TwoMassPrediction,
        optimal,
        predict,
        predict_two_mass,
    )
    from frictiondamper_ros.physics.optimum import BranchOptimum, FrictionOptimum, optimal_friction
    from frictiondamper_ros.physics.parameters import OperatingPoint
    from frictiondamper_ros.physics.simulation import PeriodicOrbit, Trajectory, periodic_orbit, simulate_motion
    from frictiondamper_ros.physics.steady_state import (
        Evaluation,
        RegimeBoundaries,
        regime_boundaries,
        solve_steady_state,
    )


__getattr__, __dir__ = lazy_api(__name__, _API)


__all__ = [
    "BranchOptimum",
    "Damper",
    "DamperOptimum",
    "DamperPrediction",
    "Evaluation",
    "Excitation",
    "FrictionOptimum",
    "OperatingPoint",
    "PeriodicOrbit",
    "RegimeBoundaries",
    "Trajectory",
    "TwoMassPrediction",
    "optimal",
    "optimal_friction",
    "periodic_orbit",
    "predict",
    "predict_two_mass",
    "regime_boundaries",
    "simulate_motion",
    "solve_steady_state",
]
