"""The coupled wheel + ring model: parameters, validation and the phase equations (SI units).

See the package docstring (:mod:`frictiondamper_ros.physics.coupled`) for the equations and the modelling choices.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

from frictiondamper_ros.physics.dimensional import Damper
from frictiondamper_ros.physics.kernel import oscillator_basis
from frictiondamper_ros.physics.parameters import require_in_range

__all__ = ["CoupledSystem", "SelfExcitation", "Wheel", "energy_input_per_cycle", "require_below_nyquist"]


@dataclass(frozen=True)
class Wheel:
    """One wheel mode seen at the ring: modal coordinate u [m] (axial displacement at the ring).

    Parameters
    ----------
    modal_mass : float
        M [kg], in (0, inf).
    natural_frequency : float
        f_w = ω_w / 2π [Hz], in (0, inf).
    damping_ratio : float
        ζ_w [-] (structural damping of the mode, c_w = 2 ζ_w M ω_w), in [0, 1).
    """

    modal_mass: float
    natural_frequency: float
    damping_ratio: float = 0.0

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "modal_mass", require_in_range("modal_mass", self.modal_mass, 0.0, math.inf,
                                                  low_inclusive=False, high_inclusive=False, unit="kg"))
        set_(self, "natural_frequency", require_in_range("wheel natural_frequency", self.natural_frequency, 0.0,
                                                         math.inf, low_inclusive=False, high_inclusive=False,
                                                         unit="Hz"))
        set_(self, "damping_ratio", require_in_range("wheel damping_ratio", self.damping_ratio, 0.0, 1.0,
                                                     high_inclusive=False))

    @property
    def angular_frequency(self) -> float:
        """ω_w = 2π f_w [rad/s]."""
        return 2.0 * math.pi * self.natural_frequency

    @property
    def stiffness(self) -> float:
        """K = M ω_w² [N/m]."""
        return self.modal_mass * self.angular_frequency**2

    @property
    def damping_coefficient(self) -> float:
        """c_w = 2 ζ_w M ω_w [N s/m]."""
        return 2.0 * self.damping_ratio * self.modal_mass * self.angular_frequency


@dataclass(frozen=True)
class SelfExcitation:
    """Van der Pol modal force F = c_n u̇ (1 − u̇² / v_s²) feeding the squeal.

    Parameters
    ----------
    negative_damping_ratio : float
        ζ_n [-]: c_n = 2 ζ_n M ω_w, in [0, 1). The net small-amplitude negative damping of the bare wheel is
        ζ_n − ζ_w.
    saturation_velocity : float
        v_s [m/s], in (0, inf) or exactly ``math.inf`` (a linear negative damper, no saturation).
    """

    negative_damping_ratio: float
    saturation_velocity: float = math.inf

    def __post_init__(self) -> None:
        object.__setattr__(self, "negative_damping_ratio", require_in_range(
            "negative_damping_ratio", self.negative_damping_ratio, 0.0, 1.0, high_inclusive=False))
        if self.saturation_velocity != math.inf:  # inf (no saturation) is allowed, other non-finite values not
            object.__setattr__(self, "saturation_velocity", require_in_range(
                "saturation_velocity", self.saturation_velocity, 0.0, math.inf, low_inclusive=False, unit="m/s"))


def energy_input_per_cycle(wheel: Wheel, excitation: SelfExcitation, displacement_amplitude: float,
                           angular_frequency: float | None = None) -> float:
    """Work of the van der Pol force over one cycle of u = X sin ωt [J].

    ∮ c_n u̇² (1 − u̇²/v_s²) dt = π c_n ω X² (1 − ¾ (ωX)² / v_s²), with c_n = 2 ζ_n M ω_w and ω = ω_w by default.
    """
    x = require_in_range("displacement_amplitude", displacement_amplitude, 0.0, math.inf, unit="m")
    omega = wheel.angular_frequency if angular_frequency is None else angular_frequency
    c_n = 2.0 * excitation.negative_damping_ratio * wheel.modal_mass * wheel.angular_frequency
    return math.pi * c_n * omega * x * x * (1.0 - 0.75 * (omega * x / excitation.saturation_velocity) ** 2)


def require_below_nyquist(wheel: Wheel, sample_rate: float) -> float:
    """Return ``sample_rate`` [Hz] if the wheel frequency lies below its Nyquist frequency, else ValueError."""
    rate = require_in_range("sample_rate", sample_rate, 0.0, math.inf, low_inclusive=False,
                            high_inclusive=False, unit="Hz")
    if wheel.natural_frequency >= 0.5 * rate:
        raise ValueError(f"wheel natural_frequency must be in (0, {0.5 * rate:g}) Hz (below the Nyquist frequency "
                         f"of the {rate:g} Hz rig), got {wheel.natural_frequency!r}")
    return rate


@dataclass(frozen=True)
class CoupledSystem:
    """Wheel mode + van der Pol self-excitation + ring damper pressed with a normal force.

    Parameters
    ----------
    wheel : Wheel
    excitation : SelfExcitation
    damper : Damper
        The paper's ring (m, f_n, ζ, μs, μd); its spring and dashpot go to the fixed frame.
    normal_force : float
        N [N], in (0, inf).
    """

    wheel: Wheel
    excitation: SelfExcitation
    damper: Damper
    normal_force: float

    def __post_init__(self) -> None:
        for name, value, kind in (("wheel", self.wheel, Wheel), ("excitation", self.excitation, SelfExcitation),
                                  ("damper", self.damper, Damper)):
            if not isinstance(value, kind):
                raise ValueError(f"{name} must be a {kind.__name__}, got {type(value).__name__}")
        object.__setattr__(self, "normal_force", require_in_range(
            "normal_force", self.normal_force, 0.0, math.inf, low_inclusive=False, high_inclusive=False, unit="N"))
        if self.stick_oscillator.discriminant >= 0.0 or self.wheel_oscillator.discriminant >= 0.0:
            raise ValueError("negative_damping_ratio gives an over-damped (non-oscillating) wheel mode: the net "
                             "damping ratio ζ_n − ζ_w must be in (-1, 1)")

    @property
    def mass_ratio(self) -> float:
        """M / m [-]."""
        return self.wheel.modal_mass / self.damper.mass

    @property
    def self_excitation_coefficient(self) -> float:
        """c_n = 2 ζ_n M ω_w [N s/m]."""
        return 2.0 * self.excitation.negative_damping_ratio * self.wheel.modal_mass * self.wheel.angular_frequency

    @property
    def ring_stiffness(self) -> float:
        """k = m ω_n² [N/m]."""
        return self.damper.mass * (2.0 * math.pi * self.damper.natural_frequency) ** 2

    @property
    def ring_damping_coefficient(self) -> float:
        """c = 2 ζ m ω_n [N s/m]."""
        return 2.0 * self.damper.damping_ratio * self.damper.mass * 2.0 * math.pi * self.damper.natural_frequency

    @property
    def wheel_oscillator(self) -> Oscillator:
        """The slipping wheel: ü + (c_w − c_n)/M u̇ + ω_w² u = (forcing) / M."""
        w = self.wheel
        return Oscillator((w.damping_coefficient - self.self_excitation_coefficient) / w.modal_mass,
                          w.angular_frequency**2)

    @property
    def ring_oscillator(self) -> Oscillator:
        """The slipping ring: ÿ + c/m ẏ + ω_n² y = ±μd N / m."""
        return Oscillator(self.ring_damping_coefficient / self.damper.mass,
                          (2.0 * math.pi * self.damper.natural_frequency) ** 2)

    @property
    def stick_oscillator(self) -> Oscillator:
        """Wheel and ring stuck together: (M+m) ü + (c_w + c − c_n) u̇ + (K + k) u = −k d (d = y − u)."""
        w = self.wheel
        total = w.modal_mass + self.damper.mass
        return Oscillator((w.damping_coefficient + self.ring_damping_coefficient - self.self_excitation_coefficient)
                          / total, (w.stiffness + self.ring_stiffness) / total)


@dataclass(frozen=True)
class Oscillator:
    """x'' + p x' + q x = a for a constant a: the linear part of one phase, propagated exactly.

    Attributes
    ----------
    p : float
        Damping per unit mass [1/s] (negative: self-excited).
    q : float
        Stiffness per unit mass [1/s²], ≥ 0 (0 with p = 0: a free mass).
    """

    p: float
    q: float

    @property
    def discriminant(self) -> float:
        """p² − 4q: negative for an oscillating (under-damped) phase, 0 for the free mass p = q = 0."""
        return self.p * self.p - 4.0 * self.q if self.q > 0.0 else -1.0

    @cached_property
    def _basis_constants(self) -> tuple[float, float, float, float]:
        """(α, ω_d, ρ, q) = (p/2, √(q − α²), α/ω_d, q) [1/s, rad/s, 1, 1/s²] of an oscillating phase, the
        arguments of the kernel's basis (computed once)."""
        alpha = 0.5 * self.p
        omega_d = math.sqrt(self.q - alpha * alpha)
        return alpha, omega_d, alpha / omega_d, self.q

    def propagator(self, t: float) -> tuple[float, float, float, float, float, float]:
        """(φ11, φ12, φ21, φ22, β1, β2): x(t) = φ11 x + φ12 v + β1 a, v(t) = φ21 x + φ22 v + β2 a, exactly.

        The kernel's :func:`~frictiondamper_ros.physics.kernel.oscillator_basis` (P, g, g', G1) gives
        Φ = [[P, g], [−q g, g']] and β = (G1, g); a free mass (q = 0) is Φ = [[1, t], [0, 1]], β = (t²/2, t).
        """
        if self.q == 0.0:
            return 1.0, t, 0.0, 1.0, 0.5 * t * t, t
        alpha, omega_d, rho, q = self._basis_constants
        p, g, gp, g1 = oscillator_basis(alpha, omega_d, rho, q, t)
        return p, g, -q * g, gp, g1, g
