"""The damper in SI units (kilograms, hertz, newtons, metres, watts) over the non-dimensional model.

- :mod:`.damper`: :class:`Damper` and :class:`Excitation` (a ring damper on a wheel vibrating at the squeal
  frequency), :func:`predict` → :class:`DamperPrediction` (with :func:`predict_with_uncertainty` its first-order
  uncertainty), :func:`optimal` → :class:`DamperOptimum`;
- :mod:`.two_mass`: the two-mass system of Fig. 6 / Eq. (25), :func:`predict_two_mass`.
"""

from frictiondamper_ros.physics.dimensional.damper import (
    Damper,
    DamperOptimum,
    DamperPrediction,
    Excitation,
    PredictionUncertainty,
    damper_optimum_seeds,
    optimal,
    predict,
    predict_with_uncertainty,
    require_si,
)
from frictiondamper_ros.physics.dimensional.two_mass import TwoMassPrediction, predict_two_mass, reduced_mass

__all__ = [
    "Damper",
    "DamperOptimum",
    "DamperPrediction",
    "Excitation",
    "PredictionUncertainty",
    "TwoMassPrediction",
    "damper_optimum_seeds",
    "optimal",
    "predict",
    "predict_two_mass",
    "predict_with_uncertainty",
    "reduced_mass",
    "require_si",
]
