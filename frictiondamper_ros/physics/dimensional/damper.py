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

from frictiondamper_ros.errors import InputError, computation
from frictiondamper_ros.physics import closed_forms as smd
from frictiondamper_ros.physics.optimum.beyond_paper_range import stepped_optimum, tracked_optimum
from frictiondamper_ros.physics.optimum.maximum_dissipation import optimal_friction
from frictiondamper_ros.physics.optimum.paper_range import FrictionOptimum, f_s2_optimum
from frictiondamper_ros.physics.optimum.seeds import OptimumSeeds, optimum_seeds
from frictiondamper_ros.physics.parameters import OperatingPoint, require_in_range
from frictiondamper_ros.physics.steady_state.evaluation import Evaluation
from frictiondamper_ros.physics.steady_state.solver import continued_energy, solve_steady_state

__all__ = [
    "Damper",
    "DamperOptimum",
    "DamperPrediction",
    "Excitation",
    "PredictionUncertainty",
    "damper_optimum_seeds",
    "optimal",
    "predict",
    "predict_with_uncertainty",
    "require_si",
]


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
                raise InputError(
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
        raise InputError("damper and excitation give a degenerate scale (m ω0² X0 must be finite and > 0)")
    return scale_n, scale_e, r, excitation.frequency


@dataclass(frozen=True)
class DamperOptimum:
    """Normal force of maximum dissipation for a damper and an excitation (no normal force needed).

    Attributes
    ----------
    optimal_normal_force : float
        [N]; the conservative design value when ``ambiguous`` (see
        :class:`~frictiondamper_ros.physics.optimum.FrictionOptimum`).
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
    nondimensional : FrictionOptimum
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
    nondimensional: FrictionOptimum


@computation
def optimal(damper: Damper, excitation: Excitation) -> DamperOptimum:
    """Optimal normal force and maximum dissipation for the damper under the excitation (Eqs. 23–25, 35–37)."""
    scale_n, scale_e, r, frequency = _scales(damper, excitation)
    opt = optimal_friction(damper.gamma, r, damper.damping_ratio)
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
    optimum : FrictionOptimum
        The non-dimensional optimum (f_opt, e_d_max) at (γ, r, ζ).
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
    optimum: FrictionOptimum


@functools.lru_cache(maxsize=256)
def _optimum(gamma: float, r: float, zeta: float) -> FrictionOptimum:
    return optimal_friction(gamma, r, zeta)


def _damper_optimum(gamma: float, r: float, zeta: float, previous: FrictionOptimum | None, *,
                    secant: bool = False, seeds: OptimumSeeds | None = None) -> FrictionOptimum:
    """The optimum at (γ, r, ζ), continued from ``previous`` (the same γ, ζ at a nearby r ≥ 1) where
    :func:`~frictiondamper_ros.physics.optimum.beyond_paper_range.tracked_optimum` accepts it (about a millisecond
    instead of a search of several; for a frequency ``secant`` step without the confirmation from rest, and from a
    stick-slip maximum with one solve,
    :func:`~frictiondamper_ros.physics.optimum.beyond_paper_range.stepped_optimum`), else from the nearest node of
    ``seeds`` (the damper's precomputed optima, same γ, ζ) in the same way, else
    :func:`~frictiondamper_ros.physics.optimum.optimal_friction` (cached)."""
    for start in (previous, None if seeds is None or (seeds.gamma, seeds.zeta) != (gamma, zeta) else seeds.nearest(r)):
        if start is not None and start.gamma == gamma and start.zeta == zeta:
            if start.r == r:
                return start
            stepped = stepped_optimum(start, r) if secant else None
            if stepped is not None:
                return stepped
            tracked = tracked_optimum(start, r, confirm=not secant)
            if tracked is not None:
                return tracked
    return _optimum(gamma, r, zeta)


@functools.lru_cache(maxsize=8)
def damper_optimum_seeds(damper: Damper, band: tuple[float, float]) -> OptimumSeeds:
    """The damper's exact r ≥ 1 optima over the frequency ratios a squeal in ``band`` ([Hz], (low, high)) can have
    (:func:`~frictiondamper_ros.physics.optimum.seeds.optimum_seeds`): built once per configured damper (cached per
    damper and band; 0.1 s for the monitor's default damper, up to ~2 s for a 2000 Hz ring), then passed to
    :func:`predict` / :func:`predict_with_uncertainty` as ``seeds`` so that a cold window continues its optimum
    from a node instead of searching afresh (the same results: the nodes are only starting points)."""
    low, high = (require_si(name, value, 0.0, math.inf, "Hz") for name, value in zip(
        ("band low frequency", "band high frequency"), band, strict=True))
    return optimum_seeds(damper.gamma, damper.damping_ratio, damper.natural_frequency / high,
                         damper.natural_frequency / low)


@computation
def predict(damper: Damper, excitation: Excitation, normal_force: float, *,
            previous: DamperPrediction | None = None, seeds: OptimumSeeds | None = None) -> DamperPrediction:
    """Regime, energy per cycle, power and optimum of the damper at one normal force.

    Parameters
    ----------
    damper : Damper
    excitation : Excitation
    normal_force : float
        Contact force N between damper and wheel [N], in (0, inf).
    previous : DamperPrediction, optional
        A prediction for the same damper at a nearby frequency (the previous analysis window): for
        natural_frequency ≥ frequency its optimum is continued to this frequency instead of searched afresh
        (:func:`~frictiondamper_ros.physics.optimum.beyond_paper_range.tracked_optimum`, which falls back to the
        search where it cannot continue).
    seeds : OptimumSeeds, optional
        The damper's precomputed optima (:func:`damper_optimum_seeds`): without ``previous`` (a cold window), the
        optimum is continued from the nearest one instead of searched afresh where that is accepted.

    Returns
    -------
    DamperPrediction

    Notes
    -----
    Closed forms for natural_frequency < frequency (tens of microseconds; the f_s1 root search of Appendix A is
    skipped); shooting otherwise (about a millisecond, a few for the optimum, which is cached per (γ, r, ζ)).
    """
    if not isinstance(damper, Damper):
        raise InputError(f"damper must be a Damper, got {type(damper).__name__}")
    if not isinstance(excitation, Excitation):
        raise InputError(f"excitation must be an Excitation, got {type(excitation).__name__}")
    force = require_si("normal_force", normal_force, 0.0, math.inf, "N")
    scale_n, scale_e, r, frequency = _scales(damper, excitation)
    point = OperatingPoint(force / scale_n, damper.gamma, r, damper.damping_ratio)
    result = solve_steady_state(point, stick_slip_threshold=False)
    opt = _damper_optimum(point.gamma, point.r, point.zeta, None if previous is None else previous.optimum,
                          seeds=seeds)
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
        optimum=opt,
    )


@dataclass(frozen=True)
class PredictionUncertainty:
    """1-σ uncertainties of a prediction propagated to first order from the excitation's frequency and displacement
    amplitude uncertainties (independent).

    Attributes
    ----------
    energy_per_cycle : float
        [J]
    power : float
        [W]
    optimal_normal_force : float
        [N]
    max_power : float
        [W]
    """

    energy_per_cycle: float
    power: float
    optimal_normal_force: float
    max_power: float


#: Optimum methods whose f_opt(r), e_max(r) are the closed forms of Eq. (35) into (32), (34) (Eqs. 23, 24 at r = 0).
_SLIDING_OPTIMUM_METHODS = ("closed form (Eq. 35)", "closed form (Eqs. 23, 24)")


def _energy_gradient(result: Evaluation) -> tuple[float, float] | None:
    """(∂e_d/∂f_s, ∂e_d/∂r) of the top-level e_d where it is a closed form, else None.

    For r ≥ 1 too: there the closed form is the symmetric orbit (or continuous sliding) that the transient from rest
    reached, and the forward difference it replaces continued that same orbit over the step
    (:func:`~frictiondamper_ros.physics.steady_state.continued_energy`, two Newton solves): the derivative of the
    same branch, without the step's O(σ) error: against central differences ~2e-10 (test_physics_uncertainty.py);
    on the cold grid of ``benchmarks/bench_model.py --worst`` the energy and power σ of its r ≥ 1 closed forms move
    by at most 4.8e-3 relative from the forward difference's (that difference's own error, σ |Q''| / (2 |Q'|); up to
    1.7e-2 on a second grid of 3000 points, where the derivative matched central differences to 6e-11), and the
    maximum power's σ by 1e-3 (X0² scaled exactly instead of differenced over σ_X = 2e-3 X0)."""
    p = result.point
    if result.regime == "stuck":
        return 0.0, 0.0
    if result.method != "closed form":
        return None
    branch = result.stick_slip if result.regime == "uncertain" else result
    if branch is None or branch.method != "closed form":
        return None
    if branch.regime == "sliding":
        return smd.sliding_energy_gradient(p.f_d, p.gamma, p.r, p.zeta)
    if branch.regime == "stick-slip":
        return smd.stick_slip_energy_gradient(p.f_s, p.gamma, p.r, p.zeta, branch.tau1, branch.tau2, branch.x1)
    return None


def _sliding_optimum_slope(gamma: float, r: float, zeta: float) -> tuple[float, float] | None:
    """(d f_opt/dr, d e_max/dr) of the closed-form sliding optimum, Eq. (35) into (32), (34), with f_s = f_d / γ;
    None where B = 0. B > 0 for every r < 1; B < 0 occurs for r ≥ 1, where Eq. (35) is the optimum too (the same
    closed forms, e_max with |B|)."""
    b, q, db, dq = smd.half_cycle_constants_slope(r, zeta)
    if b == 0.0:
        return None
    # f_d = B cos θ, tan 2θ = −1/(Bq) (Eq. 35), e_max = 2|B|√(1 + B²q²) − 2B²q; differentiated through B and q.
    bq = b * q
    root = math.hypot(1.0, bq)
    theta = 0.5 * (math.atan2(2.0 * b, -2.0 * b * bq) % (2.0 * math.pi))
    d_bq = db * q + b * dq
    # 2θ = atan2(2B, −2B²q): d(2θ) = (x dy − y dx) / (x² + y²) = 4B² d(Bq) / (4B² (1 + (Bq)²)), either sign of B
    d_theta = 0.5 * d_bq / (1.0 + bq * bq)
    d_f = (db * math.cos(theta) - b * math.sin(theta) * d_theta) / gamma
    sign = 1.0 if b > 0.0 else -1.0  # d|B| = sign(B) dB
    d_e = 2.0 * sign * (db * root + b * bq * d_bq / root) - 2.0 * (db * bq + b * d_bq)
    return d_f, d_e


#: The optimum method of :func:`~frictiondamper_ros.physics.optimum.paper_range.f_s2_optimum`.
_F_S2_OPTIMUM_METHOD = "closed form (f_s2, Eq. A.8 generalized)"


def _f_s2_optimum_slope(gamma: float, r: float, zeta: float) -> tuple[float, float] | None:
    """(d f_opt/dr, d e_max/dr) of the optimum at f_s2
    (:func:`~frictiondamper_ros.physics.optimum.paper_range.f_s2_optimum`) by central differences of its closed
    forms with step h = 1e-6 r (truncation ~h² ~ 1e-12, roundoff ~1e-13 / h ~ 1e-7 relative); None where the step
    leaves (0, 1)."""
    h = 1e-6 * r
    if not (r - h > 0.0 and r + h < smd.PAPER_MAX_RATIO):
        return None
    (f_up, e_up), (f_down, e_down) = f_s2_optimum(gamma, r + h, zeta), f_s2_optimum(gamma, r - h, zeta)
    return (f_up - f_down) / (2.0 * h), (e_up - e_down) / (2.0 * h)


def _optimum_slope(opt: FrictionOptimum) -> tuple[float, float] | None:
    """(d f_opt/dr, d e_max/dr) where the optimum is a closed form of r (Eq. 35, or f_s2 of Eq. A.8 generalized),
    else None."""
    if opt.method in _SLIDING_OPTIMUM_METHODS and not opt.ambiguous:
        return _sliding_optimum_slope(opt.gamma, opt.r, opt.zeta)
    if opt.method == _F_S2_OPTIMUM_METHOD:  # the design values are these closed forms, ambiguous or not
        return _f_s2_optimum_slope(opt.gamma, opt.r, opt.zeta)
    return None


def _shifted_outputs(damper: Damper, excitation: Excitation, normal_force: float,
                     base: DamperPrediction) -> tuple[float, float, float, float]:
    """(energy_per_cycle, power, optimal_normal_force, max_power) of :func:`predict` at an excitation a secant step
    from ``base``'s: the energy continued from ``base``'s orbit
    (:func:`~frictiondamper_ros.physics.steady_state.continued_energy`), the optimum from ``base``'s
    (:func:`_damper_optimum`)."""
    scale_n, scale_e, r, frequency = _scales(damper, excitation)
    point = OperatingPoint(normal_force / scale_n, damper.gamma, r, damper.damping_ratio)
    e_d = continued_energy(base.evaluation, point)
    opt = _damper_optimum(point.gamma, r, point.zeta, base.optimum, secant=True)
    return e_d * scale_e, e_d * scale_e * frequency, opt.friction_opt * scale_n, opt.e_d_max * scale_e * frequency


def _secant_uncertainty(damper: Damper, excitation: Excitation, normal_force: float, base: DamperPrediction,
                        frequency_std: float, displacement_amplitude_std: float) -> PredictionUncertainty:
    """Forward differences of :func:`predict` with steps max(σ, 1e-9 × value), the contributions in quadrature
    (the shifted predictions continued from ``base``: :func:`_shifted_outputs`)."""
    f, x0 = excitation.frequency, excitation.displacement_amplitude
    values = (base.energy_per_cycle, base.power, base.optimal_normal_force, base.max_power)
    contributions = []
    for frequency, amplitude, sigma in ((f + max(frequency_std, 1e-9 * f), x0, frequency_std),
                                        (f, x0 + max(displacement_amplitude_std, 1e-9 * x0),
                                         displacement_amplitude_std)):
        if sigma <= 0.0:
            continue
        step = (frequency - f) + (amplitude - x0)
        moved = _shifted_outputs(damper, Excitation(frequency, amplitude), normal_force, base)
        contributions.append(([(m - v) / step for m, v in zip(moved, values, strict=True)], sigma))
    return _in_quadrature(contributions)


def _in_quadrature(contributions) -> PredictionUncertainty:
    """σ_Q = √Σ (∂Q/∂p · σ_p)² over (slopes of the four outputs, σ_p) pairs; a zero σ contributes zero (never
    0 × a non-finite slope)."""
    variance = [0.0, 0.0, 0.0, 0.0]
    for slopes, sigma in contributions:
        if sigma > 0.0:
            for i in range(4):
                variance[i] += (slopes[i] * sigma) ** 2
    return PredictionUncertainty(*(math.sqrt(v) for v in variance))


@computation
def predict_with_uncertainty(
    damper: Damper,
    excitation: Excitation,
    normal_force: float,
    frequency_std: float,
    displacement_amplitude_std: float,
    *,
    previous: DamperPrediction | None = None,
    seeds: OptimumSeeds | None = None,
) -> tuple[DamperPrediction, PredictionUncertainty]:
    """:func:`predict` and the first-order propagation of the excitation's 1-σ uncertainties to its outputs.

    σ_Q = √((∂Q/∂f σ_f)² + (∂Q/∂X0 σ_X)²) for Q = energy_per_cycle, power, optimal_normal_force, max_power (f and
    X0 independent; a zero σ contributes zero). With E = e_d m ω0² X0², f_s ∝ 1/(f² X0) and r = fn/f, the
    derivatives are exact scalings plus the non-dimensional slopes ∂e_d/∂f_s, ∂e_d/∂r (analytic for sliding,
    Eq. 34; implicit function theorem on Eqs. 27–30 for stick-slip and the stick-slip branch of "uncertain"; zero
    when stuck) and d f_opt/dr, d e_max/dr of the closed-form optima (Eq. 35 analytically; f_s2 of Eq. A.8
    generalized by central differences of its closed forms); optimal_normal_force ∝ X0 and max_power ∝ X0² at
    fixed f; for natural_frequency ≥ frequency as well, where the closed form is the orbit the transient from
    rest reached. Where these do not apply (shooting results) the energy and power σ, and where the optimum is not
    such a closed form the optimum's frequency slope, are forward differences of :func:`predict` / the optimum with
    step max(σ, 1e-9 × value), as the monitor used to do; for r ≥ 1 the optimum at the shifted frequency is
    continued from this one (:func:`~frictiondamper_ros.physics.optimum.beyond_paper_range.tracked_optimum`; a
    stick-slip maximum with one solve, :func:`~frictiondamper_ros.physics.optimum.beyond_paper_range.stepped_optimum`).

    Parameters
    ----------
    damper, excitation, normal_force
        As for :func:`predict` ([N] for the normal force).
    frequency_std : float
        1-σ uncertainty of excitation.frequency [Hz], in [0, inf).
    displacement_amplitude_std : float
        1-σ uncertainty of excitation.displacement_amplitude [m], in [0, inf).
    previous, seeds : DamperPrediction, OptimumSeeds, optional
        As for :func:`predict` (the previous window's prediction, a warm start along a sweep; the damper's
        precomputed optima). The frequency secant continues the optimum from this window's in any case.

    Returns
    -------
    (DamperPrediction, PredictionUncertainty)
        The prediction is the one :func:`predict` returns; the uncertainties are in J, W, N, W.
    """
    sigma_f = require_si("frequency_std", frequency_std, 0.0, math.inf, "Hz", low_inclusive=True)
    sigma_x = require_si("displacement_amplitude_std", displacement_amplitude_std, 0.0, math.inf, "m",
                         low_inclusive=True)
    prediction = predict(damper, excitation, normal_force, previous=previous, seeds=seeds)
    if sigma_f == 0.0 and sigma_x == 0.0:
        return prediction, PredictionUncertainty(0.0, 0.0, 0.0, 0.0)
    gradient = _energy_gradient(prediction.evaluation)
    if gradient is None:
        return prediction, _secant_uncertainty(damper, excitation, normal_force, prediction, sigma_f, sigma_x)
    e_fs, e_r = gradient
    f, x0 = excitation.frequency, excitation.displacement_amplitude
    scale_n, scale_e, r, _ = _scales(damper, excitation)
    e_d, f_s = prediction.e_d, prediction.f_s
    energy, force, max_power = prediction.energy_per_cycle, prediction.optimal_normal_force, prediction.max_power
    # Displacement amplitude at fixed f (r fixed, f_s ∝ 1/X0): E = e_d S_E with S_E ∝ X0².
    de_dx = scale_e / x0 * (2.0 * e_d - f_s * e_fs)
    amplitude = (de_dx, de_dx * f, force / x0, 2.0 * max_power / x0)
    # Frequency at fixed X0 (f_s ∝ f⁻², r ∝ f⁻¹, S_E ∝ f², S_N ∝ f²).
    de_df = scale_e / f * (2.0 * e_d - 2.0 * f_s * e_fs - r * e_r)
    frequency = (de_df, energy + f * de_df, 0.0, 0.0)
    if sigma_f > 0.0:
        opt = prediction.optimum
        slope = _optimum_slope(opt)
        if slope is not None:
            fo_r, em_r = slope
            dn_df = scale_n / f * (2.0 * opt.friction_opt - r * fo_r)
            dp_df = scale_e * (3.0 * opt.e_d_max - r * em_r)
        else:  # forward difference of the optimum at the shifted frequency, as predict would give it
            step = max(sigma_f, 1e-9 * f)
            shifted = Excitation(f + step, x0)
            scale_n2, scale_e2, r2, f2 = _scales(damper, shifted)
            opt2 = _damper_optimum(prediction.gamma, r2, prediction.zeta, opt, secant=True)
            step = f2 - f
            dn_df = (opt2.friction_opt * scale_n2 - force) / step
            dp_df = (opt2.e_d_max * scale_e2 * f2 - max_power) / step
        frequency = (frequency[0], frequency[1], dn_df, dp_df)
    return prediction, _in_quadrature(((frequency, sigma_f), (amplitude, sigma_x)))
