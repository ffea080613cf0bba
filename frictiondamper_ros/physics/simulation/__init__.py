"""The exact simulator of the friction damper (non-dimensional, López, Busturia & Nijmeijer 2004), no closed forms.

- :func:`simulate_motion` → :class:`Trajectory` (:mod:`.trajectory`): the motion from any initial state, over the
  event-driven, piecewise-analytic propagation of :mod:`.events` (:func:`one_period_map` its stroboscopic map);
- :func:`periodic_orbit` → :class:`PeriodicOrbit` (:mod:`.periodic_orbits`): the periodic steady state by Newton
  shooting on that map, from rest or from a guess;
- :func:`floquet_multipliers`, :func:`monodromy_matrix` (:mod:`.floquet`): stability from the switching instants
  and the saltation matrices of Appendix B.

The phase solutions and saltation matrices are :mod:`..kernel`'s; this package is what the closed forms are checked
against.
"""

from frictiondamper_ros.physics.simulation.events import (
    ARREST_RULES,
    ZERO_VELOCITY,
    ArrestRule,
    one_period_map,
    segment_energy,
)
from frictiondamper_ros.physics.simulation.floquet import floquet_multipliers, monodromy_matrix
from frictiondamper_ros.physics.simulation.periodic_orbits import (
    PeriodicOrbit,
    PeriodicOrbitNotFoundError,
    periodic_orbit,
    stuck_force_amplitude,
)
from frictiondamper_ros.physics.simulation.trajectory import Trajectory, simulate_motion

__all__ = [
    "ARREST_RULES",
    "ZERO_VELOCITY",
    "ArrestRule",
    "PeriodicOrbit",
    "PeriodicOrbitNotFoundError",
    "Trajectory",
    "floquet_multipliers",
    "monodromy_matrix",
    "one_period_map",
    "periodic_orbit",
    "segment_energy",
    "simulate_motion",
    "stuck_force_amplitude",
]
