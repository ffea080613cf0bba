"""Physics core: the friction-damper paper in closed form and an exact simulator. No ROS import.

López, Busturia & Nijmeijer, "Energy dissipation of a friction damper", J. Sound Vib. 278 (2004) 539–561.

Non-dimensional core (the paper's symbols f_s, γ, r, ζ, e_d; see :mod:`.parameters`):

- :func:`evaluate` (:class:`OperatingPoint` → :class:`Evaluation`): regime (stuck, stick-slip, sliding, or the
  "uncertain" band of Appendix A with both branches), e_d, switching instants, thresholds, Floquet multipliers.
  Closed forms where they hold (:mod:`.moving_base` Secs. 2–3, :mod:`.spring_mass_damper` Sec. 4 / App. B),
  shooting on the exact simulator elsewhere.
- :func:`optimum` (γ, r, ζ → :class:`Optimum`): friction of maximum dissipation, Eqs. (23), (35)–(37), (A.9);
  :func:`regime_boundaries`: onset of sliding and of full stick (numerically for r ≥ 1).
- :mod:`.simulator` (:func:`simulate`, :func:`periodic_orbit`), :mod:`.floquet`: the exact event-driven simulator,
  shooting and monodromy matrices; :mod:`.reference`: brute-force solve_ivp baseline for tests and benchmarks.
- :mod:`.two_mass`: the two-mass system of Fig. 6 / Eq. (25).
- Layout: :mod:`.kernel` (every formula once) under :mod:`.steady_state` (``evaluate``), :mod:`.evaluation`
  (its result), :mod:`.regimes` (thresholds), :mod:`.lockup` (r ≥ 1 orbits from rest), :mod:`.friction_optimum`
  (``optimum``) over :mod:`.paper_optimum` (r < 1) and :mod:`.beyond_paper_optimum` (r ≥ 1).

Dimensional layer (SI units): :class:`Damper`, :class:`Excitation`, :func:`predict` → :class:`DamperPrediction`,
:func:`optimal` → :class:`DamperOptimum`.
"""

from frictiondamper_ros.physics.dimensional import (
    Damper,
    DamperOptimum,
    DamperPrediction,
    Excitation,
    optimal,
    predict,
)
from frictiondamper_ros.physics.evaluation import Evaluation
from frictiondamper_ros.physics.friction_optimum import optimum
from frictiondamper_ros.physics.paper_optimum import BranchOptimum, Optimum
from frictiondamper_ros.physics.parameters import OperatingPoint
from frictiondamper_ros.physics.periodic_orbits import PeriodicOrbit, periodic_orbit
from frictiondamper_ros.physics.regimes import RegimeBoundaries, regime_boundaries
from frictiondamper_ros.physics.simulator import Trajectory, simulate
from frictiondamper_ros.physics.steady_state import evaluate
from frictiondamper_ros.physics.two_mass import TwoMassPrediction, predict_two_mass

__all__ = [
    "BranchOptimum",
    "Damper",
    "DamperOptimum",
    "DamperPrediction",
    "Evaluation",
    "Excitation",
    "OperatingPoint",
    "Optimum",
    "PeriodicOrbit",
    "RegimeBoundaries",
    "Trajectory",
    "TwoMassPrediction",
    "evaluate",
    "optimal",
    "optimum",
    "periodic_orbit",
    "predict",
    "predict_two_mass",
    "regime_boundaries",
    "simulate",
]
