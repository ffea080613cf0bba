"""The paper's closed forms (non-dimensional, López, Busturia & Nijmeijer 2004): the spring-mass-damper on a moving
base.

This package's names are the spring-mass-damper of Sec. 4 and Appendix B (any r ≥ 0, checked where they are
returned): :mod:`.sliding` (half-cycle constants B, C, the regime thresholds, continuous sliding and its optimum,
Eqs. 31–38, A.8), :mod:`.stick_slip` (the stick-slip orbit by Newton on Eqs. 26–30, f_s1 of Eq. A.5) and
:mod:`.energy_gradient` (∂e_d/∂f_s, ∂e_d/∂r for uncertainty propagation). Its r = 0 limit, the mass on a moving base
of Secs. 2–3 (Eqs. 1–24, A.1–A.10), is the module :mod:`.moving_base`, whose functions share names with these
(``sliding_threshold``, ``stick_slip_threshold``, …) and are reached as ``closed_forms.moving_base.<name>``.
"""

from frictiondamper_ros.physics.closed_forms import moving_base
from frictiondamper_ros.physics.closed_forms.energy_gradient import (
    half_cycle_constants_slope,
    sliding_energy_gradient,
    stick_slip_energy_gradient,
)
from frictiondamper_ros.physics.closed_forms.sliding import (
    PAPER_MAX_RATIO,
    B,
    C,
    ClosedFormError,
    SlidingOptimum,
    SlidingSolution,
    friction_threshold,
    full_stick_threshold,
    optimum_angle,
    propagator,
    sliding_energy_from_angle,
    sliding_optimum,
    sliding_solution,
    sliding_threshold,
    undamped_max_energy,
    undamped_optimum_friction,
)
from frictiondamper_ros.physics.closed_forms.stick_slip import (
    StickSlipSolution,
    continued_stick_slip_energies,
    stick_slip_solution,
    stick_slip_threshold,
)

__all__ = [
    "PAPER_MAX_RATIO",
    "B",
    "C",
    "ClosedFormError",
    "SlidingOptimum",
    "SlidingSolution",
    "StickSlipSolution",
    "continued_stick_slip_energies",
    "friction_threshold",
    "full_stick_threshold",
    "half_cycle_constants_slope",
    "moving_base",
    "optimum_angle",
    "propagator",
    "sliding_energy_from_angle",
    "sliding_energy_gradient",
    "sliding_optimum",
    "sliding_solution",
    "sliding_threshold",
    "stick_slip_energy_gradient",
    "stick_slip_solution",
    "stick_slip_threshold",
    "undamped_max_energy",
    "undamped_optimum_friction",
]
