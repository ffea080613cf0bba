"""SI layer over the non-dimensional model: a ring damper on a vibrating wheel, in kilograms, hertz and newtons.

Mapping to the paper's symbols (López et al. 2004, Eq. A.1 and Sec. 4), with ω0 = 2π·frequency and
ωn = 2π·natural_frequency:

    f_s = μs N / (m ω0² X0),   γ = μd / μs,   r = ωn / ω0,   ζ = damping_ratio,   E = e_d m ω0² X0²,   P = E f.

The wheel is an ideal vibration source (Sec. 1): the excitation is the wheel's displacement amplitude X0 [m] at the
damper, at the squeal frequency f [Hz].
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from frictiondamper_ros.physics.model import Evaluation, Optimum, evaluate, optimum
from frictiondamper_ros.physics.parameters import OperatingPoint, require_in_range

__all__ = ["Damper", "DamperOptimum", "DamperPrediction", "Excitation", "optimal", "predict", "require_si"]


def require_si(
    name: str,
    value: float,
    low: float,
    high: float,
    unit: str = "",
    *,
    low_inclusive: bool = False,
    high_inclusive: bool = False,
) -> float:
    """:func:`~frictiondamper_ros.physics.parameters.require_in_range` with open bounds by default and a unit."""
    return require_in_range(name, value, low, high, low_inclusive=low_inclusive, high_inclusive=high_inclusive,
                            unit=unit)


@dataclass(frozen=True)
class Damper:
    """A ring (friction) damper, one mode of it, in SI units.

    Parameters
    ----------
    mass : float
        Modal mass m of the damper [kg], in (0, inf).
    natural_frequency : float
        Natural frequency ωn/2π of the damper mode [Hz], in [0, inf) (0: a free mass, Sec. 3).
    damping_ratio : float
        Internal damping ratio ζ [-], in [0, 1).
    static_friction_coefficient : float
        μs [-], in (0, inf).
    dynamic_friction_coefficient : float, optional
        μd [-], in (0, μs]; defaults to μs (classical Coulomb friction, γ = 1).
    """

    mass: float
    natural_frequency: float
    damping_ratio: float
    static_friction_coefficient: float
    dynamic_friction_coefficient: float | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "mass", require_si("mass", self.mass, 0.0, math.inf, "kg"))
        set_(self, "natural_frequency", require_si("natural_frequency", self.natural_frequency, 0.0, math.inf, "Hz",
                                                   low_inclusive=True))
        set_(self, "damping_ratio", require_si("damping_ratio", self.damping_ratio, 0.0, 1.0, low_inclusive=True))
        mu_s = require_si("static_friction_coefficient", self.static_friction_coefficient, 0.0, math.inf)
        set_(self, "static_friction_coefficient", mu_s)
        if self.dynamic_friction_coefficient is None:
            mu_d = mu_s
        else:
            mu_d = require_si("dynamic_friction_coefficient", self.dynamic_friction_coefficient, 0.0, math.inf)
            if mu_d > mu_s:
                raise ValueError(
                    f"dynamic_friction_coefficient must not exceed static_friction_coefficient "
                    f"(gamma = mu_d / mu_s in (0, 1]), got {mu_d!r} > {mu_s!r}"
                )
        set_(self, "dynamic_friction_coefficient", mu_d)

    @property
    def gamma(self) -> float:
        """γ = μd / μs, Eq. (A.1)."""
        return self.dynamic_friction_coefficient / self.static_friction_coefficient


@dataclass(frozen=True)
class Excitation:
    """Harmonic vibration of the wheel at the damper: x0(t) = X0 sin(2π f t).

    Parameters
    ----------
    frequency : float
        f = ω0/2π [Hz], in (0, inf).
    displacement_amplitude : float
        X0 [m], in (0, inf).
    """

    frequency: float
    displacement_amplitude: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "frequency", require_si("frequency", self.frequency, 0.0, math.inf, "Hz"))
        object.__setattr__(self, "displacement_amplitude",
                           require_si("displacement_amplitude", self.displacement_amplitude, 0.0, math.inf, "m"))

    @classmethod
    def from_velocity_amplitude(cls, frequency: float, velocity_amplitude: float) -> Excitation:
        """From the velocity amplitude V [m/s]: X0 = V / ω0."""
        f = require_si("frequency", frequency, 0.0, math.inf, "Hz")
        v = require_si("velocity_amplitude", velocity_amplitude, 0.0, math.inf, "m/s")
        return cls(f, v / (2.0 * math.pi * f))

    @classmethod
    def from_acceleration_amplitude(cls, frequency: float, acceleration_amplitude: float) -> Excitation:
        """From the acceleration amplitude A [m/s²]: X0 = A / ω0²."""
        f = require_si("frequency", frequency, 0.0, math.inf, "Hz")
        a = require_si("acceleration_amplitude", acceleration_amplitude, 0.0, math.inf, "m/s^2")
        return cls(f, a / (2.0 * math.pi * f) ** 2)

    @property
    def angular_frequency(self) -> float:
        """ω0 = 2π f [rad/s]."""
        return 2.0 * math.pi * self.frequency

    @property
    def velocity_amplitude(self) -> float:
        """ω0 X0 [m/s]."""
        return self.angular_frequency * self.displacement_amplitude

    @property
    def acceleration_amplitude(self) -> float:
        """ω0² X0 [m/s²]."""
        return self.angular_frequency**2 * self.displacement_amplitude


def _scales(damper: Damper, excitation: Excitation) -> tuple[float, float, float, float]:
    """(normal-force scale m ω0² X0 / μs [N], energy scale m ω0² X0² [J], r, frequency [Hz])."""
    omega0 = excitation.angular_frequency
    inertial = damper.mass * omega0**2 * excitation.displacement_amplitude
    scale_n = inertial / damper.static_friction_coefficient
    scale_e = inertial * excitation.displacement_amplitude
    r = damper.natural_frequency / excitation.frequency
    if not (math.isfinite(scale_n) and scale_n > 0.0 and math.isfinite(scale_e) and scale_e > 0.0
            and math.isfinite(r)):
        raise ValueError("damper and excitation give a degenerate scale (m ω0² X0 must be finite and > 0)")
    return scale_n, scale_e, r, excitation.frequency


@dataclass(frozen=True)
class DamperOptimum:
    """Normal force of maximum dissipation for a damper and an excitation (no normal force needed).

    Attributes
    ----------
    optimal_normal_force : float
        [N]; the conservative design value when ``ambiguous`` (see :class:`~.model.Optimum`).
    max_energy_per_cycle : float
        [J] at the optimal normal force.
    max_power : float
        [W] = max_energy_per_cycle × frequency.
    regime : str
        Regime at the optimum.
    method : str
        How the optimum was found (closed form or numerical).
    ambiguous : bool
        γ < 1 with the sliding optimum in the uncertain band: see the branch fields.
    sliding_branch_normal_force, sliding_branch_max_power : float or None
        Optimum of the continuous-sliding branch (dynamic arrest) when ambiguous [N], [W].
    nondimensional : Optimum
        The non-dimensional result (f_s, e_d).
    """

    optimal_normal_force: float
    max_energy_per_cycle: float
    max_power: float
    regime: str
    method: str
    ambiguous: bool
    sliding_branch_normal_force: float | None
    sliding_branch_max_power: float | None
    nondimensional: Optimum


def optimal(damper: Damper, excitation: Excitation) -> DamperOptimum:
    """Optimal normal force and maximum dissipation for the damper under the excitation (Eqs. 23–25, 35–37)."""
    scale_n, scale_e, r, frequency = _scales(damper, excitation)
    opt = optimum(damper.gamma, r, damper.damping_ratio)
    slide = opt.sliding_branch
    return DamperOptimum(
        optimal_normal_force=opt.friction_opt * scale_n,
        max_energy_per_cycle=opt.e_d_max * scale_e,
        max_power=opt.e_d_max * scale_e * frequency,
        regime=opt.regime,
        method=opt.method,
        ambiguous=opt.ambiguous,
        sliding_branch_normal_force=None if slide is None else slide.friction_opt * scale_n,
        sliding_branch_max_power=None if slide is None else slide.e_d_max * scale_e * frequency,
        nondimensional=opt,
    )


@dataclass(frozen=True, eq=False)
class DamperPrediction:
    """Dissipation of a damper pressed with a normal force against a vibrating wheel (SI units).

    Attributes
    ----------
    regime : str
        "stuck", "stick-slip", "sliding" or "uncertain" (see :mod:`.model`).
    energy_per_cycle : float
        Energy dissipated per vibration cycle [J] (the stick-slip branch's when uncertain: the lower value).
    power : float
        Dissipated power [W] = energy_per_cycle × frequency.
    optimal_normal_force : float
        Normal force of maximum dissipation [N] (conservative design value when the optimum is ambiguous).
    max_energy_per_cycle, max_power : float
        At the optimal normal force [J], [W].
    sliding_onset_normal_force : float or None
        Below this normal force the damper slides continuously [N] (Eq. 8 / 38 / A.8); None for
        natural_frequency ≥ frequency (no closed form).
    full_stick_normal_force : float
        At and above this normal force a damper at rest never slips [N].
    sliding_energy_per_cycle, sliding_power : float or None
        When uncertain: the continuous-sliding branch (dynamic arrest) [J], [W].
    f_s, gamma, r, zeta, e_d : float
        The non-dimensional operating point and energy (Eq. A.1, Sec. 4).
    floquet_multipliers : numpy.ndarray
        Floquet multipliers of the periodic motion (complex).
    stable : bool
        Stability of the periodic motion (Sec. 2.2).
    method : str
        "closed form" or "shooting".
    evaluation : Evaluation
        The full non-dimensional result.
    """

    regime: str
    energy_per_cycle: float
    power: float
    optimal_normal_force: float
    max_energy_per_cycle: float
    max_power: float
    sliding_onset_normal_force: float | None
    full_stick_normal_force: float
    sliding_energy_per_cycle: float | None
    sliding_power: float | None
    f_s: float
    gamma: float
    r: float
    zeta: float
    e_d: float
    floquet_multipliers: np.ndarray
    stable: bool
    method: str
    evaluation: Evaluation


@functools.lru_cache(maxsize=256)
def _optimum(gamma: float, r: float, zeta: float) -> Optimum:
    return optimum(gamma, r, zeta)


def predict(damper: Damper, excitation: Excitation, normal_force: float) -> DamperPrediction:
    """Regime, energy per cycle, power and optimum of the damper at one normal force.

    Parameters
    ----------
    damper : Damper
    excitation : Excitation
    normal_force : float
        Contact force N between damper and wheel [N], in (0, inf).

    Returns
    -------
    DamperPrediction

    Notes
    -----
    Closed forms for natural_frequency < frequency (tens of microseconds; the f_s1 root search of Appendix A is
    skipped); shooting otherwise (about a millisecond, a few for the optimum, which is cached per (γ, r, ζ)).
    """
    if not isinstance(damper, Damper):
        raise ValueError(f"damper must be a Damper, got {type(damper).__name__}")
    if not isinstance(excitation, Excitation):
        raise ValueError(f"excitation must be an Excitation, got {type(excitation).__name__}")
    force = require_si("normal_force", normal_force, 0.0, math.inf, "N")
    scale_n, scale_e, r, frequency = _scales(damper, excitation)
    point = OperatingPoint(force / scale_n, damper.gamma, r, damper.damping_ratio)
    result = evaluate(point, stick_slip_threshold=False)
    opt = _optimum(point.gamma, point.r, point.zeta)
    sliding = result.sliding
    return DamperPrediction(
        regime=result.regime,
        energy_per_cycle=result.e_d * scale_e,
        power=result.e_d * scale_e * frequency,
        optimal_normal_force=opt.friction_opt * scale_n,
        max_energy_per_cycle=opt.e_d_max * scale_e,
        max_power=opt.e_d_max * scale_e * frequency,
        sliding_onset_normal_force=None if result.friction_threshold is None else result.friction_threshold * scale_n,
        full_stick_normal_force=result.full_stick_threshold * scale_n,
        sliding_energy_per_cycle=None if sliding is None else sliding.e_d * scale_e,
        sliding_power=None if sliding is None else sliding.e_d * scale_e * frequency,
        f_s=point.f_s,
        gamma=point.gamma,
        r=point.r,
        zeta=point.zeta,
        e_d=result.e_d,
        floquet_multipliers=result.floquet_multipliers,
        stable=result.stable,
        method=result.method,
        evaluation=result,
    )
