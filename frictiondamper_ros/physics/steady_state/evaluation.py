"""The result of evaluating the damper at one operating point (:class:`Evaluation`), built from the paper's closed
forms or from a periodic orbit of the exact simulator, and one period of a closed-form orbit as segments.

Symbols (López, Busturia & Nijmeijer 2004; errata box): τ = ω0 t; ``f_s`` normalized static friction
μs N / (m ω0² X0) and ``gamma`` = μd/μs (Eq. A.1); ``r`` = ωn/ω0; ``zeta`` the damping ratio; ``e_d`` the energy per
cycle normalized by m ω0² X0² (Eqs. 20, 33). :func:`.solver.solve_steady_state` says which regime holds where.

The Floquet multipliers of the closed-form orbits come from the kernel's monodromy of the symmetric orbits
(:func:`.kernel.sliding_orbit_monodromy`, :func:`.kernel.stick_slip_orbit_monodromy`: Eqs. 12, 13, 15, B.3).

References
----------
I. López, J. M. Busturia, H. Nijmeijer, "Energy dissipation of a friction damper", J. Sound Vib. 278 (2004) 539–561.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from frictiondamper_ros.physics import closed_forms as smd
from frictiondamper_ros.physics import kernel
from frictiondamper_ros.physics.kernel import Segment
from frictiondamper_ros.physics.parameters import OperatingPoint
from frictiondamper_ros.physics.simulation.periodic_orbits import PeriodicOrbit, periodic_orbit
from frictiondamper_ros.physics.steady_state.regimes import RegimeThresholds

__all__ = [
    "ARREST_MARGIN",
    "REGIMES",
    "Evaluation",
    "orbit_evaluation",
    "orbit_segments",
    "sliding_evaluation",
    "stick_slip_evaluation",
    "stick_slip_stable",
    "stuck_evaluation",
    "uncertain_evaluation",
    "with_dynamic_branch",
]

Regime = Literal["stuck", "stick-slip", "sliding", "uncertain"]
#: The regimes :func:`.solver.solve_steady_state` reports.
REGIMES: tuple[str, ...] = ("stuck", "stick-slip", "sliding", "uncertain")

TWO_PI = 2.0 * math.pi
#: A stick-slip arrest with |F_req(τ2)| within this relative margin of f_d counts as unambiguous (roundoff).
ARREST_MARGIN = 1e-12


@dataclass(frozen=True, eq=False)
class Evaluation:
    """Steady state of the damper at one operating point.

    Attributes
    ----------
    point : OperatingPoint
        The operating point (f_s, γ, r, ζ).
    regime : {"stuck", "stick-slip", "sliding", "uncertain"}
        See the module docstring.
    e_d : float
        Energy dissipated per cycle normalized by m ω0² X0², Eqs. (20), (22), (33), (34).
    tau1, tau2 : float or None
        Start and end of the slip phase in which the block moves faster than the base (friction −f_d), in [0, 2π)
        and (τ1, τ1 + π]: break-away and re-stick in stick-slip (Eqs. 2, 4, 27–30), the two friction reversals in
        continuous sliding (τ2 = τ1 + π, Eq. 31). None when stuck.
    switching_instants : tuple of float
        Every event of one orbit period from τ1 on (for the paper's orbits τ1, τ2, τ3 = τ1 + π, τ4 = τ2 + π, Eq. 5;
        τ1, τ1 + π in sliding).
    x1, x2 : float or None
        Block displacement x2/X0 at τ1 and τ2 (x2 = −x1 in sliding).
    friction_threshold : float or None
        Onset of continuous sliding: below it the damper slides continuously under either arrest law. Eq. (8) at
        r = 0, Eq. (38) for r < 1, f_s2 of Eq. (A.8) (generalized to r > 0) when γ < 1. None for r ≥ 1 (no closed
        form; :func:`regime_boundaries` finds it numerically).
    stick_slip_threshold : float or None
        f_s1 of Eq. (A.5) (generalized to r > 0 numerically): from it up to full stick the stick-slip orbit
        re-sticks under either arrest law; equals ``friction_threshold`` when γ = 1. None when no such region exists
        (γ ≲ 0.44, Eq. A.6), for r ≥ 1, or when not computed (``solve_steady_state(..., stick_slip_threshold=False)``).
    sliding_branch_threshold : float or None
        f_r,th / γ (Eq. 38 applied to f_d): continuous sliding under dynamic arrest exists below it. The uncertain
        band is (friction_threshold, min(sliding_branch_threshold, full_stick_threshold)). None for r ≥ 1.
    full_stick_threshold : float
        f_s at and above which a damper at rest never slips: √((1 − r²)² + (2ζr)²).
    floquet_multipliers : numpy.ndarray
        The two eigenvalues (complex) of the monodromy matrix, largest modulus first (Eqs. 12–18, Appendix B).
    stable : bool
        All multipliers inside the unit circle, except the neutral position mode of r = 0 and of a stuck damper
        (multiplier exactly 1, Eqs. 14, 17), which is allowed.
    lockups_per_period : int
        Slip-to-stick transitions per orbit period (2 in the paper's stick-slip, 0 in sliding and when stuck).
    orbit_periods : int
        Period of the orbit in base periods (1 except for sub-harmonic motion, possible for r ≥ 1).
    method : {"closed form", "shooting"}
        How the result was computed.
    arrest : {"either", "static", "dynamic"}
        The arrest law the result holds for ("either" outside the uncertain band).
    sliding, stick_slip : Evaluation or None
        For ``regime == "uncertain"``: the dynamic-arrest (continuous sliding) and static-arrest (stick-slip)
        branches.
    section : tuple of float or None
        (τ, x, v) of a shooting result's orbit at its Poincaré section (the warm start of a shooting at a nearby
        point, :func:`~frictiondamper_ros.physics.steady_state.continued_energy`); None for closed forms.
    """

    point: OperatingPoint
    regime: str
    e_d: float
    tau1: float | None
    tau2: float | None
    switching_instants: tuple[float, ...]
    x1: float | None
    x2: float | None
    friction_threshold: float | None
    stick_slip_threshold: float | None
    sliding_branch_threshold: float | None
    full_stick_threshold: float
    floquet_multipliers: np.ndarray
    stable: bool
    lockups_per_period: int
    orbit_periods: int
    method: str
    arrest: str
    sliding: Evaluation | None = None
    stick_slip: Evaluation | None = None
    section: tuple[float, float, float] | None = None


def orbit_segments(evaluation: Evaluation) -> tuple[Segment, ...]:
    """One period of a closed-form orbit as simulator :class:`~frictiondamper_ros.physics.kernel.Segment` objects.

    The period starts in the middle of the slip phase [τ1, τ2] (the section of Sec. 2.2), so that
    ``floquet.monodromy_matrix(point, orbit_segments(e))`` reproduces ``e.floquet_multipliers``.
    """
    if evaluation.method != "closed form" or evaluation.regime not in ("sliding", "stick-slip"):
        raise ValueError("orbit_segments needs a closed-form sliding or stick-slip evaluation")
    p = evaluation.point
    if evaluation.regime == "sliding":
        return _sliding_segments(p, evaluation.tau1, evaluation.x1)
    return _stick_slip_segments(p, evaluation.tau1, evaluation.tau2, evaluation.x1, evaluation.x2)


def _sliding_segments(point: OperatingPoint, tau1: float, x1: float) -> tuple[Segment, ...]:
    c1 = math.cos(tau1)
    f_d = point.f_d
    tm = tau1 + 0.5 * math.pi
    xm, vm = kernel.slip_state(kernel.slip_constants(point.r, point.zeta), 0.5 * math.pi, x1, c1, -f_d)
    return (
        Segment("slip", -1, tm, tau1 + math.pi, xm, vm, -x1, -c1),
        Segment("slip", 1, tau1 + math.pi, tau1 + TWO_PI, -x1, -c1, x1, c1),
        Segment("slip", -1, tau1 + TWO_PI, tm + TWO_PI, x1, c1, xm, vm),
    )


def _stick_slip_segments(point: OperatingPoint, tau1: float, tau2: float, x1: float, x2: float):
    c1, c2 = math.cos(tau1), math.cos(tau2)
    tm = 0.5 * (tau1 + tau2)
    xm, vm = kernel.slip_state(kernel.slip_constants(point.r, point.zeta), tm - tau1, x1, c1, -point.f_d)
    return (
        Segment("slip", -1, tm, tau2, xm, vm, x2, c2),
        Segment("stick", 0, tau2, tau1 + math.pi, x2, c2, -x1, -c1),
        Segment("slip", 1, tau1 + math.pi, tau2 + math.pi, -x1, -c1, -x2, -c2),
        Segment("stick", 0, tau2 + math.pi, tau1 + TWO_PI, -x2, -c2, x1, c1),
        Segment("slip", -1, tau1 + TWO_PI, tm + TWO_PI, x1, c1, xm, vm),
    )


# --------------------------------------------------------------------------------------------------------------------
# Evaluations from closed forms and from the simulator


def _normalized_phase(tau1: float, tau2: float) -> tuple[float, float]:
    """(τ1, τ2) shifted by a whole number of periods so that τ1 lies in [0, 2π)."""
    shift = TWO_PI * math.floor(tau1 / TWO_PI)
    return tau1 - shift, tau2 - shift


def _threshold_fields(th: RegimeThresholds) -> dict[str, float | None]:
    """The threshold fields of an :class:`Evaluation` from ``th``."""
    return {"friction_threshold": th.friction, "stick_slip_threshold": th.stick_slip,
            "sliding_branch_threshold": th.sliding_branch, "full_stick_threshold": th.full_stick}


def sliding_evaluation(
    point: OperatingPoint, sol: smd.SlidingSolution, th: RegimeThresholds, arrest: str
) -> Evaluation:
    """Evaluation of the continuous-sliding closed form ``sol`` (Eqs. 22, 31–34) under the arrest law ``arrest``."""
    tau1 = sol.tau1
    sc = kernel.slip_constants(point.r, point.zeta)
    multipliers = np.array(kernel.multipliers(kernel.sliding_orbit_monodromy(sc, point.f_d, tau1, sol.x1)))
    return Evaluation(
        point=point, regime="sliding", e_d=sol.e_d, tau1=tau1, tau2=tau1 + math.pi,
        switching_instants=(tau1, tau1 + math.pi), x1=sol.x1, x2=-sol.x1, **_threshold_fields(th),
        floquet_multipliers=multipliers,
        stable=kernel.is_stable(multipliers, point.r == 0.0), lockups_per_period=0, orbit_periods=1,
        method="closed form",
        arrest=arrest,
    )


def _stick_slip_multipliers(point: OperatingPoint, sol: smd.StickSlipSolution) -> tuple[float, float, tuple]:
    """(τ1, τ2, Floquet multipliers) of the symmetric stick-slip orbit ``sol``, τ1 in [0, 2π) (Eqs. 12, 13, 15)."""
    tau1, tau2 = _normalized_phase(sol.tau1, sol.tau2)
    sc = kernel.slip_constants(point.r, point.zeta)
    return tau1, tau2, kernel.multipliers(kernel.stick_slip_orbit_monodromy(sc, point.f_d, tau1, tau2, sol.x1, sol.x2))


def stick_slip_stable(point: OperatingPoint, sol: smd.StickSlipSolution) -> bool:
    """``stick_slip_evaluation(point, sol, ...).stable`` without building the :class:`Evaluation` (half the time: the
    continuations of the r ≥ 1 optimum and of the frequency secant ask only this, several times a window)."""
    return kernel.is_stable(_stick_slip_multipliers(point, sol)[2], point.r == 0.0)


def stick_slip_evaluation(
    point: OperatingPoint, sol: smd.StickSlipSolution, th: RegimeThresholds, arrest: str
) -> Evaluation:
    """Evaluation of the symmetric stick-slip closed form ``sol`` (Eqs. 26–30) under the arrest law ``arrest``."""
    tau1, tau2, values = _stick_slip_multipliers(point, sol)
    multipliers = np.array(values)
    return Evaluation(
        point=point, regime="stick-slip", e_d=sol.e_d, tau1=tau1, tau2=tau2,
        switching_instants=(tau1, tau2, tau1 + math.pi, tau2 + math.pi), x1=sol.x1, x2=sol.x2,
        **_threshold_fields(th), floquet_multipliers=multipliers,
        stable=kernel.is_stable(multipliers, point.r == 0.0), lockups_per_period=2, orbit_periods=1,
        method="closed form",
        arrest=arrest,
    )


def stuck_evaluation(point: OperatingPoint, th: RegimeThresholds) -> Evaluation:
    """Evaluation of a damper that never slips (f_s at or above full stick)."""
    # A velocity perturbation re-sticks at once (S1 of Eq. 13); the position is neutral while the stick holds.
    return Evaluation(
        point=point, regime="stuck", e_d=0.0, tau1=None, tau2=None, switching_instants=(), x1=None, x2=None,
        **_threshold_fields(th), floquet_multipliers=np.array([1.0 + 0j, 0.0 + 0j]), stable=True, lockups_per_period=0,
        orbit_periods=1,
        method="closed form", arrest="either",
    )


def orbit_evaluation(orbit: PeriodicOrbit, th: RegimeThresholds, arrest: str) -> Evaluation:
    """Evaluation from a shooting result; τ1 is the start of the first slip with friction −f_d."""
    segments = orbit.segments
    tau1 = tau2 = x1 = x2 = None
    # The first slip with friction −f_d that starts at an event (not the section cut), else the first one.
    candidates = [s for s in segments if s.kind == "slip" and s.direction == -1]
    whole = [s for s in candidates if s.tau_start > orbit.tau_section]
    if candidates:
        seg = (whole or candidates)[0]
        tau1, tau2, x1, x2 = seg.tau_start, seg.tau_end, seg.x_start, seg.x_end
    events: tuple[float, ...] = ()
    if tau1 is not None:
        span = TWO_PI * orbit.periods
        raw = sorted({round((s.tau_end - tau1) % span, 13) for s in segments[:-1]} | {0.0})
        tau1, tau2 = _normalized_phase(tau1, tau2)
        events = tuple(tau1 + t for t in raw)
    return Evaluation(
        point=orbit.point, regime=orbit.regime, e_d=float(orbit.e_d), tau1=tau1, tau2=tau2, switching_instants=events,
        x1=x1, x2=x2,
        **_threshold_fields(th), floquet_multipliers=np.asarray(orbit.floquet_multipliers, dtype=complex),
        stable=bool(orbit.stable),
        lockups_per_period=int(orbit.lockups_per_period), orbit_periods=int(orbit.periods), method="shooting",
        arrest=arrest, section=(float(orbit.tau_section), float(orbit.x_section), float(orbit.v_section)),
    )


def uncertain_evaluation(stick: Evaluation, slide: Evaluation) -> Evaluation:
    """The "uncertain" result of Appendix A: the stick-slip (static-arrest) branch's numbers, both branches kept."""
    return Evaluation(
        point=stick.point, regime="uncertain", e_d=stick.e_d, tau1=stick.tau1, tau2=stick.tau2,
        switching_instants=stick.switching_instants, x1=stick.x1, x2=stick.x2,
        friction_threshold=stick.friction_threshold,
        stick_slip_threshold=stick.stick_slip_threshold, sliding_branch_threshold=stick.sliding_branch_threshold,
        full_stick_threshold=stick.full_stick_threshold,
        floquet_multipliers=stick.floquet_multipliers, stable=stick.stable,
        lockups_per_period=stick.lockups_per_period, orbit_periods=stick.orbit_periods,
        method=stick.method if stick.method == slide.method else "closed form + shooting", arrest="static",
        sliding=slide, stick_slip=stick,
    )




def with_dynamic_branch(point: OperatingPoint, th: RegimeThresholds, static: Evaluation) -> Evaluation:
    """γ < 1: the static-arrest result ``static`` combined with the dynamic-arrest steady state from rest (shooting):
    one result under either law when they agree, else "uncertain" with both branches."""
    dynamic = periodic_orbit(point, arrest="dynamic")
    same = static.regime == dynamic.regime and abs(static.e_d - dynamic.e_d) <= 1e-9 * (1.0 + static.e_d)
    if same:
        return dataclasses.replace(static, arrest="either")
    return uncertain_evaluation(static, orbit_evaluation(dynamic, th, "dynamic"))


