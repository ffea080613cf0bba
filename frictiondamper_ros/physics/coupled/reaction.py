"""The ring's reaction on a harmonically moving wheel, and the wheel's loaded frequency (harmonic balance, SI units).

The paper's moving base (Sec. 4) gives the ring's steady orbit under x0 = X sin τ. The contact force on the ring,
normalised by m ω² X, is F̂ = x'' + 2ζr x' + r² x (errata box): s f_d while slipping (s the friction sign), and
F_req = (r² − 1) sin τ + 2ζr cos τ + r² (x_a − sin τ_a) while stuck from (τ_a, x_a). Its first harmonic,

    b̂ = (1/π) ∮ F̂ sin τ dτ   (in phase with the wheel's displacement: stiffness/mass loading),
    â = (1/π) ∮ F̂ cos τ dτ   (in phase with its velocity: π â = e_d + the ring's viscous share),

is integrated in closed form phase by phase from the paper's switching instants. Fully stuck, b̂ = r² − 1 and
â = 2ζr (the rigid ring's mass and spring).

Harmonic balance of the wheel (u = X sin ωt, M ü + c_w u̇ + K u = F_vdp − F_c) then reads

    sin:  M ω² = K + m ω² b̂(f_s, r)        →  ω² = ω_w² / (1 − (m/M) b̂),   f_s = μs N / (m ω² X), r = ω_n / ω
    cos:  S(X) = π ω X² [c_n (1 − ¾ (ωX/v_s)²) − c_w − m ω â]  = 0 at a limit cycle,

solved for ω by a secant iteration on the fixed point (3-4 orbit evaluations). This is the energy balance with the
stuck ring's mass and stiffness loading that the bare-wheel frequency misses (an 8-10 % low residual amplitude at
M/m = 10). It neglects the wheel's higher harmonics, of relative size ~ (m/M) × the contact force's harmonics /
(n² − 1); the tests measure what that leaves against :class:`~.simulation.CoupledSimulator`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from frictiondamper_ros.errors import ComputationError
from frictiondamper_ros.physics.parameters import OperatingPoint
from frictiondamper_ros.physics.steady_state import Evaluation, orbit_segments, solve_steady_state

__all__ = ["FREQUENCY_TOLERANCE", "ClosedFormOutOfRangeError", "LoadedCycle", "loaded_cycle", "ring_first_harmonic"]

#: The loaded frequency's iteration stops when ω changes by less than this fraction.
FREQUENCY_TOLERANCE = 1e-11
_MAX_ITERATIONS = 200


class ClosedFormOutOfRangeError(ComputationError, ValueError):
    """The ring's orbit has no closed form here (r ≥ 1 at the loaded frequency, or no converged frequency)."""


@dataclass(frozen=True)
class LoadedCycle:
    """A harmonic wheel cycle with the ring's reaction balanced in.

    Attributes
    ----------
    angular_frequency : float
        ω [rad/s], the wheel's frequency loaded by the ring.
    f_s, r : float
        μs N / (m ω² X) and ω_n / ω at that frequency [-].
    regime : str
        The ring's regime (paper's model; the stick-slip branch where "uncertain": the coupled model's static arrest).
    in_phase, quadrature : float
        b̂ and â [-] (module docstring).
    """

    angular_frequency: float
    f_s: float
    r: float
    regime: str
    in_phase: float
    quadrature: float


def _stick_harmonics(r: float, zeta: float, tau_a: float, tau_b: float, x_a: float) -> tuple[float, float]:
    """(∫ F_req sin τ, ∫ F_req cos τ) over a stick phase [τ_a, τ_b] entered at x_a."""
    a, b, c = r * r - 1.0, 2.0 * zeta * r, r * r * (x_a - math.sin(tau_a))
    span = tau_b - tau_a
    s2 = 0.25 * (math.sin(2.0 * tau_b) - math.sin(2.0 * tau_a))
    sin_sin, cos_cos = 0.5 * span - s2, 0.5 * span + s2
    sin_cos = 0.5 * (math.sin(tau_b) ** 2 - math.sin(tau_a) ** 2)
    sin_int, cos_int = math.cos(tau_a) - math.cos(tau_b), math.sin(tau_b) - math.sin(tau_a)
    return a * sin_sin + b * sin_cos + c * sin_int, a * sin_cos + b * cos_cos + c * cos_int


def ring_first_harmonic(evaluation: Evaluation) -> tuple[float, float]:
    """(b̂, â) of the contact force of a closed-form evaluation (stuck, stick-slip, sliding; uncertain: the
    stick-slip branch). ClosedFormOutOfRangeError for a shooting result."""
    point = evaluation.point
    if evaluation.regime == "stuck":
        return point.r**2 - 1.0, 2.0 * point.zeta * point.r
    if evaluation.regime == "uncertain":
        evaluation = evaluation.stick_slip
    if evaluation.method != "closed form":
        raise ClosedFormOutOfRangeError(f"the ring's orbit at r = {point.r:.4g} has no closed form")
    sin_total = cos_total = 0.0
    for seg in orbit_segments(evaluation):
        if seg.kind == "slip":
            force = seg.direction * point.f_d
            sin_total += force * (math.cos(seg.tau_start) - math.cos(seg.tau_end))
            cos_total += force * (math.sin(seg.tau_end) - math.sin(seg.tau_start))
        else:
            s, c = _stick_harmonics(point.r, point.zeta, seg.tau_start, seg.tau_end, seg.x_start)
            sin_total += s
            cos_total += c
    return sin_total / math.pi, cos_total / math.pi


def _harmonics_at(omega: float, friction_per_mass: float, gamma: float, ring_omega: float, zeta: float,
                  amplitude: float) -> tuple[OperatingPoint, Evaluation]:
    point = OperatingPoint(friction_per_mass / (omega * omega * amplitude), gamma, ring_omega / omega, zeta)
    if point.r >= 1.0:  # the paper's closed forms hold for r < 1 (Sec. 2.1)
        raise ClosedFormOutOfRangeError(f"the ring's natural frequency reaches the loaded wheel's (r = {point.r:.4g})")
    return point, solve_steady_state(point, stick_slip_threshold=False)


def loaded_cycle(wheel_omega: float, mass_ratio: float, friction_per_mass: float, gamma: float, ring_omega: float,
                 zeta: float, amplitude: float) -> LoadedCycle:
    """The harmonic-balance frequency and ring reaction of a wheel cycle of amplitude X [m].

    Parameters: ω_w [rad/s], M/m [-], μs N / m [m/s²], γ, ω_n [rad/s], ζ [-] of the ring, X [m]. The iteration
    always starts from ω_w: near the ring's break-away the fixed point need not be unique, and a start that depended
    on earlier calls would make the balance depend on them too.
    """
    omega, previous = wheel_omega, None  # (ω, h(ω)) of the last step: secant on h(ω) = ω_w/√(1 − b̂/μ) − ω
    for _ in range(_MAX_ITERATIONS):
        point, evaluation = _harmonics_at(omega, friction_per_mass, gamma, ring_omega, zeta, amplitude)
        in_phase, quadrature = ring_first_harmonic(evaluation)
        loading = 1.0 - in_phase / mass_ratio
        if loading <= 0.0:
            raise ClosedFormOutOfRangeError("the ring's reaction leaves no positive wheel stiffness")
        step = wheel_omega / math.sqrt(loading) - omega
        if abs(step) <= FREQUENCY_TOLERANCE * omega:
            return LoadedCycle(omega, point.f_s, point.r, evaluation.regime, in_phase, quadrature)
        slope = -1.0 if previous is None or step == previous[1] else (step - previous[1]) / (omega - previous[0])
        previous = (omega, step)
        # secant where it moves towards the fixed point, else the plain iteration (slope −1)
        factor = -1.0 / slope if slope < -0.05 else 1.0
        omega = max(0.5 * omega, omega + factor * step)
    raise ClosedFormOutOfRangeError("the loaded wheel frequency did not converge")
