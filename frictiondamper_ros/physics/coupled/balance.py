"""Energy balance of the coupled model from the paper's closed forms, and the design result it gives (SI units).

Per wheel cycle at amplitude X (harmonic balance, u ≈ X sin ωt) at the frequency ω the ring loads the wheel to
(:func:`.reaction.loaded_cycle`: ω² = ω_w² / (1 − (m/M) b̂), the stuck ring's mass and stiffness included),

    E_in(X)      = π c_n ω X² (1 − ¾ (ω X / v_s)²)        van der Pol input (exact for harmonic u)
    E_wheel(X)   = π c_w ω X²                            the wheel's own damping
    E_ring(X, N) = π â(f_s, γ, r, ζ) m ω² X²              what the ring takes: the paper's friction dissipation e_d
                                                         plus its dashpot's share, f_s = μs N / (m ω² X), r = ω_n/ω

and the limit cycles are the roots of the surplus S(X) = E_in − E_wheel − E_ring; a root is stable where S falls
through zero (more input below it, more dissipation above it). At small X the ring sticks (E_ring = 0 for ζ = 0), so
X = 0 is unstable whenever ζ_n > ζ_w. With N tracking N_opt(X) the ring works at a fixed f_s, so the squeal falls at
every amplitude iff π m ω â ≥ π (c_n − c_w) (the worst case is X → 0, where the saturation helps least).

How close that is to the coupled simulator (measured in test_physics_coupled.py over M/m 3–100, γ 0.5–1,
r 0.1–0.9): sliding cycles within 0.05 %; periodic stick-slip cycles within ≈ 0.055 m/M (the wheel's neglected
harmonics), so within 0.7 % from M/m = 8 on; a root at the ring's stick/slip boundary where e_d jumps (γ < 1) or in
the "uncertain" band is an irregular stick/slip alternation the harmonic balance cannot represent. Each
:class:`PredictedLimitCycle` says whether it is within 1 % (``closed_form_holds``); :func:`simulated_suppression_point`
is the simulator's answer where not.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import brentq

from frictiondamper_ros.physics.coupled.model import CoupledSystem, energy_input_per_cycle
from frictiondamper_ros.physics.coupled.reaction import LoadedCycle, loaded_cycle
from frictiondamper_ros.physics.dimensional import Excitation, optimal, predict
from frictiondamper_ros.physics.parameters import require_in_range

__all__ = [
    "STICK_SLIP_MIN_MASS_RATIO",
    "PredictedLimitCycle",
    "SuppressionCondition",
    "SuppressionPoint",
    "checked_suppression_point",
    "closed_form_verdict",
    "energy_surplus",
    "free_squeal_amplitude",
    "predicted_limit_cycles",
    "simulated_suppression_point",
    "suppression_condition",
    "suppression_point",
]


#: Smallest M/m at which a periodic stick-slip limit cycle of the harmonic balance is within 1 % of the simulator
#: (measured error ≈ 0.055 m/M: 1.6 % at M/m = 3, 0.5 % at 10, 0.06 % at 100; 8 leaves 0.7 %).
STICK_SLIP_MIN_MASS_RATIO = 8.0
#: A sliding cycle's ring dissipation is off the simulator's by about f_d m/M (measured 0.7 % at f_d = 0.43,
#: M/m = 30; < 0.05 % for the saturated cycles' f_d ~ 0.03): above this it is not trusted to 1 %.
SLIDING_ERROR_LIMIT = 0.01
#: A surplus root whose two sides (± this relative amplitude) differ by more than JUMP_FRACTION of E_in sits on a
#: jump of e_d (the ring breaking away at f_s = full stick with γ < 1), not on a crossing.
_JUMP_PROBE, JUMP_FRACTION = 1e-7, 1e-3


@dataclass(frozen=True)
class PredictedLimitCycle:
    """One root of the energy balance.

    Attributes
    ----------
    amplitude : float
        Wheel displacement amplitude X [m].
    stable : bool
    regime : str
        The ring's regime there (paper's model at the loaded frequency).
    f_s : float
        μs N / (m ω² X) [-] at the loaded frequency ω.
    ring_energy_per_cycle : float
        E_ring [J] (friction dissipation plus the ring dashpot's share).
    frequency : float
        The loaded wheel frequency ω / 2π [Hz].
    closed_form_holds : bool
        Whether this root is within 1 % of the coupled simulator (module docstring); ``reason`` says why not.
    reason : str
    """

    amplitude: float
    stable: bool
    regime: str
    f_s: float
    ring_energy_per_cycle: float
    frequency: float = math.nan
    closed_form_holds: bool = True
    reason: str = ""


def _loaded(system: CoupledSystem, amplitude: float, normal_force: float) -> LoadedCycle:
    wheel, damper = system.wheel, system.damper
    return loaded_cycle(wheel.angular_frequency, system.mass_ratio,
                        damper.static_friction_coefficient * normal_force / damper.mass, damper.gamma,
                        2.0 * math.pi * damper.natural_frequency, damper.damping_ratio, amplitude)


def _surplus(system: CoupledSystem, amplitude: float, cycle: LoadedCycle) -> float:
    omega, wheel = cycle.angular_frequency, system.wheel
    ring = math.pi * cycle.quadrature * system.damper.mass * omega**2 * amplitude**2
    wheel_loss = math.pi * wheel.damping_coefficient * omega * amplitude**2
    return energy_input_per_cycle(wheel, system.excitation, amplitude, omega) - wheel_loss - ring


def energy_surplus(system: CoupledSystem, amplitude: float, normal_force: float | None = None) -> float:
    """S(X) = E_in − E_wheel − E_ring [J] per cycle at wheel amplitude X [m] (normal force: the system's), at the
    loaded frequency. :class:`~.reaction.ClosedFormOutOfRangeError` where the ring's orbit has no closed form."""
    force = system.normal_force if normal_force is None else normal_force
    return _surplus(system, amplitude, _loaded(system, amplitude, force))


def closed_form_verdict(system: CoupledSystem, amplitude: float, force: float, regime: str | None = None) -> str:
    """"" when a limit cycle at ``amplitude`` [m] under ``force`` [N] is within 1 % of the simulator, else the
    reason it is not (module docstring); ``regime``: the ring's there (computed when not given)."""
    cycle = _loaded(system, amplitude, force)
    regime = cycle.regime if regime is None else regime
    below, above = (energy_surplus(system, amplitude * (1.0 + k * _JUMP_PROBE), force) for k in (-1.0, 1.0))
    if abs(below - above) > JUMP_FRACTION * energy_input_per_cycle(system.wheel, system.excitation, amplitude):
        return "on the jump of the ring's dissipation at break-away (γ < 1): an irregular stick/slip alternation"
    if regime == "uncertain":
        return "in the ring's uncertain band (Appendix A): stick-slip and sliding alternate"
    if regime == "stick-slip" and system.mass_ratio < STICK_SLIP_MIN_MASS_RATIO:
        return (f"stick-slip at M/m = {system.mass_ratio:.3g} < {STICK_SLIP_MIN_MASS_RATIO:g}: the wheel's "
                f"harmonics, neglected by the harmonic balance, exceed 1 %")
    square_wave = system.damper.gamma * cycle.f_s / system.mass_ratio
    if regime == "sliding" and square_wave > SLIDING_ERROR_LIMIT:
        return (f"sliding with f_d m/M = {square_wave:.2%}: the wheel's harmonics under the friction square wave "
                f"move the ring's dissipation by about that much")
    return ""


def free_squeal_amplitude(system: CoupledSystem) -> float:
    """Amplitude [m] of the bare wheel's squeal, E_in = E_wheel: X = (v_s/ω_w) √(4/3 (1 − ζ_w/ζ_n)); 0 if ζ_n ≤ ζ_w,
    inf if v_s = inf."""
    zeta_n, zeta_w = system.excitation.negative_damping_ratio, system.wheel.damping_ratio
    if zeta_n <= zeta_w:
        return 0.0
    v_s = system.excitation.saturation_velocity
    return math.inf if math.isinf(v_s) else v_s / system.wheel.angular_frequency * math.sqrt(
        4.0 / 3.0 * (1.0 - zeta_w / zeta_n))


def _forces_per_metre(system: CoupledSystem) -> tuple[float, float]:
    """(N_opt / X, N_full_stick / X) [N/m]: both thresholds are proportional to the amplitude at fixed frequency."""
    unit = Excitation(system.wheel.natural_frequency, 1.0)
    at_unit = predict(system.damper, unit, 1.0)
    return at_unit.optimal_normal_force, at_unit.full_stick_normal_force


def _amplitude_grid(system: CoupledSystem, normal_force: float, points: int) -> np.ndarray:
    """Log grid from below the ring's full-stick amplitude to beyond the free squeal (or 100 × the optimum)."""
    optimum_per_metre, stick_per_metre = _forces_per_metre(system)
    x_stick, x_opt = normal_force / stick_per_metre, normal_force / optimum_per_metre
    free = free_squeal_amplitude(system)
    top = 1.05 * free if math.isfinite(free) and free > 0.0 else 100.0 * x_opt
    return np.geomspace(0.5 * x_stick, max(top, 4.0 * x_stick), points)


def predicted_limit_cycles(system: CoupledSystem, normal_force: float | None = None,
                           points: int = 241) -> tuple[PredictedLimitCycle, ...]:
    """Roots of S(X) (ascending), each with its stability, for the system's (or the given) normal force [N].

    The roots are bracketed on a log grid of ``points`` amplitudes and refined by Brent's method to 1e-12 relative.
    """
    force = system.normal_force if normal_force is None else require_in_range(
        "normal_force", normal_force, 0.0, math.inf, low_inclusive=False, high_inclusive=False, unit="N")
    grid = _amplitude_grid(system, force, int(require_in_range("points", points, 8, 1e6)))
    surplus = np.array([energy_surplus(system, float(x), force) for x in grid])
    cycles = []
    for k in np.flatnonzero(np.sign(surplus[:-1]) * np.sign(surplus[1:]) < 0):
        x = brentq(lambda a: energy_surplus(system, a, force), grid[k], grid[k + 1], xtol=1e-30, rtol=1e-12)
        cycle = _loaded(system, x, force)
        omega = cycle.angular_frequency
        reason = closed_form_verdict(system, x, force, cycle.regime)
        cycles.append(PredictedLimitCycle(x, bool(surplus[k] > 0.0), cycle.regime, cycle.f_s,
                                          math.pi * cycle.quadrature * system.damper.mass * omega**2 * x * x,
                                          omega / (2.0 * math.pi), not reason, reason))
    return tuple(cycles)



@dataclass(frozen=True)
class SuppressionPoint:
    """What a fixed normal force does to the squeal (energy-balance prediction).

    Attributes
    ----------
    normal_force : float
        N [N].
    residual_amplitude : float
        X_res [m]: where a squeal growing from onset settles (the lowest stable limit cycle).
    catch_amplitude : float
        Largest established squeal [m] that N still brings down to X_res: the unstable limit cycle above X_res
        (inf if there is none: N catches any squeal).
    saturated_amplitude : float or None
        The upper stable limit cycle [m] that a squeal above catch_amplitude reaches (None if none).
    cycles : tuple of PredictedLimitCycle
    method : {"closed form", "simulator"}
        Where the three amplitudes come from (:func:`checked_suppression_point` falls back to the simulator).
    reason : str
        Why the closed form is not within 1 % of the simulator here ("" when it is); with ``method`` "simulator",
        why the simulator was used.
    """

    normal_force: float
    residual_amplitude: float
    catch_amplitude: float
    saturated_amplitude: float | None
    cycles: tuple[PredictedLimitCycle, ...]
    method: str = "closed form"
    reason: str = ""


def suppression_point(system: CoupledSystem, normal_force: float | None = None, *,
                      points: int = 241) -> SuppressionPoint:
    """Residual amplitude from onset, catch limit and saturated squeal at one normal force [N] (``points``: the
    amplitude grid of :func:`predicted_limit_cycles`)."""
    force = system.normal_force if normal_force is None else normal_force
    cycles = predicted_limit_cycles(system, force, points)
    stable = [c.amplitude for c in cycles if c.stable]
    residual = stable[0] if stable else math.inf
    above = [c.amplitude for c in cycles if not c.stable and c.amplitude > residual]
    catch = above[0] if above else math.inf
    upper = [x for x in stable if x > catch]
    return SuppressionPoint(force, residual, catch, upper[0] if upper else None, cycles)


#: Bisection steps (in log X) of :func:`simulated_suppression_point` on the catch amplitude in [0.8, 1.25] × the
#: closed form's: the bracket shrinks to a ratio 1.5625^(1/2⁷) ≈ 1.0035, the midpoint within 0.2 % of the cycle.
_CATCH_BISECTIONS = 7


def _settled(system: CoupledSystem, amplitude: float) -> float:
    from frictiondamper_ros.physics.coupled.runs import simulate_limit_cycle

    # an irregular stick/slip orbit never settles to the tolerance: its mean over the last 200 of 4000 cycles
    return simulate_limit_cycle(system, amplitude, tolerance=1e-5, max_cycles=4000).amplitude


def _simulated_catch(system: CoupledSystem, predicted: float, residual: float) -> float:
    """The unstable cycle, bracketed by simulated squeals that fall to X_res (below it) or grow away (above)."""
    low, high = 0.8 * predicted, 1.25 * predicted
    for _ in range(_CATCH_BISECTIONS):
        middle = math.sqrt(low * high)
        if _settled(system, middle) < 0.5 * (middle + residual):
            low = middle
        else:
            high = middle
    return math.sqrt(low * high)


def _trusted(point: SuppressionPoint, amplitude: float) -> bool:
    """Whether the closed form's cycle at ``amplitude`` (one of ``point``'s three, inf/None: no cycle) holds."""
    return all(c.closed_form_holds for c in point.cycles if c.amplitude == amplitude)


def simulated_suppression_point(system: CoupledSystem, normal_force: float | None = None, reason: str = "", *,
                                only_untrusted: bool = False) -> SuppressionPoint:
    """:func:`suppression_point` from the coupled simulator: X_res settled from onset (5 % of the closed form's),
    the catch amplitude by bisection between simulated squeals, the saturated squeal settled from above it.
    ``only_untrusted``: simulate only those of the three whose closed-form cycle is not within 1 %."""
    force = system.normal_force if normal_force is None else normal_force
    closed = suppression_point(system, force)
    forced = with_normal_force(system, force)
    residual, catch, saturated = closed.residual_amplitude, closed.catch_amplitude, closed.saturated_amplitude
    if not (only_untrusted and _trusted(closed, residual)):
        start = residual if math.isfinite(residual) else free_squeal_amplitude(system)
        residual = _settled(forced, 0.05 * start)
    if math.isfinite(closed.catch_amplitude):
        if not (only_untrusted and _trusted(closed, closed.catch_amplitude)):
            catch = _simulated_catch(forced, closed.catch_amplitude, residual)
        if not (only_untrusted and _trusted(closed, closed.saturated_amplitude)):
            saturated = _settled(forced, 1.2 * catch)
    return SuppressionPoint(force, residual, catch, saturated, closed.cycles, "simulator", reason)


def checked_suppression_point(system: CoupledSystem, normal_force: float | None = None) -> SuppressionPoint:
    """:func:`suppression_point` where every limit cycle it reports is within 1 % of the simulator, else the
    simulator's answer for the cycles that are not (:func:`simulated_suppression_point`), with their reasons."""
    closed = suppression_point(system, normal_force)
    reasons = [f"X = {c.amplitude:.4g} m {c.reason}" for c in closed.cycles if not c.closed_form_holds]
    if not reasons:
        return closed
    return simulated_suppression_point(system, normal_force, "; ".join(reasons), only_untrusted=True)


@dataclass(frozen=True)
class SuppressionCondition:
    """Whether a normal force tracking N_opt(X) drives the squeal down to the actuator's minimum force.

    Attributes
    ----------
    holds : bool
        π m ω â ≥ π (c_n − c_w) at the tracked force (ω the loaded frequency; â = e_d / π for an undamped ring).
    ring_capacity : float
        π m ω â [N s/m]: π × the ring at the tracked force as an equivalent viscous coefficient (E = π c ω X²).
    wheel_excess : float
        π (c_n − c_w) [N s/m].
    optimal_force_per_metre : float
        N_opt / X [N/m].
    minimum_force : float
        N_min [N], the actuator's smallest force.
    handover_amplitude : float
        X where N_opt(X) = N_min [m]; below it the force stays at N_min.
    final_amplitude : float
        Where the squeal ends [m]: X_res(N_min) when the condition holds; otherwise the amplitude at which tracking
        stalls, E_in − E_wheel = E_ring,max (with saturation), or inf (none: the squeal grows).
    capacity_error : float
        Relative error bound of ``ring_capacity`` against the simulator [-]: f_d m/M (the wheel's harmonics under the
        ring's friction square wave; measured 0.7-1.3 % at f_d = 0.43, M/m = 30).
    method : {"closed form", "simulator"}
        Where ``holds`` and ``final_amplitude`` come from (``checked``: the simulator where the closed form is not
        within 1 %: a margin inside ``capacity_error``, or a stall amplitude it moves by more than 1 %).
    reason : str
        Why the simulator was used ("" for the closed form).
    """

    holds: bool
    ring_capacity: float
    wheel_excess: float
    optimal_force_per_metre: float
    minimum_force: float
    handover_amplitude: float
    final_amplitude: float
    capacity_error: float = 0.0
    method: str = "closed form"
    reason: str = ""


def suppression_condition(system: CoupledSystem, minimum_force: float, *,
                          checked: bool = False) -> SuppressionCondition:
    """The tracking condition π m ω â ≥ π (c_n − c_w) and where the tracked squeal ends (N_min [N]).

    The force tracks N_opt(X) of the bare wheel's frequency (as :func:`~.runs.track_optimal_force` does), so the
    ring works at one f_s at every amplitude; ω and â are the harmonic balance's there. ``checked``: X_res(N_min)
    from :func:`checked_suppression_point` (the simulator where the closed form is not within 1 %).
    """
    n_min = require_in_range("minimum_force", minimum_force, 0.0, math.inf, low_inclusive=False,
                             high_inclusive=False, unit="N")
    wheel = system.wheel
    best = optimal(system.damper, Excitation(wheel.natural_frequency, 1.0))
    tracked = _loaded(system, 1.0, best.optimal_normal_force)  # N / X is what sets f_s: X = 1 m stands for any X
    capacity = math.pi * system.damper.mass * tracked.angular_frequency * tracked.quadrature
    excess = math.pi * (system.self_excitation_coefficient - wheel.damping_coefficient)
    holds = capacity >= excess
    handover = n_min / best.optimal_normal_force
    error = system.damper.gamma * tracked.f_s / system.mass_ratio
    reason = _tracking_verdict(capacity, excess, error)
    if checked and reason:
        return _simulated_tracking(system, n_min, best.optimal_normal_force, capacity, excess, error, reason)
    if holds:
        final = (checked_suppression_point if checked else suppression_point)(system, n_min).residual_amplitude
    else:
        # Tracking stalls where π c_n ω X² · ¾ (ωX/v_s)² = π (c_n − c_w) ω X² − π m ω² â X², i.e. at V below.
        ratio = (excess - capacity) / (math.pi * system.self_excitation_coefficient)
        v_s = system.excitation.saturation_velocity
        final = math.inf if math.isinf(v_s) else v_s * math.sqrt(4.0 / 3.0 * ratio) / tracked.angular_frequency
    return SuppressionCondition(holds, capacity, excess, best.optimal_normal_force, n_min, handover, final, error,
                                reason=reason)


def _tracking_verdict(capacity: float, excess: float, error: float) -> str:
    """"" when the condition's verdict and stall amplitude are within 1 % of the simulator's, else why not."""
    if abs(capacity - excess) <= error * capacity:
        return (f"the ring capacity {capacity:.4g} N s/m is within its {error:.2%} error of π (c_n − c_w) = "
                f"{excess:.4g} N s/m: the verdict needs the simulator")
    stall_error = 0.5 * error * capacity / (excess - capacity) if capacity < excess else 0.0
    if stall_error > 0.01:
        return (f"the stall amplitude ∝ √(excess − capacity) moves by {stall_error:.1%} with the capacity's "
                f"{error:.2%} error")
    return ""


#: Simulated tracking for :func:`suppression_condition`'s fallback: the time [s] from the bare-wheel squeal, and the
#: cycles the final amplitude is averaged over.
_TRACKING_DURATION, _TRACKING_AVERAGE = 0.4, 50


def _simulated_tracking(system: CoupledSystem, n_min: float, per_metre: float, capacity: float, excess: float,
                        error: float, reason: str) -> SuppressionCondition:
    """The tracking condition from :func:`~.runs.track_optimal_force`, started at 95 % of the bare-wheel squeal:
    it holds when the force came down to N_min; the final amplitude is the last cycles' mean."""
    from frictiondamper_ros.physics.coupled.runs import track_optimal_force

    start = free_squeal_amplitude(system)
    start = 0.95 * start if math.isfinite(start) and start > 0.0 else 10.0 * n_min / per_metre
    run = track_optimal_force(system, n_min, start, _TRACKING_DURATION)
    holds = bool(run.normal_force.size and run.normal_force[-1] == n_min)
    final = float(run.amplitude[-_TRACKING_AVERAGE:].mean()) if run.amplitude.size else math.nan
    return SuppressionCondition(holds, capacity, excess, per_metre, n_min, n_min / per_metre, final, error,
                                "simulator", reason)


def with_normal_force(system: CoupledSystem, normal_force: float) -> CoupledSystem:
    """The same system at another normal force [N]."""
    return replace(system, normal_force=normal_force)
