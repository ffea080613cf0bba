"""Two masses with external force excitation (Fig. 6, Eq. 25 of López et al. 2004).

A wheel of mass M driven by F sin ω0t carries a damper block of mass m coupled by Coulomb friction F_r. The relative
motion u = x1 − x2 obeys μ ü = μ (F/M) sin ω0t − F_r sign(u̇) with the reduced mass μ = Mm/(M + m): the mass on a
moving base of Sec. 3 with block mass μ and base acceleration amplitude F/M (errata box). Hence, with X0 = F/(M ω0²),

    f_r = F_r / (μ F/M) = F_r (M + m) / (F m),      e_d = E_d / (μ ω0² X0²) = E_d ω0² M (M + m) / (m F²),

and the maximum dissipation per cycle is Eq. (25): E_d,max = (4/π) F² / (ω0² M) / (1 + M/m).

All quantities in SI units: masses [kg], forces [N], angular frequency ω0 [rad/s], energy [J].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from frictiondamper_ros.physics.closed_forms import moving_base
from frictiondamper_ros.physics.dimensional.damper import require_si

__all__ = ["TwoMassPrediction", "predict_two_mass", "reduced_mass"]


def _positive(name: str, value: float, unit: str) -> float:
    return require_si(name, value, 0.0, math.inf, unit)


def reduced_mass(wheel_mass: float, damper_mass: float) -> float:
    """μ = M m / (M + m) [kg], the mass of the equivalent block on a moving base."""
    big = _positive("wheel_mass", wheel_mass, "kg")
    small = _positive("damper_mass", damper_mass, "kg")
    return big * small / (big + small)


@dataclass(frozen=True)
class TwoMassPrediction:
    """Steady-state dissipation of the two-mass system of Fig. 6.

    Attributes
    ----------
    f_r : float
        Normalized friction F_r (M + m) / (F m).
    e_d : float
        Normalized energy per cycle (Eqs. 20, 22 with the substitution).
    regime : str
        "sliding", "stick-slip" or "stuck".
    energy_per_cycle : float
        Dissipated energy per excitation cycle [J].
    optimal_friction_force : float
        F_r of maximum dissipation, (√2/π) F m / (M + m) [N] (Eq. 23 with the substitution).
    max_energy_per_cycle : float
        Eq. (25) [J].
    sliding_onset_friction_force : float
        F_r below which the block slides continuously, 0.5370 F m / (M + m) [N] (Eq. 8).
    full_stick_friction_force : float
        F_r at and above which the masses move together, F m / (M + m) [N].
    """

    f_r: float
    e_d: float
    regime: str
    energy_per_cycle: float
    optimal_friction_force: float
    max_energy_per_cycle: float
    sliding_onset_friction_force: float
    full_stick_friction_force: float


def predict_two_mass(
    wheel_mass: float,
    damper_mass: float,
    force_amplitude: float,
    angular_frequency: float,
    friction_force: float,
) -> TwoMassPrediction:
    """Dissipation of the wheel/damper pair of Fig. 6 by the reduced-mass substitution of Sec. 3 (Eq. 25).

    Parameters
    ----------
    wheel_mass : float
        M [kg].
    damper_mass : float
        m [kg].
    force_amplitude : float
        F of the excitation F sin ω0t on the wheel [N].
    angular_frequency : float
        ω0 [rad/s].
    friction_force : float
        Coulomb friction force F_r between the masses [N].
    """
    mu = reduced_mass(wheel_mass, damper_mass)
    force = _positive("force_amplitude", force_amplitude, "N")
    omega = _positive("angular_frequency", angular_frequency, "rad/s")
    friction = _positive("friction_force", friction_force, "N")
    base_acceleration = force / wheel_mass  # F/M [m/s²]
    x0 = base_acceleration / omega**2  # equivalent base displacement amplitude [m]
    scale_force = mu * base_acceleration  # = F m / (M + m) [N]
    scale_energy = mu * omega**2 * x0**2  # = m F² / (M (M + m) ω0²) [J]
    f_r = friction / scale_force
    if f_r >= 1.0:
        regime, e_d = "stuck", 0.0
    else:
        regime = "sliding" if f_r < moving_base.FRICTION_THRESHOLD else "stick-slip"
        e_d = moving_base.energy(f_r)
    # Eq. (25): E_d,max = (4/π) F² / (ω0² M) / (1 + M/m)
    e_max = moving_base.MAX_ENERGY * force**2 / (omega**2 * wheel_mass) / (1.0 + wheel_mass / damper_mass)
    return TwoMassPrediction(
        f_r=f_r,
        e_d=e_d,
        regime=regime,
        energy_per_cycle=e_d * scale_energy,
        optimal_friction_force=moving_base.OPTIMUM_FRICTION * scale_force,
        max_energy_per_cycle=e_max,
        sliding_onset_friction_force=moving_base.FRICTION_THRESHOLD * scale_force,
        full_stick_friction_force=scale_force,
    )
