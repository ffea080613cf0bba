"""Public non-dimensional API of the ring-damper model: one operating point in, regime, e_d and stability out.

Symbols (López, Busturia & Nijmeijer 2004; errata box): τ = ω0 t; ``f_s`` normalized static friction
μs N / (m ω0² X0) and ``gamma`` = μd/μs (Eq. A.1); ``r`` = ωn/ω0; ``zeta`` the damping ratio; ``e_d`` the energy per
cycle normalized by m ω0² X0² (Eqs. 20, 33). The damper slips under f_d = γ f_s and sticks while the friction the
stick needs, F_req = −sin τ + 2ζr cos τ + r² x, satisfies |F_req| ≤ f_s.

Regimes are those of the steady state reached from rest (the damper stuck to the wheel when squeal starts):

- ``"stuck"``: f_s ≥ √((1 − r²)² + (2ζr)²) (= 1 at r = 0, Eq. 2): no relative motion, e_d = 0;
- ``"sliding"``: continuous sliding, below ``friction_threshold`` (Eq. 8 / 38, f_s2 of Eq. A.8 when γ < 1);
- ``"stick-slip"``: two lock-ups per cycle for r < 1 (more are possible for r ≥ 1);
- ``"uncertain"`` (γ < 1 only, Appendix A): both a stick-slip and a continuous-sliding steady state exist, and
  which one the damper settles in depends on the friction law at the instants of zero relative velocity where
  f_d < |F_req| ≤ f_s. Static arrest (stiction re-established there, classical Coulomb) gives the stick-slip branch,
  the lower curve of Fig. 9; dynamic arrest (only f_d available) lets a sliding damper slide through, giving the
  continuous-sliding branch, the upper curve. Both branches are returned (``sliding``, ``stick_slip``); the
  top-level numbers are the stick-slip (static) branch's, the lower, conservative value.

  The paper's band is f_s2 < f_s < f_s1 (Eqs. A.5, A.8): there the stick-slip orbit exists only under static
  arrest. But the sliding branch exists under dynamic arrest for every f_d = γ f_s below the threshold of Eq. (38),
  i.e. up to f_s = f_r,th / γ > f_s1 (0.7672 against f_s1 = 0.7557 for γ = 0.7, r = 0), where it coexists with the
  stick-slip orbit (which re-sticks under either law above f_s1): a damper at rest settles in stick-slip, one
  already sliding keeps sliding, and for r > 0 even the transient from rest can end in sliding (checked against the
  simulator in the tests). So "uncertain" is reported on f_s2 < f_s < min(f_r,th / γ, full stick), and f_s1 is
  given as ``stick_slip_threshold``.

Where the paper's closed forms hold (r < 1) they are used: Eqs. (22)/(34) for sliding, the boundary conditions
(27)–(30) solved by Newton's method on the closed-form slip solution (26) for stick-slip (microseconds to tens of
microseconds). For r ≥ 1 stick-slip, a transient from rest of one to a few base periods by the exact simulator,
and where it reaches the symmetric two-lock-up orbit, that orbit from the same boundary conditions (Newton seeded
with the transient; for the optimum search also symmetric orbits with more lock-ups per period, r ≳ 4, by
Newton on the half-period lock-up map). Elsewhere (other orbits, or a failed Newton solve) the exact simulator's
Newton shooting
(:func:`.simulator.periodic_orbit`) is used. Floquet multipliers come from the monodromy
matrix built from the switching instants with the saltation matrices of Appendix B (Eqs. 12, 13, 15, B.3).

References
----------
I. López, J. M. Busturia, H. Nijmeijer, "Energy dissipation of a friction damper", J. Sound Vib. 278 (2004) 539–561.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy.optimize import minimize_scalar

from frictiondamper_ros.physics import kernel, moving_base
from frictiondamper_ros.physics import spring_mass_damper as smd
from frictiondamper_ros.physics.kernel import Segment
from frictiondamper_ros.physics.parameters import OperatingPoint, require_in_range
from frictiondamper_ros.physics.periodic_orbits import PeriodicOrbit, PeriodicOrbitNotFoundError, periodic_orbit
from frictiondamper_ros.physics.simulator import (
    FrictionConstants,
    friction_constants,
    propagate,
    segment_budget,
    segment_energy,
    transient_period,
)

__all__ = [
    "REGIMES",
    "BranchOptimum",
    "Evaluation",
    "Optimum",
    "RegimeBoundaries",
    "evaluate",
    "optimum",
    "orbit_segments",
    "regime_boundaries",
]

Regime = Literal["stuck", "stick-slip", "sliding", "uncertain"]
#: The regimes :func:`evaluate` reports.
REGIMES: tuple[str, ...] = ("stuck", "stick-slip", "sliding", "uncertain")

TWO_PI = 2.0 * math.pi
#: Closed forms are used below this frequency ratio for stick-slip (the paper's range, Sec. 2.1).
_PAPER_MAX_RATIO = smd.PAPER_MAX_RATIO
#: A stick-slip arrest with |F_req(τ2)| within this relative margin of f_d counts as unambiguous (roundoff).
_ARREST_MARGIN = 1e-12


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
        (γ ≲ 0.44, Eq. A.6), for r ≥ 1, or when not computed (``evaluate(..., stick_slip_threshold=False)``).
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


@dataclass(frozen=True)
class _Thresholds:
    friction: float | None
    stick_slip: float | None
    sliding_branch: float | None
    full_stick: float


def _closed_form_multipliers(point: OperatingPoint, segments: tuple[Segment, ...]) -> np.ndarray:
    """Floquet multipliers (Sec. 2.2) of a closed-form orbit from the kernel's monodromy product (Eqs. 12, B.3)."""
    sc = kernel.slip_constants(point.r, point.zeta)
    return np.array(kernel.multipliers(kernel.monodromy(sc, point.f_d, segments)))


def orbit_segments(evaluation: Evaluation) -> tuple[Segment, ...]:
    """One period of a closed-form orbit as simulator :class:`~.simulator.Segment` objects.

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


def _normalize(tau1: float, tau2: float) -> tuple[float, float]:
    shift = TWO_PI * math.floor(tau1 / TWO_PI)
    return tau1 - shift, tau2 - shift


def _fields(th: _Thresholds) -> dict[str, float | None]:
    return {"friction_threshold": th.friction, "stick_slip_threshold": th.stick_slip,
            "sliding_branch_threshold": th.sliding_branch, "full_stick_threshold": th.full_stick}


def _sliding_evaluation(point: OperatingPoint, sol: smd.SlidingSolution, th: _Thresholds, arrest: str) -> Evaluation:
    tau1 = sol.tau1
    multipliers = _closed_form_multipliers(point, _sliding_segments(point, tau1, sol.x1))
    return Evaluation(
        point=point, regime="sliding", e_d=sol.e_d, tau1=tau1, tau2=tau1 + math.pi,
        switching_instants=(tau1, tau1 + math.pi), x1=sol.x1, x2=-sol.x1, **_fields(th),
        floquet_multipliers=multipliers,
        stable=kernel.is_stable(multipliers, point.r == 0.0), lockups_per_period=0, orbit_periods=1,
        method="closed form",
        arrest=arrest,
    )


def _stick_slip_evaluation(
    point: OperatingPoint, sol: smd.StickSlipSolution, th: _Thresholds, arrest: str
) -> Evaluation:
    tau1, tau2 = _normalize(sol.tau1, sol.tau2)
    multipliers = _closed_form_multipliers(point, _stick_slip_segments(point, tau1, tau2, sol.x1, sol.x2))
    return Evaluation(
        point=point, regime="stick-slip", e_d=sol.e_d, tau1=tau1, tau2=tau2,
        switching_instants=(tau1, tau2, tau1 + math.pi, tau2 + math.pi), x1=sol.x1, x2=sol.x2,
        **_fields(th), floquet_multipliers=multipliers,
        stable=kernel.is_stable(multipliers, point.r == 0.0), lockups_per_period=2, orbit_periods=1,
        method="closed form",
        arrest=arrest,
    )


def _stuck_evaluation(point: OperatingPoint, th: _Thresholds) -> Evaluation:
    # A velocity perturbation re-sticks at once (S1 of Eq. 13); the position is neutral while the stick holds.
    return Evaluation(
        point=point, regime="stuck", e_d=0.0, tau1=None, tau2=None, switching_instants=(), x1=None, x2=None,
        **_fields(th), floquet_multipliers=np.array([1.0 + 0j, 0.0 + 0j]), stable=True, lockups_per_period=0,
        orbit_periods=1,
        method="closed form", arrest="either",
    )


def _orbit_evaluation(orbit: PeriodicOrbit, th: _Thresholds, arrest: str) -> Evaluation:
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
        tau1, tau2 = _normalize(tau1, tau2)
        events = tuple(tau1 + t for t in raw)
    return Evaluation(
        point=orbit.point, regime=orbit.regime, e_d=float(orbit.e_d), tau1=tau1, tau2=tau2, switching_instants=events,
        x1=x1, x2=x2,
        **_fields(th), floquet_multipliers=np.asarray(orbit.floquet_multipliers, dtype=complex),
        stable=bool(orbit.stable),
        lockups_per_period=int(orbit.lockups_per_period), orbit_periods=int(orbit.periods), method="shooting",
        arrest=arrest,
    )


def _uncertain(stick: Evaluation, slide: Evaluation) -> Evaluation:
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


@functools.lru_cache(maxsize=4096)
def _stick_slip_threshold_cached(gamma: float, r: float, zeta: float) -> float | None:
    try:
        return smd.stick_slip_threshold(gamma, r, zeta)
    except smd.ClosedFormError:
        return None


def _thresholds(point: OperatingPoint, with_fs1: bool) -> _Thresholds:
    full = smd.full_stick_threshold(point.r, point.zeta)
    if point.r >= _PAPER_MAX_RATIO:
        return _Thresholds(None, None, None, full)
    if point.r == 0.0:
        f_s2 = moving_base.sliding_threshold(point.gamma)
        f_th = moving_base.FRICTION_THRESHOLD
    else:
        f_s2 = smd.sliding_threshold(point.gamma, point.r, point.zeta)
        f_th = f_s2 if point.gamma == 1.0 else smd.friction_threshold(point.r, point.zeta)
    if point.gamma == 1.0:
        f_s1 = f_s2
    elif with_fs1:
        f_s1 = _stick_slip_threshold_cached(point.gamma, point.r, point.zeta)
    else:
        f_s1 = None
    return _Thresholds(f_s2, f_s1, f_th / point.gamma, full)


def _shooting(point: OperatingPoint, th: _Thresholds) -> Evaluation:
    if point.r >= _PAPER_MAX_RATIO:
        fast = _symmetric_orbit_from_rest(point, th)
        if fast is not None:
            return fast
    static = periodic_orbit(point, arrest="static")
    if point.gamma == 1.0:
        return _orbit_evaluation(static, th, "either")
    return _with_dynamic_branch(point, th, _orbit_evaluation(static, th, "static"))


def _with_dynamic_branch(point: OperatingPoint, th: _Thresholds, static: Evaluation) -> Evaluation:
    """γ < 1: the static-arrest result ``static`` combined with the dynamic-arrest steady state from rest (shooting):
    one result under either law when they agree, else "uncertain" with both branches."""
    dynamic = periodic_orbit(point, arrest="dynamic")
    same = static.regime == dynamic.regime and abs(static.e_d - dynamic.e_d) <= 1e-9 * (1.0 + static.e_d)
    if same:
        return dataclasses.replace(static, arrest="either")
    return _uncertain(static, _orbit_evaluation(dynamic, th, "dynamic"))


#: Base periods of the transient from rest simulated, at most, before the symmetric orbit is solved for (r ≥ 1).
_FROM_REST_PERIODS = 4
#: Base periods of the transient without two lock-ups after which the symmetric orbit is given up (the caller
#: shoots, which is exact, so an early give-up costs time but never changes a result): beyond r ≈ 4 orbits with
#: four lock-ups per period coexist, and their transients do not turn into two-lock-up ones.
_FROM_REST_MISSES = 2
#: The transient's stroboscopic state must lie this close (max-norm, relative to 1 + |x| + |v|) to the symmetric
#: orbit's: the trigger of :func:`.simulator.periodic_orbit`, which starts Newton shooting once two consecutive
#: stroboscopic states agree this well.
_FROM_REST_CLOSENESS = 0.05


def _orbit_state(point: OperatingPoint, sol: smd.StickSlipSolution, tau: float) -> tuple[float, float, int]:
    """(x, v, s) of the symmetric stick-slip orbit at τ (s the slip direction, 0 while stuck), by the half-wave
    symmetry x(τ + π) = −x(τ) (Eq. 5) from the slip (26) on [τ1, τ2] and the stick x = x2 + sin τ − sin τ2."""
    phase = (tau - sol.tau1) % TWO_PI
    sign = 1.0
    if phase >= math.pi:
        phase -= math.pi
        sign = -1.0
    if phase <= sol.tau2 - sol.tau1:
        sc = kernel.slip_constants(point.r, point.zeta)
        x, v = kernel.slip_state(sc, phase, sol.x1, math.cos(sol.tau1), -point.f_d)
        return sign * x, sign * v, -int(sign)
    at = sol.tau1 + phase
    return sign * (sol.x2 + math.sin(at) - math.sin(sol.tau2)), sign * math.cos(at), 0


def _symmetric_orbit_from_rest(point: OperatingPoint, th: _Thresholds, static_only: bool = False,
                               lockup_orbits: bool = False) -> Evaluation | _LockupOrbit | None:
    """r ≥ 1 stick-slip without Newton shooting: a few base periods of the exact transient from rest, then the
    symmetric two-lock-up orbit (boundary conditions 27–30, Newton seeded with the transient's last slip phase).

    Accepted only when that orbit is valid (:func:`.spring_mass_damper.stick_slip_solution`) and stable, and the
    transient has reached it: its stroboscopic state within ``_FROM_REST_CLOSENESS`` of the orbit's, in the same
    phase (stuck, or slipping the same way), with two lock-ups in its last period (the first period is simulated
    only up to its second lock-up, compared with the orbit's lock-up: the state at the same event, within the same
    closeness in x, v and τ, which skips the rest of the period). That is the test on which
    :func:`.simulator.periodic_orbit` hands a transient over to Newton shooting, made against the orbit itself;
    the result is the orbit that shooting from rest converges to (checked against it in the tests), computed in a
    fraction of the time. For γ < 1 the result holds under either arrest law when no arrest of the transient or of
    the orbit fell in the band f_d < |F_req| ≤ f_s where the laws differ (the dynamic-arrest motion from rest is
    then the same); otherwise the dynamic-arrest branch is shot from rest (not with ``static_only``: then the
    static-arrest result alone). With ``lockup_orbits`` (static arrest only), a period of the transient without
    two lock-ups hands its longest complete stick phase to :func:`_lockup_orbit` (any number of lock-ups per half
    period), accepted under the same closeness test; the result is then a :class:`_LockupOrbit`. None when any
    condition fails (the caller shoots).
    """
    f_s, f_d, gamma, r, zeta = point.f_s, point.f_d, point.gamma, point.r, point.zeta
    k, c = r * r, 2.0 * zeta * r
    limit = f_d * (1.0 + _ARREST_MARGIN)
    ambiguous = False
    tau, x, v, stuck = 0.0, 0.0, 1.0, True
    misses = 0
    for period in range(_FROM_REST_PERIODS):
        # The first period only up to its second lock-up (not for lock-up orbits, whose transients need longer).
        segments = transient_period(point, tau, x, v, stuck, max_lockups=0 if lockup_orbits or period else 2)
        lockups = 0
        seed = None
        for before, after in itertools.pairwise(segments):
            if before.kind == "slip" and after.kind == "stick":
                lockups += 1
                force = -math.sin(before.tau_end) + c * math.cos(before.tau_end) + k * before.x_end
                ambiguous = ambiguous or abs(force) > limit
        for before, seg, after in zip(segments, segments[1:], segments[2:], strict=False):
            if before.kind == "stick" and seg.kind == "slip" and after.kind == "stick":  # a whole slip phase
                if seg.direction == -1:
                    seed = (seg.tau_start, seg.tau_end, seg.x_start)
                else:  # its mirror image, Eq. (5)
                    seed = (seg.tau_start - math.pi, seg.tau_end - math.pi, -seg.x_start)
        last = segments[-1]
        if lockup_orbits and (lockups != 2 or seed is None):
            orbit = _lockup_orbit_after(point, segments)
            if orbit is not None:
                return orbit
        tau, x, v, stuck = last.tau_end, last.x_end, last.v_end, last.kind == "stick"
        if lockups != 2 or seed is None:
            misses += 1
            if misses == _FROM_REST_MISSES:  # another kind of orbit (more lock-ups): leave it to shooting now
                return None
            continue
        try:
            sol = smd.stick_slip_solution(f_s, gamma, r, zeta, seed=seed)
        except smd.ClosedFormError:
            continue
        if last.duration == 0.0:  # ended at a lock-up: compare with the orbit's lock-up (τ2, x2) or its mirror
            sign = 1.0 if abs((tau - sol.tau2 + math.pi) % TWO_PI - math.pi) <= 0.5 * math.pi else -1.0
            tau_o = sol.tau2 + (0.0 if sign > 0.0 else math.pi)
            shift = (tau - tau_o + math.pi) % TWO_PI - math.pi
            x_o, v_o = sign * sol.x2, math.cos(tau - shift)
            if abs(shift) > _FROM_REST_CLOSENESS:
                continue
        else:
            x_o, v_o, s_o = _orbit_state(point, sol, tau)
            if (0 if stuck else last.direction) != s_o:
                continue
        if max(abs(x - x_o), abs(v - v_o)) > _FROM_REST_CLOSENESS * (1.0 + abs(x) + abs(v)):
            continue
        unambiguous = gamma == 1.0 or (not ambiguous and sol.arrest_force <= limit)
        result = _stick_slip_evaluation(point, sol, th, "either" if unambiguous else "static")
        if not result.stable:
            return None
        return result if unambiguous or static_only else _with_dynamic_branch(point, th, result)
    return None


#: Newton iterations on the half-period lock-up map, at most (from the first transient period: about four).
_LOCKUP_ITERATIONS = 10
#: Largest λ of an accepted lock-up orbit (closer to 1 the transient may not settle on it: shooting decides).
_LOCKUP_MAX_MULTIPLIER = 0.99


@dataclass(frozen=True)
class _LockupOrbit:
    """A symmetric stick-slip orbit (x(τ + π) = −x(τ), Eq. 5) with ``lockups`` lock-ups per half period, as a fixed
    point of the half-period lock-up map (:func:`_lockup_orbit`).

    ``tau`` is an instant of one of its stick phases and ``c`` that stick's constant C = r² (x − sin τ) (while stuck
    x' = cos τ, so x − sin τ is constant: the state is one number); ``hold`` is less than the time from the lock-up
    ending the half period to the next break-away. ``multiplier`` is the nonzero Floquet multiplier λ = M'(C)²
    (the other is 0: a lock-up loses the velocity perturbation, Eq. 13)."""

    tau: float
    c: float
    hold: float
    lockups: int
    e_d: float
    multiplier: float

    regime = "stick-slip"


def _lockup_map(co: FrictionConstants, point: OperatingPoint, tau: float, c: float,
                hold: float) -> tuple[float, float, int, float] | None:
    """Half-period lock-up map M: stuck at ``tau`` with stick constant ``c``, the exact motion (static arrest) up to
    τ + π + ``hold``. Returns (M(c), M'(c), lock-ups on the way, half-period energy), M(c) the stick constant of the
    stick phase entered by the last lock-up, or None unless the motion starts stuck and ends in a stick entered
    within ``hold`` of τ + π (the mirror image of the starting stick).

    M'(c) is the (x, x) entry of the monodromy product over these segments (transition and saltation matrices,
    Appendix B): a stuck start has no velocity perturbation, and at the fixed end time δC' = r² δx."""
    x = c / co.slip.k + math.sin(tau)
    segments = propagate(co, "static", tau, x, math.cos(tau), True, tau + math.pi + hold, segment_budget(1, co),
                          1e-15)
    first, last = segments[0], segments[-1]
    if first.kind != "stick" or first.tau_start != tau or last.kind != "stick" or len(segments) < 3:
        return None
    if abs(last.tau_start - (tau + math.pi)) >= hold:
        return None
    lockups = sum(1 for s in segments[1:] if s.kind == "stick")
    energy = sum(segment_energy(co.f_d, s) for s in segments)
    derivative = kernel.monodromy(co.slip, co.f_d, segments)[0]
    return co.slip.k * (last.x_start - math.sin(last.tau_start)), derivative, lockups, energy


def _lockup_orbit(point: OperatingPoint, tau: float, c: float, hold: float, lockups: int | None = None,
                  within: float = math.inf) -> _LockupOrbit | None:
    """The symmetric stick-slip orbit whose half-period lock-up map M has the fixed point M(C) = −C near ``c``
    (stuck at ``tau``), by Newton's method on C + M(C) with M' from the monodromy product (:func:`_lockup_map`).

    Any number of lock-ups per half period (``lockups`` if given, else whatever the first map evaluation finds):
    the four-lock-up orbits of r ≳ 4 are found in three half periods instead of Newton shooting on the full 2-D
    map. The fixed point is the orbit of a stick phase with that C: the block breaks away at the same instant
    whenever it locked up, so starting stuck at ``tau`` (inside the stick) gives the same motion. Converged when the
    residual is at the rounding level of the events (1e-13 of 1 + |x| in x = C/r² + sin τ), inside shooting's
    1e-12. The Floquet multipliers are λ = M'(C)² (the full-period map is M applied twice with the sign flip of
    Eq. 5) and 0. None when the map changes its lock-up count, Newton does not converge, or the orbit is not
    clearly stable (λ > ``_LOCKUP_MAX_MULTIPLIER``), or when the first Newton step exceeds ``within`` (the
    caller needs a fixed point within that distance of ``c``)."""
    co = friction_constants(point)
    if co.slip.k == 0.0 or not hold > 0.0:
        return None
    for _ in range(_LOCKUP_ITERATIONS):
        step = _lockup_map(co, point, tau, c, hold)
        if step is None or (lockups is not None and step[2] != lockups):
            return None
        m, slope, lockups, energy = step
        residual = c + m
        if abs(residual) <= 1e-13 * co.slip.k * (1.0 + abs(c / co.slip.k + math.sin(tau))):
            multiplier = slope * slope
            if not multiplier <= _LOCKUP_MAX_MULTIPLIER:
                return None
            return _LockupOrbit(tau, c, hold, lockups, 2.0 * energy, multiplier)
        if not math.isfinite(residual) or slope == -1.0:
            return None
        step_c = residual / (1.0 + slope)
        if abs(step_c) > within:
            return None
        within = math.inf
        c -= step_c
    return None


def _lockup_orbit_after(point: OperatingPoint, segments: list[Segment]) -> _LockupOrbit | None:
    """The symmetric lock-up orbit (:func:`_lockup_orbit`) seeded at the longest complete stick phase of one period
    of a transient from rest, accepted when the transient's stick constant there lies within
    ``_FROM_REST_CLOSENESS`` (in x, relative to 1 + |x| + |v|) of the orbit's: the hand-over test of
    :func:`.simulator.periodic_orbit`, made against the orbit itself, so that the orbit is the one shooting from
    rest converges to (checked against it in the tests). None otherwise."""
    seed = None
    for before, after in itertools.pairwise(segments[:-1]):
        # A lock-up and the whole stick phase after it: the longest (the widest margin ``hold``, and the same stick
        # of the orbit at nearby f_s, whose constants the optimum search extrapolates).
        if before.kind == "slip" and after.kind == "stick" and (seed is None or after.duration > seed.duration):
            seed = after
    if seed is None:
        return None
    k = point.r * point.r
    c = k * (seed.x_start - math.sin(seed.tau_start))
    closeness = _FROM_REST_CLOSENESS * k * (1.0 + abs(seed.x_start) + abs(seed.v_start))
    orbit = _lockup_orbit(point, seed.tau_start, c, 0.5 * seed.duration, within=closeness)
    if orbit is None or abs(orbit.c - c) > closeness:
        return None
    return orbit


def _closed_form(point: OperatingPoint, th: _Thresholds) -> Evaluation:
    f_s, gamma, r, zeta = point.f_s, point.gamma, point.r, point.zeta
    f_d = point.f_d
    if r < _PAPER_MAX_RATIO:
        if f_s < th.friction:  # continuous sliding under either arrest law
            return _sliding_evaluation(point, smd.sliding_solution(f_d, r, zeta), th, "either")
        sol = smd.stick_slip_solution(f_s, gamma, r, zeta)
        unambiguous = sol.arrest_force <= f_d * (1.0 + _ARREST_MARGIN)  # re-sticks under either law (f_s ≥ f_s1)
        if gamma == 1.0:
            return _stick_slip_evaluation(point, sol, th, "either")
        stick = _stick_slip_evaluation(point, sol, th, "either" if unambiguous else "static")
        try:  # continuous sliding under f_d passes its reversals under dynamic arrest while f_d < Eq. (38)
            slide = _sliding_evaluation(point, smd.sliding_solution(f_d, r, zeta), th, "dynamic")
        except smd.ClosedFormError:
            if unambiguous:
                return stick
            slide = _orbit_evaluation(periodic_orbit(point, arrest="dynamic"), th, "dynamic")
        return _uncertain(stick, slide)
    # r ≥ 1: the symmetric continuous-sliding solution, where it exists and passes its reversals under static
    # friction, is the steady state the simulator reaches (checked in test_physics_model.py); anything else shoots.
    sol = smd.sliding_solution(f_d, r, zeta)
    if sol.arrest_force <= f_s:
        raise smd.ClosedFormError("the sliding reversal sticks under static friction")
    return _sliding_evaluation(point, sol, th, "either")


def evaluate(point: OperatingPoint, *, stick_slip_threshold: bool = True) -> Evaluation:
    """Regime, energy per cycle, switching instants, thresholds and Floquet multipliers at one operating point.

    Parameters
    ----------
    point : OperatingPoint
        Non-dimensional operating point (f_s, γ, r, ζ).
    stick_slip_threshold : bool
        Compute f_s1 (γ < 1, 0 < r < 1: a root search of ~1 ms, cached per (γ, r, ζ)). Pass False when only e_d and
        the regime are needed.

    Returns
    -------
    Evaluation
        ``method`` says whether closed forms or shooting produced it.

    Raises
    ------
    PeriodicOrbitNotFoundError
        Only off the paper's range, when the shooting finds no periodic steady state (quasi-periodic motion).
    """
    if not isinstance(point, OperatingPoint):
        raise ValueError(f"point must be an OperatingPoint, got {type(point).__name__}")
    th = _thresholds(point, stick_slip_threshold)
    if point.f_s >= th.full_stick:
        return _stuck_evaluation(point, th)
    try:
        return _closed_form(point, th)
    except smd.ClosedFormError:
        return _shooting(point, th)


@dataclass(frozen=True)
class RegimeBoundaries:
    """Regime boundaries in f_s for a damper (γ, r, ζ), from closed forms or from the simulator.

    Attributes
    ----------
    sliding_onset : float
        f_s below which a damper at rest settles in continuous sliding (static arrest): Eq. (38) / (A.8) for r < 1.
    full_stick : float
        √((1 − r²)² + (2ζr)²): at and above it a damper at rest never slips.
    method : str
        "closed form" or "numerical (bisection on the simulator)".
    """

    sliding_onset: float
    full_stick: float
    method: str


@functools.lru_cache(maxsize=256)
def _regime_boundaries(gamma: float, r: float, zeta: float) -> RegimeBoundaries:
    full = smd.full_stick_threshold(r, zeta)
    if r < _PAPER_MAX_RATIO:
        onset = moving_base.sliding_threshold(gamma) if r == 0.0 else smd.sliding_threshold(gamma, r, zeta)
        return RegimeBoundaries(min(onset, full), full, "closed form")

    def sliding(f: float) -> bool:
        try:
            return periodic_orbit(OperatingPoint(f, gamma, r, zeta), arrest="static").regime == "sliding"
        except PeriodicOrbitNotFoundError:
            return False

    low, high = 0.0, full
    if not sliding(1e-6 * full):
        return RegimeBoundaries(0.0, full, "numerical (bisection on the simulator)")
    low = 1e-6 * full
    while high - low > 1e-10 * full:
        mid = 0.5 * (low + high)
        if sliding(mid):
            low = mid
        else:
            high = mid
    return RegimeBoundaries(low, full, "numerical (bisection on the simulator)")


def regime_boundaries(gamma: float = 1.0, r: float = 0.0, zeta: float = 0.0) -> RegimeBoundaries:
    """Onset of continuous sliding and of full stick in f_s (the thresholds of Eqs. 8, 38, A.8 generalized).

    Closed form for r < 1. For r ≥ 1 the onset of sliding is found by bisection (to 1e-10 relative) on the regime
    of the simulator's steady state from rest, assuming a single sliding/non-sliding boundary (as the simulations
    show for r ≤ 3); about 35 shootings, tens of milliseconds, cached per (γ, r, ζ).
    """
    gamma = require_in_range("gamma", gamma, 0.0, 1.0, low_inclusive=False)
    r = require_in_range("ratio", r, 0.0, math.inf)
    zeta = require_in_range("damping_ratio", zeta, 0.0, 1.0, high_inclusive=False)
    return _regime_boundaries(gamma, r, zeta)


# --------------------------------------------------------------------------------------------------------------------
# Optimum friction


@dataclass(frozen=True)
class BranchOptimum:
    """Optimum of one branch of the e_d(f_s) curve (Fig. 9 for γ < 1).

    Attributes
    ----------
    friction_opt : float
        Normalized static friction f_s of maximum dissipation.
    e_d_max : float
        The maximum normalized energy per cycle.
    regime : str
        Regime at the optimum ("sliding" or "stick-slip").
    method : str
        "closed form (Eq. …)" or "numerical (…)".
    """

    friction_opt: float
    e_d_max: float
    regime: str
    method: str


@dataclass(frozen=True)
class Optimum:
    """Friction maximizing the dissipation for given (γ, r, ζ), Eqs. (23), (24), (35)–(37), (A.9), Figs. 7–9.

    Attributes
    ----------
    gamma, r, zeta : float
        The damper's friction ratio, frequency ratio and damping ratio.
    friction_opt : float
        The design value of the normalized static friction f_s (the conservative one when ``ambiguous``).
    e_d_max : float
        The normalized energy per cycle at ``friction_opt``.
    regime : str
        Regime at the optimum.
    method : str
        "closed form (Eqs. 23, 24)" (r = 0), "closed form (Eq. 35)", "closed form (Eq. A.9)", "closed form (f_s2,
        Eq. A.8 generalized)", "numerical (stick-slip)" (bounded search on the closed-form stick-slip solutions),
        "closed form (Eq. 34, just below full stick)"; for r ≥ 1 "numerical (closed forms)", "numerical (closed
        forms, confirmed by the transient from rest)" (or "… by shooting"), "numerical (closed forms, from the
        transient from rest)", "numerical (lock-up map, from the transient from rest)" (symmetric orbits with four
        or more lock-ups per period, r ≳ 4) or "numerical (shooting)" (see :func:`optimum`). Where e_d(f_s) rises up
        to full stick (γ < 1: the damper breaks away at f_s but slips under γ f_s; or f_s2 ≥ full stick — γ < 1
        with little damping, e.g. γ = 0.3, ζ = 0 from r ≈ 0.35, γ ≤ 0.78 near r = 1 — continuous sliding up
        to there), the supremum is not attained — at full stick a damper at rest never
        slips — and ``friction_opt`` is 1e-9 (relative) below full stick, with the e_d there.
    ambiguous : bool
        True when γ < 1 and the continuous-sliding optimum lies in the uncertain band (γ < 2/π at r = 0, Eq. A.10):
        the two branches then have different optima.
    sliding_branch, stick_slip_branch : BranchOptimum or None
        When ambiguous: the optimum of the continuous-sliding branch (dynamic arrest, Eq. 24/35 with f_d = γ f_s)
        and of the stick-slip branch (static arrest; at f_s2 with e_d of Eq. A.9 for r = 0). For small γ
        (≲ 0.45 at r = 0) the sliding-branch optimum lies at or above full stick: only a damper that is already
        sliding (under dynamic arrest) can reach it; one starting at rest stays stuck there.
    design_branch : str
        Which branch ``friction_opt`` follows: "unique", or "stick-slip" when ambiguous — conservative because the
        static-arrest curve lies below the dynamic one everywhere, so its maximum is achieved whichever law holds.
        "stick-slip" names that static-arrest branch (a damper starting at rest); where f_s2 ≥ full stick it slides
        up to full stick, and ``stick_slip_branch.regime`` is "sliding".
    """

    gamma: float
    r: float
    zeta: float
    friction_opt: float
    e_d_max: float
    regime: str
    method: str
    ambiguous: bool = False
    sliding_branch: BranchOptimum | None = None
    stick_slip_branch: BranchOptimum | None = None
    design_branch: str = "unique"


def _static_energy(f_s: float, gamma: float, r: float, zeta: float, seed: list) -> float:
    """e_d of the static-arrest steady state at f_s ≥ f_s2 (stick-slip), warm-starting Newton from ``seed``."""
    try:
        sol = smd.stick_slip_solution(f_s, gamma, r, zeta, seed=seed[0])
        seed[0] = (sol.tau1, sol.tau2, sol.x1)
        return sol.e_d
    except smd.ClosedFormError:
        return periodic_orbit(OperatingPoint(f_s, gamma, r, zeta), arrest="static").e_d


def _sliding_edge_energy(f_d: float, r: float, zeta: float) -> float:
    """e_d of continuous sliding (Eq. 34, Eq. 22 at r = 0) at an end of its range, without the existence checks.

    At f_s2 the check that the reversal passes under static friction holds with equality, so the checked solution
    may fail there by roundoff; the closed form is continuous, and so is the static-arrest e_d(f_s) (the stick
    phase of the stick-slip branch vanishes at f_s2).
    """
    if r == 0.0:
        return 4.0 * f_d * math.sqrt(max(0.0, 1.0 - 0.25 * math.pi**2 * f_d * f_d))
    b = smd.B(r, zeta)
    return smd.sliding_energy_from_angle(math.acos(min(f_d / b, 1.0)), r, zeta)


#: Where the static-arrest e_d(f_s) rises up to full stick, the optimum is reported this far (relative) below it:
#: at full stick a damper at rest never slips (e_d = 0), so the supremum itself is not attained.
_BELOW_FULL_STICK = 1e-9


def _stick_slip_optimum(gamma: float, r: float, zeta: float, f_lo: float, f_hi: float) -> BranchOptimum:
    """Maximum over [f_s2, full stick) of the static-arrest e_d (stick-slip), by bounded Brent search.

    ``f_lo`` is f_s2 (Eq. A.8 generalized) and ``f_hi`` full stick, √((1 − r²)² + (2ζr)²), which exceeds 1 for a
    damped damper near r = 1. For γ < 1 the stick-slip e_d stays positive up to full stick (the block breaks away
    at f_s but slips under γ f_s), so the maximum may lie at its edge.
    """
    # Both branches meet at f_s2, the end of the sliding range.
    e_lo = (moving_base.energy_at_sliding_threshold(gamma) if r == 0.0
            else _sliding_edge_energy(gamma * f_lo, r, zeta))
    seed: list = [None]
    width = f_hi - f_lo
    top = f_hi * (1.0 - _BELOW_FULL_STICK)
    result = minimize_scalar(
        lambda f: -_static_energy(f, gamma, r, zeta, seed),
        bounds=(f_lo + 1e-9 * width, top),
        method="bounded",
        options={"xatol": 1e-10 * max(1.0, f_hi)},
    )
    f_best, e_best = float(result.x), float(-result.fun)
    if top - f_best < 1e-3 * width:  # rising up to full stick (γ < 1): the edge itself, not Brent's last point
        e_top = _static_energy(top, gamma, r, zeta, seed)
        if e_top > e_best:
            f_best, e_best = top, e_top
    if e_lo >= e_best:
        method = "closed form (Eq. A.9)" if r == 0.0 else "closed form (f_s2, Eq. A.8 generalized)"
        return BranchOptimum(f_lo, e_lo, "stick-slip", method)
    return BranchOptimum(f_best, e_best, "stick-slip", "numerical (stick-slip)")


def _sliding_edge_optimum(gamma: float, r: float, zeta: float, full: float) -> BranchOptimum:
    """f_s2 ≥ full stick (γ < 1 with little damping, see :class:`Optimum`): a damper at rest slides continuously
    up to full stick.

    The sliding e_d(γ f_s) rises up to there (its own optimum lies beyond), so the maximum is its value just below
    full stick.
    """
    f_opt = full * (1.0 - _BELOW_FULL_STICK)
    e_d = smd.sliding_solution(gamma * f_opt, r, zeta).e_d
    return BranchOptimum(f_opt, e_d, "sliding", "closed form (Eq. 34, just below full stick)")


def _paper_range_optimum(gamma: float, r: float, zeta: float) -> Optimum:
    """r < 1: the static-arrest e_d(f_s) is continuous sliding below min(f_s2, full stick), stick-slip up to full
    stick, zero above. The sliding part peaks at Eq. (35) (unimodal in τ1, Eq. 34), the rest by Brent search."""
    so = smd.sliding_optimum(r, zeta)
    sliding_method = "closed form (Eqs. 23, 24)" if r == 0.0 else "closed form (Eq. 35)"
    f_s2 = moving_base.sliding_threshold(gamma) if r == 0.0 else smd.sliding_threshold(gamma, r, zeta)
    full = smd.full_stick_threshold(r, zeta)
    f_so = so.f_d / gamma
    if so.in_sliding and f_so < min(f_s2, full):
        return Optimum(gamma, r, zeta, f_so, so.e_d, "sliding", sliding_method)
    if f_s2 < full:
        design = _stick_slip_optimum(gamma, r, zeta, f_s2, full)
    else:
        design = _sliding_edge_optimum(gamma, r, zeta, full)
    if gamma == 1.0 or not so.in_sliding:
        return Optimum(gamma, r, zeta, design.friction_opt, design.e_d_max, design.regime, design.method)
    slide = BranchOptimum(f_so, so.e_d, "sliding", sliding_method + " with f_d = γ f_s")
    return Optimum(
        gamma, r, zeta, design.friction_opt, design.e_d_max, design.regime, design.method, ambiguous=True,
        sliding_branch=slide, stick_slip_branch=design, design_branch="stick-slip",
    )


def _orbit_seed(orbit: PeriodicOrbit) -> tuple[float, float, float] | None:
    """(τ1, τ2, x1) of a symmetric-looking stick-slip orbit (period 2π, two lock-ups), a Newton seed, else None."""
    if orbit.regime != "stick-slip" or orbit.periods != 1 or orbit.lockups_per_period != 2:
        return None
    segments = orbit.segments
    for before, seg, after in zip(segments, segments[1:], segments[2:], strict=False):
        if before.kind == "stick" and seg.kind == "slip" and after.kind == "stick":  # a whole slip phase
            if seg.direction == -1:
                return seg.tau_start, seg.tau_end, seg.x_start
            return seg.tau_start - math.pi, seg.tau_end - math.pi, -seg.x_start  # its mirror image, Eq. (5)
    return None


_NO_THRESHOLDS = _Thresholds(None, None, None, math.inf)


class _StaticCurve:
    """e_d(f_s) of the static-arrest steady state of a damper at rest, for r ≥ 1, fast where closed forms hold.

    Continuous sliding in closed form where it exists and passes its reversals under static friction (the steady
    state the simulator reaches from rest, :func:`_closed_form`). Stick-slip by Newton's method on the symmetric
    two-lock-up boundary conditions (27)–(30), continued from the last solution (or from a simulator orbit) and kept
    only when valid and stable: tens of microseconds instead of a millisecond of shooting. That orbit is *a* steady
    state; whether it is the one reached from rest is not known here, so a result found on it must be confirmed by
    the simulator from rest (``methods`` records which method produced each value). Elsewhere (no seed yet,
    Newton failed, other orbits) the simulator's shooting from rest, which also provides the next seed. (A warm
    start from the previous orbit was tried: it is no faster than from rest there.)
    """

    def __init__(self, gamma: float, r: float, zeta: float) -> None:
        self.gamma, self.r, self.zeta = gamma, r, zeta
        self.seed: tuple[float, float, float] | None = None
        self.tried_continuation = False
        self.methods: dict[float, str] = {}  # "sliding", "stick-slip" or "shooting" per f_s evaluated

    def __call__(self, f_s: float) -> float:
        e_d, self.methods[f_s] = self._energy(f_s)
        return e_d

    def _energy(self, f_s: float) -> tuple[float, str]:
        gamma, r, zeta = self.gamma, self.r, self.zeta
        try:
            sliding = smd.sliding_solution(gamma * f_s, r, zeta)
            if sliding.arrest_force > f_s:
                return sliding.e_d, "sliding"
        except smd.ClosedFormError:
            pass
        point = OperatingPoint(f_s, gamma, r, zeta)
        if self.seed is not None or not self.tried_continuation:
            self.tried_continuation = self.tried_continuation or self.seed is None
            try:  # from the last solution, else by continuation from the static limit of continuous sliding
                sol = smd.stick_slip_solution(f_s, gamma, r, zeta, seed=self.seed)
                if _stick_slip_evaluation(point, sol, _NO_THRESHOLDS, "static").stable:
                    self.seed = (sol.tau1, sol.tau2, sol.x1)
                    return sol.e_d, "stick-slip"
            except smd.ClosedFormError:
                pass
        try:
            orbit = periodic_orbit(point, arrest="static")
        except PeriodicOrbitNotFoundError:
            return -math.inf, "shooting"
        self.seed = _orbit_seed(orbit) or self.seed
        return orbit.e_d, "shooting"


#: Scan of (0, full stick) that brackets the r ≥ 1 optimum before the Brent refinement. The from-rest scan
#: (:func:`_from_rest_optimum`) solves only every other point, the last one and the neighbours of local maxima:
#: on 680 random points (γ in [0.4, 1], r in (4, 6] and 80 in [1, 4], ζ in [0.005, 0.3]) the same f_opt and
#: e_d_max, bit for bit, as with every point.
_SCAN_POINTS = 16
#: Up to this r the symmetric stick-slip orbit found by continuation has been the one reached from rest wherever
#: tested (random samples against simulator scans, r ≤ 4.5); beyond it (r ≳ 5.4 with little damping) other
#: orbits with more lock-ups coexist and give more, so there the optimum is searched on the steady state from rest
#: at every point (:func:`_from_rest_optimum`).
_FAST_MAX_RATIO = 4.0


def _fast_beyond_paper_optimum(gamma: float, r: float, zeta: float) -> BranchOptimum | None:
    """r ≥ 1: the maximum of :class:`_StaticCurve` by a scan of (0, full stick) and a bounded Brent refinement,
    confirmed from rest; None when the confirmation fails (the caller falls back to :func:`_from_rest_optimum`)."""
    full = smd.full_stick_threshold(r, zeta)
    if full == 0.0 or r > _FAST_MAX_RATIO:
        return None
    curve = _StaticCurve(gamma, r, zeta)
    top = full * (1.0 - _BELOW_FULL_STICK)
    grid = full * np.arange(1, _SCAN_POINTS) / _SCAN_POINTS
    values = []
    for f in grid:
        values.append(curve(float(f)))
    best = int(np.argmax(values))
    if not math.isfinite(values[best]):
        return None
    candidates = [(values[best], float(grid[best]))]
    rising = False
    if best + 1 == len(grid):  # γ < 1: e_d may rise up to full stick (break-away at f_s, slip under γ f_s)
        e_top = curve(top)
        rising = e_top >= max(values[best], curve(top - 1e-6 * full))
        candidates.append((e_top, top))
    if not rising:
        lo = float(grid[best - 1]) if best > 0 else 0.5 * float(grid[0])
        hi = float(grid[best + 1]) if best + 1 < len(grid) else top
        # e_d is quadratic at the maximum: 1e-6 of full stick in f_s is ~1e-12 relative in e_d.
        result = minimize_scalar(lambda f: -curve(f), bounds=(lo, hi), method="bounded",
                                 options={"xatol": 1e-6 * full})
        candidates.append((float(-result.fun), float(result.x)))
    e_best, f_best = max(candidates)
    method = curve.methods[f_best]
    if method == "sliding":  # the closed form is the steady state from rest
        return BranchOptimum(f_best, e_best, "sliding", "numerical (closed forms)")
    e_rest, regime, confirmation = _from_rest_energy(f_best, gamma, r, zeta, sliding=False)
    if abs(e_rest - e_best) > 1e-9 * (1.0 + e_best):  # not the orbit from rest (cannot happen for shooting)
        return None
    if method == "shooting":
        return BranchOptimum(f_best, e_rest, regime, "numerical (shooting)")
    how = "shooting" if confirmation == "shooting" else "the transient from rest"
    return BranchOptimum(f_best, e_rest, regime, f"numerical (closed forms, confirmed by {how})")


def _from_rest_energy(f_s: float, gamma: float, r: float, zeta: float, sliding: bool = True) -> tuple[float, str, str]:
    """(e_d, regime, method) of the static-arrest steady state of a damper at rest, r ≥ 1: the top-level e_d of
    :func:`evaluate` without its extra fields and thresholds.

    Continuous sliding in closed form where it holds (with ``sliding``), else the symmetric two-lock-up orbit
    reached by the transient from rest (:func:`_symmetric_orbit_from_rest`, ~0.2 ms), else the symmetric orbit
    with more lock-ups it reaches (:func:`_lockup_orbit`, ~0.3 ms at r = 5.5), else the simulator's shooting from
    rest (~1 ms); -inf when that finds no stable periodic orbit. ``method`` is "sliding", "from rest", "lock-up
    map" or "shooting".
    """
    if sliding:
        try:
            sol = smd.sliding_solution(gamma * f_s, r, zeta)
            if sol.arrest_force > f_s:
                return sol.e_d, "sliding", "sliding"
        except smd.ClosedFormError:
            pass
    e_d, regime, method, _ = _from_rest(f_s, gamma, r, zeta)
    return e_d, regime, method


def _from_rest(f_s: float, gamma: float, r: float, zeta: float) -> tuple[float, str, str, _LockupOrbit | None]:
    """:func:`_from_rest_energy` without the sliding closed form, also returning the lock-up orbit (a seed)."""
    point = OperatingPoint(f_s, gamma, r, zeta)
    fast = _symmetric_orbit_from_rest(point, _NO_THRESHOLDS, static_only=True, lockup_orbits=True)
    if isinstance(fast, _LockupOrbit):
        return fast.e_d, fast.regime, "lock-up map", fast
    if fast is not None:
        return fast.e_d, fast.regime, "from rest", None
    try:
        orbit = periodic_orbit(point, arrest="static")
    except PeriodicOrbitNotFoundError:
        return -math.inf, "stick-slip", "shooting", None
    return orbit.e_d, orbit.regime, "shooting", None


def _first_period_reaches(point: OperatingPoint, orbit: _LockupOrbit) -> bool:
    """Whether :func:`_from_rest` would return ``orbit`` from the first period of the transient from rest, without
    its Newton solve: that period has other than two lock-ups (so :func:`_symmetric_orbit_from_rest` hands it to
    :func:`_lockup_orbit_after`), and its longest complete stick phase is the same stick of ``orbit`` (or its
    mirror image) with its constant within the hand-over closeness of the orbit's (the Newton solve from there
    would start within that distance of this fixed point). False says nothing (the caller solves from rest)."""
    segments = transient_period(point, 0.0, 0.0, 1.0, True)
    lockups = sum(1 for a, b in itertools.pairwise(segments) if a.kind == "slip" and b.kind == "stick")
    seed = None
    for before, after in itertools.pairwise(segments[:-1]):
        if before.kind == "slip" and after.kind == "stick" and (seed is None or after.duration > seed.duration):
            seed = after
    if lockups == 2 or seed is None:
        return False
    k = point.r * point.r
    c = k * (seed.x_start - math.sin(seed.tau_start))
    shift = (seed.tau_start - orbit.tau) % TWO_PI
    if min(shift, TWO_PI - shift) < orbit.hold:
        c_orbit = orbit.c
    elif abs(shift - math.pi) < orbit.hold:
        c_orbit = -orbit.c
    else:
        return False
    return abs(c_orbit - c) <= _FROM_REST_CLOSENESS * k * (1.0 + abs(seed.x_start) + abs(seed.v_start))


def _from_rest_optimum(gamma: float, r: float, zeta: float, continued: bool = True) -> BranchOptimum | None:
    """r ≥ 1 where coexisting orbits make continuation unsafe (r > ``_FAST_MAX_RATIO``, or the fast search's
    confirmation failed): the maximum of the from-rest e_d(f_s) (:func:`_from_rest_energy` at every point, so every
    value is that of a damper starting at rest) by a scan of (0, full stick) and a bounded Brent refinement of the
    best bracket. None when no point has a periodic steady state (the caller shoots).

    The same scan and refinement as :func:`_fast_beyond_paper_optimum`; e_d is quadratic at the maximum, so the
    refinement to 1e-6 of full stick in f_s leaves ~1e-12 relative in e_d.

    With ``continued``, a Brent point next to a lock-up orbit (within a grid step: :func:`_lockup_orbit`, r ≳ 4)
    takes the orbit continued from it (Newton on the lock-up map seeded with the neighbour's stick constant: two
    or three half periods instead of a transient and four), and the optimum found is confirmed from rest; when that
    fails, the search is repeated from rest at every point.
    """
    full = smd.full_stick_threshold(r, zeta)
    if full == 0.0:
        return None
    values: dict[float, tuple[float, str, str]] = {}
    orbits: dict[float, _LockupOrbit] = {}
    step = full / _SCAN_POINTS

    def energy(f: float) -> float:
        if f not in values:
            try:
                sol = smd.sliding_solution(gamma * f, r, zeta)
                if sol.arrest_force > f:
                    values[f] = (sol.e_d, "sliding", "sliding")
                    return sol.e_d
            except smd.ClosedFormError:
                pass
            e_d, regime, method, orbit = _from_rest(f, gamma, r, zeta)
            values[f] = (e_d, regime, method)
            if orbit is not None:
                orbits[f] = orbit
        return values[f][0]

    def refined_energy(f: float) -> float:
        if f in values or not continued or not orbits:
            return energy(f)
        near = sorted(orbits, key=lambda g: abs(g - f))
        if abs(near[0] - f) <= step:
            seed = orbits[near[0]]
            # C is constant along a stick phase (and −C on its mirror image half a period later, Eq. 5), so the
            # neighbours' constants of the same stick interpolate in f_s (Lagrange, up to three within two steps).
            known = []
            for g in near[:3]:
                o = orbits[g]
                shift = (o.tau - seed.tau) % TWO_PI
                if o.lockups != seed.lockups or abs(g - f) > 2.0 * step:
                    continue
                if min(shift, TWO_PI - shift) < min(o.hold, seed.hold):
                    known.append((g, o.c))
                elif abs(shift - math.pi) < min(o.hold, seed.hold):
                    known.append((g, -o.c))
            c = 0.0
            for i, (g_i, c_i) in enumerate(known):
                weight = 1.0
                for j, (g_j, _) in enumerate(known):
                    if j != i:
                        weight *= (f - g_j) / (g_i - g_j)
                c += weight * c_i
            orbit = _lockup_orbit(OperatingPoint(f, gamma, r, zeta), seed.tau, c, seed.hold, seed.lockups)
            if orbit is not None:
                orbits[f] = orbit
                values[f] = (orbit.e_d, orbit.regime, "continued")
                return orbit.e_d
        return energy(f)

    top = full * (1.0 - _BELOW_FULL_STICK)
    grid = [full * k / _SCAN_POINTS for k in range(1, _SCAN_POINTS)]
    # Every other point (k even) and the last one (γ < 1: e_d may rise up to full stick), then the neighbours of
    # every local maximum among those: the bracket is the whole scan's unless its best point is a spike narrower
    # than two grid steps between two points that are not local maxima (validated against the whole scan, see
    # _SCAN_POINTS). About 11 from-rest solves instead of 15.
    n = len(grid)
    scan = [-math.inf] * n
    known = [*range(1, n, 2), n - 1]
    for i in known:
        scan[i] = energy(grid[i])
    coarse = [-math.inf, *(scan[i] for i in known), -math.inf]  # padded: coarse[m + 1] is known[m]'s value
    peaks = [i for m, i in enumerate(known)
             if math.isfinite(coarse[m + 1]) and coarse[m + 1] >= max(coarse[m], coarse[m + 2])]
    for i in peaks:
        for j in (i - 1, i + 1):
            if 0 <= j < n and scan[j] == -math.inf and j not in known:
                scan[j] = energy(grid[j])
    best = max(range(n), key=scan.__getitem__)
    if not math.isfinite(scan[best]):
        return None
    candidates = [(scan[best], grid[best])]
    rising = False
    if best + 1 == len(grid):  # γ < 1: e_d may rise up to full stick
        e_top = energy(top)
        rising = e_top >= max(scan[best], energy(top - 1e-6 * full))
        candidates.append((e_top, top))
    if not rising:
        lo = grid[best - 1] if best > 0 else 0.5 * grid[0]
        hi = grid[best + 1] if best + 1 < len(grid) else top
        result = minimize_scalar(lambda f: -refined_energy(float(f)), bounds=(lo, hi), method="bounded",
                                 options={"xatol": 1e-6 * full})
        candidates.append((float(-result.fun), float(result.x)))
    e_best, f_best = max(candidates)
    _, regime, method = values[f_best]
    if method == "continued":  # confirm from rest: the orbit continued along Brent's points is the one from rest
        if _first_period_reaches(OperatingPoint(f_best, gamma, r, zeta), orbits[f_best]):
            method = "lock-up map"
        else:
            e_rest, regime, method, _ = _from_rest(f_best, gamma, r, zeta)
            if abs(e_rest - e_best) > 1e-9 * (1.0 + e_best):
                return _from_rest_optimum(gamma, r, zeta, continued=False)
            e_best = e_rest
    if method == "sliding":
        return BranchOptimum(f_best, e_best, "sliding", "numerical (closed forms)")
    if method == "from rest":
        return BranchOptimum(f_best, e_best, regime, "numerical (closed forms, from the transient from rest)")
    if method == "lock-up map":
        return BranchOptimum(f_best, e_best, regime, "numerical (lock-up map, from the transient from rest)")
    return BranchOptimum(f_best, e_best, regime, "numerical (shooting)")


def _shooting_optimum(gamma: float, r: float, zeta: float) -> BranchOptimum:
    """r ≥ 1: scan f_s over (0, full stick) (static arrest), then refine the best bracket by bounded Brent (the last
    resort after :func:`_from_rest_optimum`, and the slow reference the tests compare it with).

    Continuous sliding is taken in closed form where it holds; other points by shooting, warm-started from the
    previous orbit (continuation along the scan). The optimum found is re-computed from rest; if the damper started
    at rest settles elsewhere (coexisting orbits), the whole search is repeated with every orbit from rest.
    """
    f_hi = smd.full_stick_threshold(r, zeta)
    grid = np.linspace(0.0, f_hi, 41)[1:-1]

    def search(warm: bool) -> tuple[float, float]:
        previous: list[PeriodicOrbit | None] = [None]

        def energy(f: float) -> float:
            try:  # continuous sliding in closed form where it holds (validated against the simulator)
                sol = smd.sliding_solution(gamma * f, r, zeta)
                if sol.arrest_force > f:
                    return sol.e_d
            except smd.ClosedFormError:
                pass
            point = OperatingPoint(f, gamma, r, zeta)
            last = previous[0] if warm else None
            try:
                if last is not None and last.regime != "stuck":
                    orbit = periodic_orbit(point, arrest="static", x0=last.x_section, v0=last.v_section,
                                           tau0=last.tau_section)
                else:
                    orbit = periodic_orbit(point, arrest="static")
            except PeriodicOrbitNotFoundError:
                return -math.inf
            previous[0] = orbit
            return orbit.e_d

        values = [energy(float(f)) for f in grid]
        best = int(np.argmax(values))
        lo = float(grid[best - 1]) if best > 0 else 0.5 * float(grid[0])
        hi = float(grid[best + 1]) if best + 1 < len(grid) else 0.5 * (float(grid[-1]) + f_hi)
        result = minimize_scalar(lambda f: -energy(f), bounds=(lo, hi), method="bounded",
                                 options={"xatol": 1e-8 * f_hi})
        if -result.fun >= values[best]:
            return float(result.x), float(-result.fun)
        return float(grid[best]), float(values[best])

    f_best, e_best = search(warm=True)
    from_rest = periodic_orbit(OperatingPoint(f_best, gamma, r, zeta), arrest="static")
    if abs(from_rest.e_d - e_best) > 1e-9 * (1.0 + e_best):
        f_best, e_best = search(warm=False)
        from_rest = periodic_orbit(OperatingPoint(f_best, gamma, r, zeta), arrest="static")
    return BranchOptimum(f_best, from_rest.e_d, from_rest.regime, "numerical (shooting)")


@functools.lru_cache(maxsize=4096)
def _optimum_cached(gamma: float, r: float, zeta: float) -> Optimum:
    if r >= _PAPER_MAX_RATIO:
        try:
            so: smd.SlidingOptimum | None = smd.sliding_optimum(r, zeta)
        except smd.ClosedFormError:
            so = None
        branch = (_fast_beyond_paper_optimum(gamma, r, zeta) or _from_rest_optimum(gamma, r, zeta)
                  or _shooting_optimum(gamma, r, zeta))
        full = smd.full_stick_threshold(r, zeta)
        if so is not None and so.in_sliding and so.f_d / gamma < full and so.e_d >= branch.e_d_max * (1.0 - 1e-9):
            f_opt = so.f_d / gamma
            try:
                if smd.sliding_solution(so.f_d, r, zeta).arrest_force > f_opt:
                    branch = BranchOptimum(f_opt, so.e_d, "sliding", "closed form (Eq. 35)")
            except smd.ClosedFormError:
                pass
        return Optimum(gamma, r, zeta, branch.friction_opt, branch.e_d_max, branch.regime, branch.method)
    return _paper_range_optimum(gamma, r, zeta)


def optimum(gamma: float = 1.0, r: float = 0.0, zeta: float = 0.0) -> Optimum:
    """Normalized friction of maximum dissipation and the maximum, for a damper (γ, r, ζ).

    The maximum over f_s of the static-arrest e_d of a damper starting at rest (the top-level e_d of
    :func:`evaluate`): continuous sliding below min(f_s2, full stick), stick-slip from f_s2 up to full stick
    √((1 − r²)² + (2ζr)²) (which exceeds 1 for a damped damper near r = 1), zero above. Closed form where the
    optimum lies in continuous sliding: Eqs. (23), (24) at r = 0, (35) into (32), (34) for r < 1 (Eqs. 36, 37 at
    ζ = 0), with f_d = γ f_s. Numerical where it does not: a bounded Brent search over the closed-form stick-slip
    solutions (ζ ≳ 0.5 near r = 1, Figs. 7, 8; γ < 2/π, Eq. A.10, where for r = 0 the stick-slip branch peaks at
    f_s2 with e_d of Eq. A.9).

    For r ≥ 1 (beyond the paper) a scan of (0, full stick) and a bounded Brent refinement on continuous sliding in
    closed form where it holds and on the symmetric two-lock-up stick-slip orbit (Newton on Eqs. 27–30, continued
    from the static limit of sliding), with the simulator's shooting from rest wherever that orbit is not found;
    the result, if on the stick-slip closed form, is confirmed from rest (the transient from rest reaches that
    orbit, else shooting from rest; a millisecond or a few in all). Where the confirmation fails, and for r > 4
    where other orbits with more lock-ups coexist, the same scan and refinement on the steady state from rest at
    every point (closed forms after a short transient where the transient reaches the symmetric orbit, shooting
    elsewhere: a few milliseconds, tens where the optimum lies among multi-lock-up orbits). Cached per (γ, r, ζ).

    Parameters
    ----------
    gamma : float
        μd / μs in (0, 1].
    r : float
        Frequency ratio ωn/ω0 ≥ 0.
    zeta : float
        Damping ratio in [0, 1).
    """
    gamma = require_in_range("gamma", gamma, 0.0, 1.0, low_inclusive=False)
    r = require_in_range("ratio", r, 0.0, math.inf)
    zeta = require_in_range("damping_ratio", zeta, 0.0, 1.0, high_inclusive=False)
    return _optimum_cached(gamma, r, zeta)
