"""The friction of maximum dissipation beyond the paper's range (r ≥ 1), where no closed form gives the stick-slip
branch and coexisting orbits make the steady state depend on the initial state.

The objective is the static-arrest e_d of a damper starting at rest, as
:func:`~frictiondamper_ros.physics.steady_state.solve_steady_state` reports it.
Three searches, fastest first (each a scan of (0, full stick) and a bounded Brent refinement of the best bracket):

1. :func:`continued_optimum` (r ≤ ``FAST_MAX_RATIO``): continuous sliding in closed form, the symmetric stick-slip
   orbit by Newton continuation, confirmed from rest at the optimum;
2. :func:`from_rest_optimum`: the steady state from rest at every point (transient + closed form, lock-up map,
   shooting), with lock-up orbits continued along Brent's points and confirmed from rest;
3. :func:`shooting_optimum`: Newton shooting alone (the last resort, and the slow reference of the tests).

References
----------
I. López, J. M. Busturia, H. Nijmeijer, "Energy dissipation of a friction damper", J. Sound Vib. 278 (2004) 539–561.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence

import numpy as np
from scipy.optimize import minimize_scalar

from frictiondamper_ros.physics import closed_forms as smd
from frictiondamper_ros.physics.optimum.paper_range import BELOW_FULL_STICK, BranchOptimum, FrictionOptimum
from frictiondamper_ros.physics.parameters import OperatingPoint
from frictiondamper_ros.physics.simulation.periodic_orbits import (
    PeriodicOrbit,
    PeriodicOrbitNotFoundError,
    periodic_orbit,
)
from frictiondamper_ros.physics.steady_state.evaluation import stick_slip_stable
from frictiondamper_ros.physics.steady_state.lockup import (
    LockupOrbit,
    first_period_reaches,
    lockup_orbit,
    symmetric_orbit_from_rest,
    whole_slip_seeds,
)
from frictiondamper_ros.physics.steady_state.regimes import UNKNOWN_THRESHOLDS

__all__ = [
    "FAST_MAX_RATIO",
    "beyond_paper_optimum",
    "continued_optimum",
    "from_rest_optimum",
    "shooting_optimum",
    "stepped_optimum",
    "tracked_optimum",
    "with_curvature",
    "with_edge_seed",
]

TWO_PI = 2.0 * math.pi

#: Scan of (0, full stick) that brackets the r ≥ 1 optimum before the Brent refinement. The from-rest scan
#: (:func:`from_rest_optimum`) solves only every other point, the last one and the neighbours of local maxima:
#: on 680 random points (γ in [0.4, 1], r in (4, 6] and 80 in [1, 4], ζ in [0.005, 0.3]) the same f_opt and
#: e_d_max, bit for bit, as with every point.
_SCAN_POINTS = 16
#: Up to this r the symmetric stick-slip orbit found by continuation has been the one reached from rest wherever
#: tested (random samples against simulator scans, r ≤ 4.5); beyond it (r ≳ 5.4 with little damping) other
#: orbits with more lock-ups coexist and give more, so there the optimum is searched on the steady state from rest
#: at every point (:func:`from_rest_optimum`).
FAST_MAX_RATIO = 4.0

#: The ``method`` of a from-rest optimum, by the method that gave its e_d.
_FROM_REST_METHODS = {
    "sliding": "numerical (closed forms)",
    "from rest": "numerical (closed forms, from the transient from rest)",
    "lock-up map": "numerical (lock-up map, from the transient from rest)",
    "shooting": "numerical (shooting)",
}


def _sliding_energy(f_s: float, gamma: float, r: float, zeta: float) -> float | None:
    """e_d of continuous sliding in closed form (Eq. 34 with f_d = γ f_s) where it exists and passes its reversals
    under static friction: then it is the steady state the simulator reaches from rest (checked in
    test_physics_model.py). None elsewhere."""
    try:
        return smd.sliding_solution(gamma * f_s, r, zeta, static_friction=f_s).e_d
    except smd.ClosedFormError:
        return None


def _scan_grid(full: float) -> list[float]:
    """The interior points k/``_SCAN_POINTS`` of (0, full stick)."""
    return [full * k / _SCAN_POINTS for k in range(1, _SCAN_POINTS)]


def _refined_maximum(energy: Callable[[float], float], refined: Callable[[float], float], grid: Sequence[float],
                     values: Sequence[float], full: float) -> tuple[float, float] | None:
    """(e_d, f_s) of the maximum of a scan (``values`` of ``energy`` on ``grid``), refined by bounded Brent on
    ``refined`` over the bracket of the best point; None when no point has a finite value.

    When the best point is the last one (γ < 1: e_d may rise up to full stick, break-away at f_s but slip under
    γ f_s), the edge ``BELOW_FULL_STICK`` under full stick is a candidate, and refines nothing if e_d rises there.
    e_d is quadratic at the maximum: Brent to 1e-6 of full stick in f_s leaves ~1e-12 relative in e_d."""
    best = max(range(len(grid)), key=values.__getitem__)
    if not math.isfinite(values[best]):
        return None
    top = full * (1.0 - BELOW_FULL_STICK)
    candidates = [(values[best], grid[best])]
    rising = False
    if best + 1 == len(grid):
        e_top = energy(top)
        rising = e_top >= max(values[best], energy(top - 1e-6 * full))
        candidates.append((e_top, top))
    if not rising:
        lo = grid[best - 1] if best > 0 else 0.5 * grid[0]
        hi = grid[best + 1] if best + 1 < len(grid) else top
        result = minimize_scalar(lambda f: -refined(float(f)), bounds=(lo, hi), method="bounded",
                                 options={"xatol": 1e-6 * full})
        candidates.append((float(-result.fun), float(result.x)))
    return max(candidates)


# --------------------------------------------------------------------------------------------------------------------
# 1. Continuation on the symmetric stick-slip orbit


def _orbit_seed(orbit: PeriodicOrbit) -> tuple[float, float, float] | None:
    """(τ1, τ2, x1) of a symmetric-looking stick-slip orbit (period 2π, two lock-ups), a Newton seed, else None."""
    if orbit.regime != "stick-slip" or orbit.periods != 1 or orbit.lockups_per_period != 2:
        return None
    return next(whole_slip_seeds(orbit.segments), None)


class _ContinuedStaticEnergy:
    """e_d(f_s) of the static-arrest steady state of a damper at rest, for r ≥ 1, fast where closed forms hold.

    Continuous sliding in closed form where it is the steady state from rest (:func:`_sliding_energy`). Stick-slip
    by Newton's method on the symmetric two-lock-up boundary conditions (27)–(30), continued from the last solution
    (or from a simulator orbit) and kept only when valid and stable: tens of microseconds instead of a millisecond
    of shooting. That orbit is *a* steady state; whether it is the one reached from rest is not known here, so a
    result found on it must be confirmed by the simulator from rest (``methods`` records which method produced each
    value). Elsewhere (no seed yet, Newton failed, other orbits) the simulator's shooting from rest, which also
    provides the next seed. (A warm start from the previous orbit was tried: it is no faster than from rest there.)
    """

    def __init__(self, gamma: float, r: float, zeta: float, seed: tuple[float, float, float] | None = None) -> None:
        self.gamma, self.r, self.zeta = gamma, r, zeta
        self.seed = seed
        self.curvature: float | None = None  # ∂²e_d/∂f_s² at the maximum, where tracked_optimum found it as a root
        self.tried_continuation = False
        self.methods: dict[float, str] = {}  # "sliding", "stick-slip" or "shooting" per f_s evaluated

    def __call__(self, f_s: float) -> float:
        e_d, self.methods[f_s] = self._energy(f_s)
        return e_d

    def _energy(self, f_s: float) -> tuple[float, str]:
        sliding = _sliding_energy(f_s, self.gamma, self.r, self.zeta)
        if sliding is not None:
            return sliding, "sliding"
        point = OperatingPoint(f_s, self.gamma, self.r, self.zeta)
        if self.seed is not None or not self.tried_continuation:
            self.tried_continuation = self.tried_continuation or self.seed is None
            e_d = self._continued(point)
            if e_d is not None:
                return e_d, "stick-slip"
        try:
            orbit = periodic_orbit(point, arrest="static")
        except PeriodicOrbitNotFoundError:
            return -math.inf, "shooting"
        self.seed = _orbit_seed(orbit) or self.seed
        return orbit.e_d, "shooting"

    def stick_slip(self, f_s: float) -> float | None:
        """:meth:`__call__` where its value is the continued stick-slip orbit (no sliding from rest there, and the
        orbit valid and stable from the last seed), else None without shooting (the caller falls back to a path that
        evaluates the curve in full)."""
        if self.seed is None or _sliding_energy(f_s, self.gamma, self.r, self.zeta) is not None:
            return None
        e_d = self._continued(OperatingPoint(f_s, self.gamma, self.r, self.zeta))
        if e_d is not None:
            self.methods[f_s] = "stick-slip"
        return e_d

    def _continued(self, point: OperatingPoint) -> float | None:
        """e_d of the symmetric orbit from the last solution (else from the static limit of sliding), if stable."""
        try:
            sol = smd.stick_slip_solution(point.f_s, point.gamma, point.r, point.zeta, seed=self.seed)
        except smd.ClosedFormError:
            return None
        if not stick_slip_stable(point, sol):
            return None
        self.seed = (sol.tau1, sol.tau2, sol.x1)
        return sol.e_d


def continued_optimum(gamma: float, r: float, zeta: float) -> BranchOptimum | None:
    """r ≥ 1: the maximum of :class:`_ContinuedStaticEnergy` by a scan of (0, full stick) and a bounded Brent
    refinement, confirmed from rest; None when the confirmation fails or r > ``FAST_MAX_RATIO`` (the caller falls
    back to :func:`from_rest_optimum`)."""
    full = smd.full_stick_threshold(r, zeta)
    if full == 0.0 or r > FAST_MAX_RATIO:
        return None
    curve = _ContinuedStaticEnergy(gamma, r, zeta)
    grid = _scan_grid(full)
    maximum = _refined_maximum(curve, curve, grid, [curve(f) for f in grid], full)
    if maximum is None:
        return None
    e_best, f_best = maximum
    method = curve.methods[f_best]
    if method == "sliding":  # the closed form is the steady state from rest
        return BranchOptimum(f_best, e_best, "sliding", "numerical (closed forms)")
    known = curve.seed if method == "stick-slip" else None  # the orbit Brent ended on: the hint of the confirmation
    e_rest, regime, confirmation, _ = _from_rest_steady_state(f_best, gamma, r, zeta, known)
    if abs(e_rest - e_best) > 1e-9 * (1.0 + e_best):  # not the orbit from rest (cannot happen for shooting)
        return None
    if method == "shooting":
        return BranchOptimum(f_best, e_rest, regime, "numerical (shooting)")
    how = "shooting" if confirmation == "shooting" else "the transient from rest"
    return BranchOptimum(f_best, e_rest, regime, f"numerical (closed forms, confirmed by {how})", known)


# --------------------------------------------------------------------------------------------------------------------
# 2. The steady state from rest at every point


def _from_rest_steady_state(f_s: float, gamma: float, r: float, zeta: float,
                            known: tuple[float, float, float] | None = None
                            ) -> tuple[float, str, str, LockupOrbit | None]:
    """(e_d, regime, method, lock-up orbit or None) of the static-arrest steady state of a damper at rest, r ≥ 1,
    without the sliding closed form: the symmetric two-lock-up orbit reached by the transient from rest
    (:func:`~frictiondamper_ros.physics.steady_state.lockup.symmetric_orbit_from_rest`, ~0.2 ms, method "from rest"),
    else the symmetric orbit with more lock-ups it reaches
    (:func:`~frictiondamper_ros.physics.steady_state.lockup.lockup_orbit`, ~0.3 ms at r = 5.5, "lock-up map", returned
    as a seed),
    else the simulator's shooting from rest (~1 ms, "shooting"); e_d = -inf when that finds no stable orbit."""
    point = OperatingPoint(f_s, gamma, r, zeta)
    fast = symmetric_orbit_from_rest(point, UNKNOWN_THRESHOLDS, static_only=True, lockup_orbits=True, known=known)
    if isinstance(fast, LockupOrbit):
        return fast.e_d, fast.regime, "lock-up map", fast
    if fast is not None:
        return fast.e_d, fast.regime, "from rest", None
    try:
        orbit = periodic_orbit(point, arrest="static")
    except PeriodicOrbitNotFoundError:
        return -math.inf, "stick-slip", "shooting", None
    return orbit.e_d, orbit.regime, "shooting", None


def _lagrange(points: Sequence[tuple[float, float]], f: float) -> float:
    """The Lagrange interpolating polynomial through ``points`` (f_i, c_i) at f (0 without points)."""
    value = 0.0
    for i, (f_i, c_i) in enumerate(points):
        weight = 1.0
        for j, (f_j, _) in enumerate(points):
            if j != i:
                weight *= (f - f_j) / (f_i - f_j)
        value += weight * c_i
    return value


class _FromRestEnergy:
    """e_d(f_s) of the static-arrest steady state of a damper at rest (r ≥ 1), memoized per f_s in ``values``
    ((e_d, regime, method)), keeping the lock-up orbits found (``orbits``) as seeds for :meth:`continued`.

    Every value of :meth:`__call__` is that of a damper starting at rest: sliding in closed form where it holds
    (:func:`_sliding_energy`), else :func:`_from_rest_steady_state`."""

    def __init__(self, gamma: float, r: float, zeta: float, step: float) -> None:
        self.gamma, self.r, self.zeta, self.step = gamma, r, zeta, step
        self.values: dict[float, tuple[float, str, str]] = {}
        self.orbits: dict[float, LockupOrbit] = {}

    def __call__(self, f: float) -> float:
        if f not in self.values:
            sliding = _sliding_energy(f, self.gamma, self.r, self.zeta)
            if sliding is not None:
                self.values[f] = (sliding, "sliding", "sliding")
                return sliding
            e_d, regime, method, orbit = _from_rest_steady_state(f, self.gamma, self.r, self.zeta)
            self.values[f] = (e_d, regime, method)
            if orbit is not None:
                self.orbits[f] = orbit
        return self.values[f][0]

    def continued(self, f: float) -> float:
        """e_d at f from the lock-up orbit continued from a neighbour within a grid step (Newton on the lock-up map
        seeded with the neighbours' interpolated stick constant: two or three half periods instead of a transient
        and four; method "continued", to be confirmed from rest), else :meth:`__call__`."""
        if f in self.values or not self.orbits:
            return self(f)
        near = sorted(self.orbits, key=lambda g: abs(g - f))
        if abs(near[0] - f) <= self.step:
            seed = self.orbits[near[0]]
            c = _lagrange(self._same_stick_constants(seed, near[:3], f), f)
            orbit = lockup_orbit(OperatingPoint(f, self.gamma, self.r, self.zeta), seed.tau, c, seed.hold,
                                 seed.lockups)
            if orbit is not None:
                self.orbits[f] = orbit
                self.values[f] = (orbit.e_d, orbit.regime, "continued")
                return orbit.e_d
        return self(f)

    def _same_stick_constants(self, seed: LockupOrbit, near: Sequence[float], f: float) -> list[tuple[float, float]]:
        """(f_s, C) of the neighbours' orbits within two grid steps of f with the seed's number of lock-ups, C that
        of the seed's stick phase (constant along a stick, −C on its mirror image half a period later, Eq. 5), so
        that the constants interpolate in f_s (Lagrange, up to three)."""
        known = []
        for g in near:
            o = self.orbits[g]
            if o.lockups != seed.lockups or abs(g - f) > 2.0 * self.step:
                continue
            c = o.stick_constant_near(seed.tau, min(o.hold, seed.hold))
            if c is not None:
                known.append((g, c))
        return known


def _sparse_scan(energy: Callable[[float], float], grid: Sequence[float]) -> list[float]:
    """``energy`` on every other point of ``grid`` (k odd) and the last one (γ < 1: e_d may rise up to full stick),
    then on the neighbours of every local maximum among those; -inf where not evaluated. The bracket is the whole
    scan's unless its best point is a spike narrower than two grid steps between two points that are not local
    maxima (validated against the whole scan, see ``_SCAN_POINTS``). About 11 from-rest solves instead of 15."""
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
    return scan


def from_rest_optimum(gamma: float, r: float, zeta: float, continued: bool = True) -> BranchOptimum | None:
    """r ≥ 1 where coexisting orbits make continuation unsafe (r > ``FAST_MAX_RATIO``, or the confirmation of
    :func:`continued_optimum` failed): the maximum of the from-rest e_d(f_s) (:class:`_FromRestEnergy`) by a sparse
    scan of (0, full stick) (:func:`_sparse_scan`) and a bounded Brent refinement of the best bracket. None when no
    point has a periodic steady state (the caller shoots).

    With ``continued``, Brent's points next to a lock-up orbit take the orbit continued from it
    (:meth:`_FromRestEnergy.continued`, r ≳ 4), and the optimum found is confirmed from rest; when that fails, the
    search is repeated from rest at every point.
    """
    full = smd.full_stick_threshold(r, zeta)
    if full == 0.0:
        return None
    curve = _FromRestEnergy(gamma, r, zeta, full / _SCAN_POINTS)
    grid = _scan_grid(full)
    maximum = _refined_maximum(curve, curve.continued if continued else curve, grid, _sparse_scan(curve, grid), full)
    if maximum is None:
        return None
    e_best, f_best = maximum
    _, regime, method = curve.values[f_best]
    if method == "continued":  # confirm from rest: the orbit continued along Brent's points is the one from rest
        if first_period_reaches(OperatingPoint(f_best, gamma, r, zeta), curve.orbits[f_best]):
            method = "lock-up map"
        else:
            e_rest, regime, method, _ = _from_rest_steady_state(f_best, gamma, r, zeta)
            if abs(e_rest - e_best) > 1e-9 * (1.0 + e_best):
                return from_rest_optimum(gamma, r, zeta, continued=False)
            e_best = e_rest
    return BranchOptimum(f_best, e_best, regime, _FROM_REST_METHODS[method])


# --------------------------------------------------------------------------------------------------------------------
# 3. Shooting


def _shooting_energy(point: OperatingPoint, previous: list[PeriodicOrbit | None]) -> float:
    """Static-arrest e_d at ``point`` by closed-form sliding where it holds, else shooting warm-started from
    ``previous[0]`` (when not None and not stuck), which is then replaced by the orbit found; -inf for none."""
    sliding = _sliding_energy(point.f_s, point.gamma, point.r, point.zeta)
    if sliding is not None:
        return sliding
    last = previous[0]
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


def _shooting_search(gamma: float, r: float, zeta: float, warm: bool) -> tuple[float, float]:
    """(f_s, e_d) of the maximum of :func:`_shooting_energy` on 39 points of (0, full stick), refined by bounded
    Brent to 1e-8 of full stick; with ``warm``, each shooting starts from the previous orbit (continuation)."""
    f_hi = smd.full_stick_threshold(r, zeta)
    grid = np.linspace(0.0, f_hi, 41)[1:-1]
    previous: list[PeriodicOrbit | None] = [None]

    def energy(f: float) -> float:
        if not warm:
            previous[0] = None
        return _shooting_energy(OperatingPoint(f, gamma, r, zeta), previous)

    values = [energy(float(f)) for f in grid]
    best = int(np.argmax(values))
    lo = float(grid[best - 1]) if best > 0 else 0.5 * float(grid[0])
    hi = float(grid[best + 1]) if best + 1 < len(grid) else 0.5 * (float(grid[-1]) + f_hi)
    result = minimize_scalar(lambda f: -energy(f), bounds=(lo, hi), method="bounded", options={"xatol": 1e-8 * f_hi})
    if -result.fun >= values[best]:
        return float(result.x), float(-result.fun)
    return float(grid[best]), float(values[best])


def shooting_optimum(gamma: float, r: float, zeta: float) -> BranchOptimum:
    """r ≥ 1: scan f_s over (0, full stick) (static arrest), then refine the best bracket by bounded Brent (the last
    resort after :func:`from_rest_optimum`, and the slow reference the tests compare it with).

    Continuous sliding is taken in closed form where it holds; other points by shooting, warm-started from the
    previous orbit (continuation along the scan). The optimum found is re-computed from rest; if the damper started
    at rest settles elsewhere (coexisting orbits), the whole search is repeated with every orbit from rest.
    """
    f_best, e_best = _shooting_search(gamma, r, zeta, warm=True)
    from_rest = periodic_orbit(OperatingPoint(f_best, gamma, r, zeta), arrest="static")
    if abs(from_rest.e_d - e_best) > 1e-9 * (1.0 + e_best):
        f_best, _ = _shooting_search(gamma, r, zeta, warm=False)
        from_rest = periodic_orbit(OperatingPoint(f_best, gamma, r, zeta), arrest="static")
    return BranchOptimum(f_best, from_rest.e_d, from_rest.regime, "numerical (shooting)")


# --------------------------------------------------------------------------------------------------------------------
# 4. Tracking: the optimum continued from a nearby r

#: Largest relative change of r that :func:`tracked_optimum` continues over (a slow sweep moves r by ~1e-3 per
#: window, a frequency secant by ~1e-4); beyond it the caller searches afresh.
TRACKING_MAX_STEP = 0.02
#: The same for a continuous-sliding optimum (Eq. 35), whose rival, an interior stick-slip maximum, is not tracked:
#: along a sweep with steps of 1e-3 (γ = 0.9, ζ = 0, past r ≈ 1.359 where that rival overtakes) the tracked sliding
#: optimum stayed up to 2.7e-3 (relative) below the global maximum (test_tracking_along_a_sweep), so only a frequency
#: secant's step (σ_f / f ~ 1e-4) is continued: its forward difference straddles a crossover only within 2e-4 of it.
SLIDING_TRACKING_MAX_STEP = 2e-4
#: Half-width of the local Brent bracket around the predicted f_opt, relative to full stick: the global search's
#: bracket is two scan steps (2/16 of full stick); this one is narrower where r moved less, never below 1e-4.
_TRACKING_BRACKET = 1.0 / _SCAN_POINTS


def _sliding_optimum_candidate(gamma: float, r: float, zeta: float, full: float) -> BranchOptimum | None:
    """The continuous-sliding optimum of Eq. (35) where it lies below full stick and is the steady state from rest
    there (the test of :func:`beyond_paper_optimum`), else None."""
    try:
        so = smd.sliding_optimum(r, zeta)
    except smd.ClosedFormError:
        return None
    f_opt = so.f_d / gamma
    if not (so.in_sliding and f_opt < full):
        return None
    try:
        smd.sliding_solution(so.f_d, r, zeta, static_friction=f_opt)
    except smd.ClosedFormError:
        return None
    return BranchOptimum(f_opt, so.e_d, "sliding", "closed form (Eq. 35)")


def _optimum_seed(previous: FrictionOptimum) -> tuple[float, float, float] | None:
    """(τ1, τ2, x1) of the symmetric stick-slip orbit at the previous optimum reached from rest (a Newton seed)."""
    point = OperatingPoint(previous.friction_opt, previous.gamma, previous.r, previous.zeta)
    orbit = symmetric_orbit_from_rest(point, UNKNOWN_THRESHOLDS, static_only=True)
    return None if orbit is None else (orbit.tau1, orbit.tau2, orbit.x1)


#: Secant iterations of :func:`_stationary_point` before it gives up (the caller's Brent takes over).
_SECANT_ITERATIONS = 8


def _stationary_point(curve: _ContinuedStaticEnergy, start: float, lo: float, hi: float, xatol: float,
                      curvature: float | None = None) -> tuple[float, float, float] | None:
    """(e_d, f_s, ∂²e_d/∂f_s²) of the maximum of ``curve`` near ``start`` as the root of ∂e_d/∂f_s of the continued
    stick-slip orbit (implicit function theorem,
    :func:`~frictiondamper_ros.physics.closed_forms.stick_slip_energy_gradient`) by the secant method: about four
    solves instead of Brent's nine to fifteen. The root is located to 1e-3 of ``xatol`` (e_d is quadratic there: an
    f_s error δ leaves ~δ² in e_d, far below Brent's own 1e-6 of full stick), and the step that lands within it is
    not solved again; the curvature returned is the last secant slope. ``curvature`` (< 0, that of the maximum at a
    nearby r) makes the first step a Newton step instead of a difference over 10 ``xatol``: at a frequency secant's
    step (|Δr|/r ≲ 1e-4) two solves instead of five.
    None, for the caller's Brent on the same bracket, unless every point is the stick-slip closed form, the
    iterations stay in (lo, hi) and the gradient falls through the root (a maximum)."""

    values: dict[float, float] = {}

    def gradient(f: float) -> float | None:
        values[f] = curve(f)
        if not math.isfinite(values[f]) or curve.methods[f] != "stick-slip" or curve.seed is None:
            return None
        try:
            return smd.stick_slip_energy_gradient(f, curve.gamma, curve.r, curve.zeta, *curve.seed, ratio=False)[0]
        except (ValueError, ArithmeticError):  # a singular Jacobian: Brent instead
            return None

    f0 = start
    if not lo < f0 < hi:
        return None
    g0 = gradient(f0)
    if g0 is None:
        return None
    f1 = min(start + 10.0 * xatol, hi)
    if curvature is not None and curvature < 0.0:
        newton = f0 - g0 / curvature
        if abs(newton - f0) <= 1e-3 * xatol:  # already at the root
            return values[f0], f0, curvature
        if lo < newton < hi:
            f1 = newton
    if f1 == f0:
        return None
    g1 = gradient(f1)
    for _ in range(_SECANT_ITERATIONS):
        if g1 is None or g1 == g0 or (g1 - g0) / (f1 - f0) >= 0.0:
            return None
        slope = (g1 - g0) / (f1 - f0)
        f2 = f1 - g1 / slope
        if not lo < f2 < hi:
            return None
        if abs(f2 - f1) <= 1e-3 * xatol:
            # Converged: f2 is the root, and e_d there is e_d(f1) + g1 (f2 − f1) to within |curvature| δ² / 2 with
            # δ ≤ 1e-3 xatol (~1e-18 of e_d), so no solve at f2. The orbit (``curve.seed``) stays f1's, a Newton
            # seed 1e-9 of full stick away.
            curve.methods[f2] = curve.methods[f1]
            return values[f1] + g1 * (f2 - f1), f2, slope
        f0, g0, f1 = f1, g1, f2
        g1 = gradient(f1)
    return None


def with_curvature(optimum: FrictionOptimum) -> FrictionOptimum:
    """``optimum`` with its ``energy_curvature`` c = ∂²e_d/∂f_s² and its ``friction_slope`` d f_opt/dr where it is an
    interior stick-slip maximum on the continued symmetric orbit (the kind :func:`tracked_optimum` continues, with
    its ``orbit_seed``): central differences of g = ∂e_d/∂f_s over ±1e-4 of full stick and over ±1e-4 r, and
    d f_opt/dr = −(∂g/∂r) / c (implicit function theorem on g = 0; truncation ~1e-8, roundoff ~1e-9 relative: they
    only place the first points of a later tracking, whose secant iterations decide the root). Unchanged elsewhere,
    or where a neighbour is not that orbit (then the slope alone is left out where only it fails). For precomputed
    optima (:mod:`.seeds`): four solves there save one or two in each window that starts from them."""
    if (optimum.energy_curvature is not None or optimum.regime != "stick-slip" or optimum.orbit_seed is None
            or not optimum.method.startswith("numerical (closed forms")):
        return optimum
    f_opt, r = optimum.friction_opt, optimum.r
    h = 1e-4 * smd.full_stick_threshold(r, optimum.zeta)
    low, high = (_continued_gradient(optimum, f, r) for f in (f_opt - h, f_opt + h))
    if low is None or high is None:
        return optimum
    curvature = (high - low) / (2.0 * h)
    step = 1e-4 * r
    below, above = (_continued_gradient(optimum, f_opt, ratio) for ratio in (r - step, r + step))
    slope = None if below is None or above is None or curvature == 0.0 else -(above - below) / (2.0 * step) / curvature
    return dataclasses.replace(optimum, energy_curvature=curvature, friction_slope=slope)


def _continued_gradient(optimum: FrictionOptimum, f_s: float, r: float) -> float | None:
    """∂e_d/∂f_s at (f_s, r) of the symmetric orbit continued from ``optimum.orbit_seed`` (same γ, ζ), None where
    that orbit is not the curve's value there (or below 0, above full stick, a singular Jacobian)."""
    if not 0.0 < f_s < smd.full_stick_threshold(r, optimum.zeta):
        return None
    found = _stick_slip_slope(_ContinuedStaticEnergy(optimum.gamma, r, optimum.zeta, optimum.orbit_seed), f_s)
    return None if found is None else found[1]


def with_edge_seed(optimum: FrictionOptimum) -> FrictionOptimum:
    """A continuous-sliding optimum (Eq. 35) at r ≥ 1 with γ < 1 with its ``orbit_seed``: the static-arrest
    stick-slip orbit just under full stick, the rival that :func:`tracked_optimum` compares it with, solved there
    from its Newton seed instead of by a continuation from f_s2. Unchanged elsewhere, or where that orbit is not the
    symmetric two-lock-up closed form (shooting decides there, with or without a seed). For precomputed optima
    (:mod:`.seeds`)."""
    if (optimum.method != "closed form (Eq. 35)" or optimum.gamma >= 1.0 or optimum.orbit_seed is not None
            or not smd.PAPER_MAX_RATIO <= optimum.r <= FAST_MAX_RATIO):
        return optimum
    edge = _ContinuedStaticEnergy(optimum.gamma, optimum.r, optimum.zeta)
    top = smd.full_stick_threshold(optimum.r, optimum.zeta) * (1.0 - BELOW_FULL_STICK)
    edge(top)
    if edge.methods[top] != "stick-slip":  # no symmetric two-lock-up orbit there: the tracking shoots, as without
        return optimum
    return dataclasses.replace(optimum, orbit_seed=edge.seed)


def _tracked_stick_slip(previous: FrictionOptimum, r: float, full: float, curve: _ContinuedStaticEnergy,
                        confirm: bool) -> BranchOptimum | None:
    """The static-arrest stick-slip maximum near the previous one: at the edge under full stick when it was there
    and e_d still rises there, else bounded Brent on a bracket around f_opt scaled with full stick (None when the
    maximum lies on the bracket's end: it moved further than the bracket, or it is not a local maximum there)."""
    gamma, zeta = previous.gamma, previous.zeta
    full_before = smd.full_stick_threshold(previous.r, zeta)
    top = full * (1.0 - BELOW_FULL_STICK)
    if previous.friction_opt >= full_before * (1.0 - 2.0 * BELOW_FULL_STICK):  # the edge
        e_top = curve(top)
        if not e_top >= curve(top - 1e-6 * full):
            return None
        f_best, e_best = top, e_top
    else:
        center = (previous.friction_opt / full_before * full if previous.friction_slope is None
                  else previous.friction_opt + previous.friction_slope * (r - previous.r))
        half = full * min(_TRACKING_BRACKET, max(1e-4, 20.0 * abs(r - previous.r) / previous.r))
        lo, hi = max(center - half, 1e-3 * full), min(center + half, top)
        xatol = 1e-6 * full
        found = _stationary_point(curve, center, lo, hi, xatol, previous.energy_curvature)
        if found is None:
            result = minimize_scalar(lambda f: -curve(float(f)), bounds=(lo, hi), method="bounded",
                                     options={"xatol": xatol})
            found = float(-result.fun), float(result.x), None
        e_best, f_best, curve.curvature = found
        if min(f_best - lo, hi - f_best) < 3.0 * xatol or not math.isfinite(e_best):
            return None
    method = curve.methods.get(f_best)
    if method == "sliding":
        return BranchOptimum(f_best, e_best, "sliding", "numerical (closed forms)")
    if method == "stick-slip" and not confirm:
        return BranchOptimum(f_best, e_best, "stick-slip", previous.method)
    known = curve.seed if method == "stick-slip" else None  # the orbit Brent ended on: the hint of the confirmation
    e_rest, regime, confirmation, _ = _from_rest_steady_state(f_best, gamma, r, zeta, known)
    if abs(e_rest - e_best) > 1e-9 * (1.0 + e_best):
        return None
    if method == "shooting":
        return BranchOptimum(f_best, e_rest, regime, "numerical (shooting)")
    how = "shooting" if confirmation == "shooting" else "the transient from rest"
    return BranchOptimum(f_best, e_rest, regime, f"numerical (closed forms, confirmed by {how})")


def tracked_optimum(previous: FrictionOptimum, r: float, *, confirm: bool = True) -> FrictionOptimum | None:
    """r ≥ 1: the optimum at (γ, r, ζ) continued from ``previous`` (same γ, ζ) at a nearby ratio, without the global
    scan: a warm start for a slowly varying frequency (a sweep, a frequency secant).

    The candidates are those of the global search's winner and its usual rival: the continuous-sliding optimum of
    Eq. (35) (closed form) and the stick-slip maximum near the previous one (:func:`_tracked_stick_slip`: the edge
    under full stick, or a local Brent on the same objective with the same tolerance as the global refinement,
    confirmed from rest in the same way). The result is accepted only when it is of the same kind (sliding closed
    form, stick-slip edge, interior stick-slip maximum) as ``previous``: a change of kind is where another maximum
    may have overtaken, so there (and for r > ``FAST_MAX_RATIO``, |Δr|/r > ``TRACKING_MAX_STEP``, or the local
    maximum not found) None is returned and the caller searches afresh. Checked against the global search at the
    former worst points and along chains of continuations in the tests (same f_opt and e_d_max to the search's
    tolerance), and along sweeps r = 1 → 4 of five dampers (γ 0.5–1, ζ 0–0.1, steps 1e-4 to 1e-2: no mismatch).

    The Newton seed is the stick-slip orbit near the previous optimum (``previous.orbit_seed``, which each result
    carries on; for a searched ``previous`` the orbit from rest at its optimum is solved for, ~0.2 ms).

    ``confirm=False`` skips the confirmation from rest of a stick-slip result (and keeps ``previous.method``): for
    a frequency secant's step (|Δr|/r ≲ 1e-3) from a confirmed optimum, where the orbit from rest moves
    continuously with r except across a basin boundary, where a forward difference means nothing anyway.
    """
    try:
        return _tracked(previous, r, confirm)
    except (ValueError, PeriodicOrbitNotFoundError):  # e.g. an orbit grazing a switching boundary: search afresh
        return None


def _tracked(previous: FrictionOptimum, r: float, confirm: bool) -> FrictionOptimum | None:
    """The body of :func:`tracked_optimum`."""
    if not (previous.r >= smd.PAPER_MAX_RATIO and r >= smd.PAPER_MAX_RATIO and r <= FAST_MAX_RATIO
            and previous.r <= FAST_MAX_RATIO and abs(r - previous.r) <= TRACKING_MAX_STEP * previous.r):
        return None
    gamma, zeta = previous.gamma, previous.zeta
    full = smd.full_stick_threshold(r, zeta)
    seed = curvature = None
    if previous.method == "closed form (Eq. 35)":
        if abs(r - previous.r) > SLIDING_TRACKING_MAX_STEP * previous.r:
            return None
        branch = _sliding_optimum_candidate(gamma, r, zeta, full)
        if branch is None:
            return None
        # γ < 1: the stick-slip maximum at the edge under full stick is what overtakes the sliding one as r grows
        # (γ = 1: e_d vanishes at the edge, and the maximum moves continuously into stick-slip, where the closed
        # form's in_sliding test fails).
        # The edge's orbit is continued from ``previous.orbit_seed`` where it carries one (:func:`with_edge_seed`)
        # and carried on in the result: a Newton solve instead of a continuation from f_s2 (~0.3 ms).
        if gamma < 1.0:
            top = full * (1.0 - BELOW_FULL_STICK)
            edge = _ContinuedStaticEnergy(gamma, r, zeta, previous.orbit_seed)
            if edge(top) > branch.e_d_max * (1.0 - 1e-9):
                return None
            seed = edge.seed if edge.methods[top] == "stick-slip" else None
    elif previous.method.startswith("numerical (closed forms") and previous.regime == "stick-slip":
        curve = _ContinuedStaticEnergy(gamma, r, zeta, previous.orbit_seed or _optimum_seed(previous))
        branch = _tracked_stick_slip(previous, r, full, curve, confirm)
        seed, curvature = curve.seed, curve.curvature
        if branch is None or branch.regime != previous.regime:
            return None
        sliding = _sliding_optimum_candidate(gamma, r, zeta, full)
        if sliding is not None and sliding.e_d_max >= branch.e_d_max * (1.0 - 1e-9):
            return None
    else:
        return None
    return FrictionOptimum(gamma, r, zeta, branch.friction_opt, branch.e_d_max, branch.regime, branch.method,
                           orbit_seed=seed, energy_curvature=curvature)


#: Largest relative change of r over which :func:`stepped_optimum` takes one Newton step: a frequency secant's
#: (σ_f / f ≲ 1.25e-4 for the tone estimator's 0.05 Hz at 400 Hz and up), as for ``SLIDING_TRACKING_MAX_STEP``.
STEPPED_MAX_STEP = 2e-4


def stepped_optimum(previous: FrictionOptimum, r: float) -> FrictionOptimum | None:
    """The stick-slip maximum at a frequency secant's r (|Δr|/r ≤ ``STEPPED_MAX_STEP``) from ``previous`` (same
    γ, ζ, a confirmed stick-slip maximum on the continued symmetric orbit) with one solve of that orbit, for the
    optimum's frequency slope (a forward difference over the step), not as an optimum of its own: instead of the
    ~3 solves of :func:`tracked_optimum`'s converged secant iterations (:func:`_newton_step`) or its 2 at the edge
    under full stick (:func:`_edge_step`). The sliding optimum of Eq. (35) is checked as a rival as in
    :func:`tracked_optimum`. None (the caller tracks instead) unless ``previous`` is such a maximum with an orbit
    seed and the orbit at the new point is the valid, stable symmetric stick-slip closed form."""
    if not (previous.regime == "stick-slip" and previous.method.startswith("numerical (closed forms")
            and previous.orbit_seed is not None and min(r, previous.r) >= smd.PAPER_MAX_RATIO
            and max(r, previous.r) <= FAST_MAX_RATIO and abs(r - previous.r) <= STEPPED_MAX_STEP * previous.r):
        return None
    gamma, zeta = previous.gamma, previous.zeta
    full = smd.full_stick_threshold(r, zeta)
    curve = _ContinuedStaticEnergy(gamma, r, zeta, previous.orbit_seed)
    if previous.friction_opt >= smd.full_stick_threshold(previous.r, zeta) * (1.0 - 2.0 * BELOW_FULL_STICK):
        found = _edge_step(curve, full)
    else:
        found = _newton_step(curve, previous, full)
    if found is None:
        return None
    f_opt, e_max, curvature = found
    sliding = _sliding_optimum_candidate(gamma, r, zeta, full)
    if sliding is not None and sliding.e_d_max >= e_max * (1.0 - 1e-9):
        return None
    return FrictionOptimum(gamma, r, zeta, f_opt, e_max, "stick-slip", previous.method, orbit_seed=curve.seed,
                           energy_curvature=curvature)


def _stick_slip_slope(curve: _ContinuedStaticEnergy, f_s: float) -> tuple[float, float] | None:
    """(e_d, ∂e_d/∂f_s) of ``curve`` at f_s where it is the continued stick-slip closed form (implicit function
    theorem, :func:`~frictiondamper_ros.physics.closed_forms.stick_slip_energy_gradient`), else None (without the
    shooting that :meth:`_ContinuedStaticEnergy.__call__` would run there: the caller's tracking runs it)."""
    e_d = curve.stick_slip(f_s)
    if e_d is None or not math.isfinite(e_d):
        return None
    try:
        return e_d, smd.stick_slip_energy_gradient(f_s, curve.gamma, curve.r, curve.zeta, *curve.seed,
                                                   ratio=False)[0]
    except (ValueError, ArithmeticError):  # a singular Jacobian: tracked_optimum's Brent instead
        return None


def _edge_step(curve: _ContinuedStaticEnergy, full: float) -> tuple[float, float, None] | None:
    """(f_opt, e_d_max, None) of the maximum at the edge under full stick: the point and the e_d that
    :func:`tracked_optimum` returns there (the same solve from the same seed: the same bits), with its test that e_d
    still rises at the edge, e_d(top) ≥ e_d(top − 1e-6 full stick), taken as ∂e_d/∂f_s ≥ 0 at the top (one solve
    instead of two; the two tests differ only where the slope there is within ~|∂²e_d/∂f_s²| · 5e-7 full stick of
    zero, where the maximum leaves the edge within the step anyway)."""
    top = full * (1.0 - BELOW_FULL_STICK)
    found = _stick_slip_slope(curve, top)
    if found is None or not found[1] >= 0.0:
        return None
    return top, found[0], None


def _newton_step(curve: _ContinuedStaticEnergy, previous: FrictionOptimum,
                 full: float) -> tuple[float, float, float] | None:
    """(f_opt, e_d_max, curvature) of an interior maximum as one Newton step on ∂e_d/∂f_s from f_opt of
    ``previous`` scaled with full stick: f_opt − g/c, e_d − g²/(2c) with g = ∂e_d/∂f_s there and c =
    ``previous.energy_curvature`` (None unless c < 0).

    Error bound: the step Δ = −g/c is ~|Δr|/r × f_opt; the Newton step leaves an f_opt error of order
    |∂³e_d/∂f_s³| Δ² / (2|c|) (the change of curvature) plus |Δ| δc/|c| (c itself is a secant slope), quadratic in
    the step: against the converged tracking 3e-9 to 6e-9 relative at |Δr|/r = 1e-4 and at most 2.3e-8 at 2e-4
    (γ 0.8–1, r 1.5–3.2, test_physics_tracking.py), at most 4e-5 of the forward difference of f_opt over the step;
    e_d_max, flat there, within 2e-12 (at most 4e-9 of its difference). On the cold grid of
    ``benchmarks/bench_model.py --worst`` the σ of the optimal normal force move by at most 1.6e-6 relative and
    those of the maximum power by 8e-11."""
    curvature = previous.energy_curvature
    if curvature is None or not curvature < 0.0:
        return None
    center = previous.friction_opt / smd.full_stick_threshold(previous.r, previous.zeta) * full
    found = _stick_slip_slope(curve, center)
    if found is None:
        return None
    e_center, slope = found
    f_opt = center - slope / curvature
    if not 0.0 < f_opt < full * (1.0 - BELOW_FULL_STICK):
        return None
    return f_opt, e_center - 0.5 * slope * slope / curvature, curvature


def beyond_paper_optimum(gamma: float, r: float, zeta: float) -> FrictionOptimum:
    """r ≥ 1: the best of :func:`continued_optimum`, :func:`from_rest_optimum` and :func:`shooting_optimum` (the
    first that finds one), unless the continuous-sliding optimum of Eq. (35) lies below full stick, is the steady
    state from rest there, and dissipates at least as much (to 1e-9 relative)."""
    try:
        so: smd.SlidingOptimum | None = smd.sliding_optimum(r, zeta)
    except smd.ClosedFormError:
        so = None
    branch = continued_optimum(gamma, r, zeta) or from_rest_optimum(gamma, r, zeta) or shooting_optimum(gamma, r, zeta)
    full = smd.full_stick_threshold(r, zeta)
    if so is not None and so.in_sliding and so.f_d / gamma < full and so.e_d >= branch.e_d_max * (1.0 - 1e-9):
        f_opt = so.f_d / gamma
        try:
            smd.sliding_solution(so.f_d, r, zeta, static_friction=f_opt)
            branch = BranchOptimum(f_opt, so.e_d, "sliding", "closed form (Eq. 35)")
        except smd.ClosedFormError:
            pass
    return FrictionOptimum(gamma, r, zeta, branch.friction_opt, branch.e_d_max, branch.regime, branch.method,
                           orbit_seed=branch.orbit_seed)
