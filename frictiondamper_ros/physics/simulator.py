"""Exact event-driven, piecewise-analytic simulator of the friction damper (López, Busturia & Nijmeijer 2004).

Non-dimensional model (errata box of the paper; τ = ω0 t, x = x2 / X0, base displacement sin τ, base velocity
cos τ, v = x' = dx/dτ, relative velocity u = cos τ − v):

- slip:  x'' + 2ζ r x' + r² x = f_d · s,  s = sign(u) the direction of the friction force on the block,
  f_d = γ f_s (Eq. A.1; f_d = f_s = f_r of Eq. 2 when γ = 1);
- stick: x' = cos τ, x'' = −sin τ; the friction force the stick needs is
  F_req(τ, x) = −sin τ + 2ζ r cos τ + r² x, and the stick holds while |F_req| ≤ f_s (Eqs. 1, 2, A.2). When
  |F_req| reaches f_s the block breaks away, slipping in direction sign(F_req).
- at a zero of u reached while slipping (Appendix A): |F_req| ≤ f_d sticks, |F_req| > f_s slides through
  (friction reverses); in between (only when γ < 1) the ``arrest`` rule decides: ``"static"`` sticks (classical
  Coulomb friction with stiction: static friction re-establishes at any instantaneous zero of relative velocity),
  ``"dynamic"`` slides through (only a block that is already at rest has static friction). In the "uncertain" band
  f_s2 < f_s < f_s1 of Appendix A (Eqs. A.5, A.8) the rules give different periodic orbits: "static" the
  stick-slip branch of Fig. 9 (lower curve), "dynamic" the continuous-sliding branch (upper curve).
  A zero of u that is only touched (F_req = s f_d, u returns to the side it came from) does not end the phase.
- energy dissipated per base period, normalized by m ω0² X0² (Eqs. 19, 20): e_d = f_d ∮ |u| dτ.

Between events the equations are linear with constant coefficients and a constant (slip) or sinusoidal (stick)
forcing, so each phase is evaluated in closed form (exponentials and sines, with a power series where r·Δτ is
small so that r → 0, the free mass x'' = ±f_d, needs no division by r). Slip ends at the first zero of u, found by
scanning the analytic solution with a step of 1/24 of the fastest period (base or damped natural), also detecting
dips of |u| between scan points through the sign changes of u' (located with :func:`scipy.optimize.brentq`), then
refined by bracketed Newton iterations (bisection whenever a step leaves the bracket) to a few ulps of τ.
Stick ends where F_req = ±f_s, a sinusoid plus a constant, solved with arcsin and polished by Newton. The energy
of a slip phase is exact: u keeps its sign inside a phase, so ∫|u| dτ = |Δ(sin τ − x)|.

References
----------
I. López, J. M. Busturia, H. Nijmeijer, "Energy dissipation of a friction damper", J. Sound Vib. 278 (2004)
539–561: Eqs. (1)–(9), (19)–(20), (26)–(31), Appendix A (A.1)–(A.8) and Appendix B (B.1)–(B.14).
"""

from __future__ import annotations

import bisect
import functools
import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy.optimize import brentq

from frictiondamper_ros.physics.parameters import OperatingPoint, require_finite

__all__ = [
    "ARREST_RULES",
    "PeriodicOrbit",
    "PeriodicOrbitNotFoundError",
    "Segment",
    "Trajectory",
    "one_period_map",
    "periodic_orbit",
    "simulate",
    "stuck_force_amplitude",
]

ArrestRule = Literal["static", "dynamic"]
#: Valid values of the ``arrest`` parameter (see the module docstring).
ARREST_RULES: tuple[str, ...] = ("static", "dynamic")

TWO_PI = 2.0 * math.pi
#: Below this value of r·Δτ the slip-phase basis functions are evaluated from their Taylor series.
_SERIES_LIMIT = 0.05
_SERIES_TERMS = 14
#: Scan step of the slip-phase root search as a fraction of the fastest period (base 2π or 2π/ω_d).
_STEPS_PER_PERIOD = 24
#: Relative velocities at or below this magnitude at the start of a slip phase count as zero.
_ZERO_VELOCITY = 1e-14
#: Stick/slip phases shorter than this in τ count as zero length (degenerate grazing guard).
_TINY = 1e-13
_BRENT_XTOL = 1e-15
#: Below this frequency ratio the Newton shooting treats the position as a nearly neutral coordinate.
_SOFT_SPRING = 0.1


# ----------------------------------------------------------------------------------------------------------------
# Closed-form phase solutions
# ----------------------------------------------------------------------------------------------------------------


class _Dynamics:
    """Constants of the slip ODE x'' + c x' + k x = F that depend on (r, ζ) only: c = 2ζr, k = r², a = ζr, ω_d,
    the series of the basis functions, and the basis on the scan grid (cached per chunk)."""

    __slots__ = (
        "G1_poly", "R", "a", "c", "chunk", "g_poly", "gp_poly", "grids", "k", "phi", "r", "rho", "series_matrix",
        "step", "wd", "zeta",
    )

    def __init__(self, r: float, zeta: float) -> None:
        self.r = r
        self.zeta = zeta
        self.k = r * r
        self.c = 2.0 * zeta * r
        self.a = zeta * r
        self.wd = r * math.sqrt(1.0 - zeta * zeta)
        self.rho = zeta / math.sqrt(1.0 - zeta * zeta)
        # Stick force F_req = (r² − 1) sin τ + 2ζr cos τ + C = R sin(τ + φ) + C (:func:`_stick_end`).
        self.R = math.hypot(self.k - 1.0, self.c)
        self.phi = math.atan2(self.c, self.k - 1.0)
        self.step = TWO_PI / max(1.0, self.wd, r) / _STEPS_PER_PERIOD
        # Scan chunk: half a base period of grid points, at most 32 (at large r most slip phases end within 32
        # points, and the products and lists of a longer chunk would mostly go unused).
        self.chunk = min(math.ceil(math.pi / self.step) + 1, 32)
        self.grids: dict[int, tuple[list[float], np.ndarray]] = {}
        # Taylor coefficients of the impulse response g (g'' + c g' + k g = 0, g(0) = 0, g'(0) = 1):
        # d_n = g^(n)(0), d_{n+2} = −c d_{n+1} − k d_n. Polynomials (highest power first, for Horner).
        n = _SERIES_TERMS + 2
        d = [0.0, 1.0]
        for _ in range(n):
            d.append(-self.c * d[-1] - self.k * d[-2])
        fact = [math.factorial(i) for i in range(n + 2)]
        self.g_poly = [d[i] / fact[i] for i in range(_SERIES_TERMS, -1, -1)]  # Σ d_n t^n / n!
        self.gp_poly = [d[i + 1] / fact[i] for i in range(_SERIES_TERMS, -1, -1)]  # Σ d_{n+1} t^n / n!
        # G1 = ∫ g = Σ d_n t^{n+1} / (n+1)!; stored as a polynomial in t including the t^0 term (= 0).
        self.G1_poly = [d[i - 1] / fact[i] for i in range(_SERIES_TERMS + 1, 0, -1)] + [0.0]
        # Same series as a (powers t^0 … t^(N−1)) × (g, g', G1) matrix for vectorized evaluation.
        powers = _SERIES_TERMS + 2
        matrix = np.zeros((powers, 3))
        for i in range(powers):
            matrix[i, 0] = d[i] / fact[i]
            matrix[i, 1] = d[i + 1] / fact[i]
            matrix[i, 2] = d[i - 1] / fact[i] if i >= 1 else 0.0
        self.series_matrix = matrix


@functools.lru_cache(maxsize=512)
def _dynamics(r: float, zeta: float) -> _Dynamics:
    return _Dynamics(r, zeta)


class _Coefficients:
    """Per-operating-point constants: the (r, ζ) dynamics plus f_s and f_d = γ f_s."""

    __slots__ = (
        "G1_poly", "R", "a", "c", "chunk", "dyn", "f_d", "f_s", "g_poly", "gp_poly", "k", "phi", "r", "rho",
        "series_matrix", "step", "wd", "zeta",
    )

    def __init__(self, point: OperatingPoint) -> None:
        dyn = _dynamics(point.r, point.zeta)
        self.dyn = dyn
        self.r, self.zeta, self.k, self.c, self.a, self.wd, self.rho, self.R, self.phi = (
            dyn.r, dyn.zeta, dyn.k, dyn.c, dyn.a, dyn.wd, dyn.rho, dyn.R, dyn.phi
        )
        self.step, self.chunk = dyn.step, dyn.chunk
        self.g_poly, self.gp_poly, self.G1_poly, self.series_matrix = (
            dyn.g_poly, dyn.gp_poly, dyn.G1_poly, dyn.series_matrix
        )
        self.f_s = point.f_s
        self.f_d = point.f_d


def _scan_grid(co: _Coefficients, m: int) -> tuple[list[float], np.ndarray]:
    """Chunk m of the slip scan grid, t_j = (m·chunk + j)·step for j = 0..chunk (a list: the scan walks it in
    Python), and the matrix B whose columns are [cos t, sin t, 1, P, g, G1, g'] at those t (so u and u' of any slip
    phase are B @ weights)."""
    grids = co.dyn.grids
    cached = grids.get(m)
    if cached is not None:
        return cached
    t = (m * co.chunk + np.arange(co.chunk + 1)) * co.step
    p, g, gp, G1 = _basis_vec(co, t)
    B = np.column_stack([np.cos(t), np.sin(t), np.ones_like(t), p, g, G1, gp])
    points = t.tolist()
    if len(grids) < 64:
        grids[m] = (points, B)
    return points, B


def _horner(poly: list[float], t: float) -> float:
    acc = 0.0
    for coefficient in poly:
        acc = acc * t + coefficient
    return acc


def _basis(co: _Coefficients, t: float) -> tuple[float, float, float, float]:
    """Slip basis at elapsed time t ≥ 0: (P, g, g', G1) with P = g' + c g, G1 = ∫₀ᵗ g.

    The slip solution from (x0, v0) with constant force F is x = x0 P + v0 g + F G1, v = −k x0 g + v0 g' + F g,
    i.e. Φ(t) = e^{A t} = [[P, g], [−k g, g']] with A = [[0, 1], [−r², −2ζr]] (Eq. B.1 as corrected, B.2).
    """
    if co.r * t < _SERIES_LIMIT:
        g = _horner(co.g_poly, t)
        gp = _horner(co.gp_poly, t)
        return gp + co.c * g, g, gp, _horner(co.G1_poly, t)
    e = math.exp(-co.a * t)
    sn = math.sin(co.wd * t)
    cs = math.cos(co.wd * t)
    p = e * (cs + co.rho * sn)
    return p, e * sn / co.wd, e * (cs - co.rho * sn), (1.0 - p) / co.k


def _basis_vec(co: _Coefficients, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Vectorized :func:`_basis`."""
    t = np.asarray(t, dtype=float)
    if co.r == 0.0:
        return np.ones_like(t), t.copy(), np.ones_like(t), 0.5 * t * t
    e = np.exp(-co.a * t)
    sn = np.sin(co.wd * t)
    cs = np.cos(co.wd * t)
    esn = e * sn
    ecs = e * cs
    p = ecs + co.rho * esn
    g = esn / co.wd
    gp = ecs - co.rho * esn
    with np.errstate(divide="ignore", invalid="ignore"):  # k = r² underflows for tiny r: the series below applies
        G1 = (1.0 - p) / co.k
    small = t < _SERIES_LIMIT / co.r
    if small.any():
        values = np.vander(t[small], _SERIES_TERMS + 2, increasing=True) @ co.series_matrix
        g[small] = values[:, 0]
        gp[small] = values[:, 1]
        G1[small] = values[:, 2]
        p[small] = values[:, 1] + co.c * values[:, 0]
    return p, g, gp, G1


def _slip_state(co: _Coefficients, t: float, x0: float, v0: float, force: float) -> tuple[float, float]:
    p, g, gp, G1 = _basis(co, t)
    return x0 * p + v0 * g + force * G1, -co.k * x0 * g + v0 * gp + force * g


def _required_friction(co: _Coefficients, tau: float, x: float) -> float:
    """F_req = −sin τ + 2ζ r cos τ + r² x: friction force that keeps the block stuck (errata box, Eq. 2)."""
    return -math.sin(tau) + co.c * math.cos(tau) + co.k * x


# ----------------------------------------------------------------------------------------------------------------
# Results
# ----------------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Segment:
    """One phase of motion between two events (non-dimensional time τ = ω0 t).

    Attributes
    ----------
    kind : {"stick", "slip"}
        Phase kind.
    direction : int
        Sign s of the friction force on the block during slip (+1 when the base moves faster than the block,
        u = cos τ − x' > 0); 0 for stick.
    tau_start, tau_end : float
        Phase limits in τ.
    x_start, v_start : float
        State (x = x2 / X0, v = dx/dτ) at ``tau_start``.
    x_end, v_end : float
        State at ``tau_end``.
    """

    kind: Literal["stick", "slip"]
    direction: int
    tau_start: float
    tau_end: float
    x_start: float
    v_start: float
    x_end: float
    v_end: float

    @property
    def duration(self) -> float:
        """Phase length Δτ = tau_end − tau_start."""
        return self.tau_end - self.tau_start


_new_object = object.__new__


def _segment(
    kind: str, direction: int, tau_start: float, tau_end: float, x_start: float, v_start: float, x_end: float,
    v_end: float,
) -> Segment:
    """``Segment(...)`` without the frozen dataclass ``__init__`` (eight ``object.__setattr__`` calls, ~1 µs: a
    tenth of an event's cost), for the simulator's inner loop. The same instance: fields in the instance dict."""
    seg = _new_object(Segment)
    seg.__dict__.update(kind=kind, direction=direction, tau_start=tau_start, tau_end=tau_end, x_start=x_start,
                        v_start=v_start, x_end=x_end, v_end=v_end)
    return seg


def _segment_energy(f_d: float, seg: Segment) -> float:
    """f_d ∫|u| dτ over a slip segment: u keeps its sign inside, so it is f_d |Δ(sin τ − x)| (Eq. 19)."""
    if seg.kind != "slip":
        return 0.0
    return f_d * abs((math.sin(seg.tau_end) - seg.x_end) - (math.sin(seg.tau_start) - seg.x_start))


def _states_on_segments(
    co: _Coefficients, segments: tuple[Segment, ...], tau: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    starts = np.array([s.tau_start for s in segments])
    index = np.clip(np.searchsorted(starts, tau, side="right") - 1, 0, len(segments) - 1)
    x = np.empty_like(tau)
    v = np.empty_like(tau)
    kinds = np.array([s.kind == "slip" for s in segments])
    tau_s = starts[index]
    x_s = np.array([s.x_start for s in segments])[index]
    v_s = np.array([s.v_start for s in segments])[index]
    force = np.array([co.f_d * s.direction for s in segments])[index]
    slip = kinds[index]
    stick = ~slip
    if np.any(stick):
        x[stick] = x_s[stick] + np.sin(tau[stick]) - np.sin(tau_s[stick])
        v[stick] = np.cos(tau[stick])
    if np.any(slip):
        p, g, gp, G1 = _basis_vec(co, tau[slip] - tau_s[slip])
        x[slip] = x_s[slip] * p + v_s[slip] * g + force[slip] * G1
        v[slip] = -co.k * x_s[slip] * g + v_s[slip] * gp + force[slip] * g
    return x, v


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A simulated motion: the sequence of stick and slip phases from ``tau0`` to ``tau_end``.

    Attributes
    ----------
    point : OperatingPoint
        Operating point (f_s, γ, r, ζ).
    arrest : {"static", "dynamic"}
        Rule applied at zeros of relative velocity with f_d < |F_req| ≤ f_s (module docstring).
    segments : tuple of Segment
        Consecutive phases; the last one is cut at ``tau_end`` (it may continue physically).
    tau0, tau_end : float
        Simulated interval.
    """

    point: OperatingPoint
    arrest: str
    segments: tuple[Segment, ...]
    tau0: float
    tau_end: float

    def state_at(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Block state (x, v = dx/dτ) at the instants ``tau`` (exact, from the phase solutions; Figs. 3, 4).

        Raises ValueError when an instant lies outside [tau0, tau_end].
        """
        tau = np.asarray(tau, dtype=float)
        outside = tau.size and (tau.min() < self.tau0 - 1e-12 or tau.max() > self.tau_end + 1e-12)
        if not np.all(np.isfinite(tau)) or outside:
            raise ValueError(f"tau must lie in [{self.tau0:g}, {self.tau_end:g}]")
        flat = tau.ravel()
        x, v = _states_on_segments(_Coefficients(self.point), self.segments, flat)
        return x.reshape(tau.shape), v.reshape(tau.shape)

    def energy_per_period(self) -> np.ndarray:
        """e_d over each complete base period [tau0 + 2πk, tau0 + 2π(k+1)], normalized by m ω0² X0² (Eqs. 19, 20)."""
        count = math.floor((self.tau_end - self.tau0) / TWO_PI + 1e-9)
        co = _Coefficients(self.point)
        bounds = self.tau0 + TWO_PI * np.arange(count + 1)
        out = np.zeros(count)
        if count == 0:
            return out
        xb, _ = _states_on_segments(co, self.segments, bounds)
        f_d = self.point.f_d
        for seg in self.segments:
            if seg.kind != "slip":
                continue
            first = math.floor((seg.tau_start - self.tau0) / TWO_PI)
            last = math.floor((seg.tau_end - self.tau0) / TWO_PI - 1e-12)
            first = max(first, 0)
            last = min(last, count - 1)
            for k in range(first, last + 1):
                lo, hi = bounds[k], bounds[k + 1]
                if seg.tau_start >= lo:
                    a_tau, a_x = seg.tau_start, seg.x_start
                else:
                    a_tau, a_x = lo, xb[k]
                if seg.tau_end <= hi:
                    b_tau, b_x = seg.tau_end, seg.x_end
                else:
                    b_tau, b_x = hi, xb[k + 1]
                if b_tau > a_tau:
                    out[k] += f_d * abs((math.sin(b_tau) - b_x) - (math.sin(a_tau) - a_x))
        return out

    def friction_sign_changes(self) -> np.ndarray:
        """Instants τ where the friction force changes sign while slipping (slip → reversed slip events).

        In continuous sliding these are the velocity extrema of the block (times t1 of Sec. 2.1); their spacings
        divided by π (half cycle) and 2π (full cycle) are the quantities of Fig. 4.
        """
        times = [
            a.tau_end
            for a, b in zip(self.segments[:-1], self.segments[1:], strict=True)
            if a.kind == "slip" and b.kind == "slip" and a.direction != b.direction
        ]
        return np.array(times)

    def switching_instants(self) -> np.ndarray:
        """All event instants τ (ends of every phase except the last, which is cut at tau_end)."""
        return np.array([s.tau_end for s in self.segments[:-1]])

    def lockup_instants(self) -> np.ndarray:
        """Instants τ where the block locks to the base (slip → stick)."""
        return np.array(
            [
                a.tau_end
                for a, b in zip(self.segments[:-1], self.segments[1:], strict=True)
                if a.kind == "slip" and b.kind == "stick"
            ]
        )


# ----------------------------------------------------------------------------------------------------------------
# Event location
# ----------------------------------------------------------------------------------------------------------------


def _stick_end(
    co: _Coefficients, tau_s: float, x_s: float, tau_limit: float, skip_current: bool = False
) -> tuple[float, int]:
    """End of a stick phase started at (tau_s, x_s): first τ where F_req crosses ±f_s outward.

    F_req(τ) = (r² − 1) sin τ + 2ζr cos τ + r² (x_s − sin τ_s) = R sin(τ + φ) + C. Returns (τ_b, s) with the
    break-away direction s = ±1, or (tau_limit, 0) when the block stays stuck up to tau_limit. A tangential touch of
    ±f_s is not a break-away (the stick force stays admissible). ``skip_current`` ignores a crossing at tau_s itself
    (used after a degenerate, zero-length break-away: the block stays stuck through a grazing touch).
    """
    f_s = co.f_s
    alpha = co.k - 1.0
    beta = co.c
    C = co.k * (x_s - math.sin(tau_s))
    force0 = alpha * math.sin(tau_s) + beta * math.cos(tau_s) + C
    dforce0 = alpha * math.cos(tau_s) - beta * math.sin(tau_s)
    scale = 1e-14 * (1.0 + abs(C))
    if skip_current:
        pass
    elif force0 > f_s + scale or (force0 >= f_s - scale and dforce0 > 0.0):
        return tau_s, 1
    if force0 < -f_s - scale or (force0 <= -f_s + scale and dforce0 < 0.0):
        return tau_s, -1
    R = co.R  # math.hypot(alpha, beta), per (r, ζ)
    if R == 0.0:
        return tau_limit, 0
    theta_s = tau_s + co.phi  # φ = atan2(beta, alpha)
    best = math.inf
    best_s = 0
    for s in (1, -1):
        w = (s * f_s - C) / R
        if abs(w) >= 1.0:
            continue
        theta_star = math.asin(w) if s > 0 else math.pi - math.asin(w)
        delta = (theta_star - theta_s) % TWO_PI
        if skip_current and (delta < 1e-9 or delta > TWO_PI - 1e-9):
            delta = TWO_PI if delta < 1e-9 else delta + TWO_PI
        if delta < best:
            best, best_s = delta, s
    if best_s == 0 or tau_s + best >= tau_limit:
        return tau_limit, 0
    tau_b = tau_s + best
    target = best_s * f_s
    for _ in range(2):  # Newton polish on the direct expression of F_req
        F = alpha * math.sin(tau_b) + beta * math.cos(tau_b) + C
        dF = alpha * math.cos(tau_b) - beta * math.sin(tau_b)
        if abs(dF) < 1e-8:
            break
        step = (F - target) / dF
        if abs(step) > 1e-6:
            break
        tau_b -= step
    tau_b = max(tau_b, tau_s)
    if tau_b >= tau_limit:
        return tau_limit, 0
    return tau_b, best_s


def _slip_end(
    co: _Coefficients,
    tau_s: float,
    x0: float,
    v0: float,
    s: int,
    from_zero: bool,
    tau_limit: float,
    noise: float = 0.0,
) -> float | None:
    """First τ > tau_s (≤ tau_limit) where the relative velocity u = cos τ − v of a slip phase returns to zero.

    ``s`` is the slip direction (u has the sign of s inside the phase); ``from_zero`` says the phase starts at
    u = 0 (after a break-away or a reversal), so the start itself is not a root. Returns None when there is no zero
    before ``tau_limit``. ``noise`` > 0 (relative to 1 + |x0| + |v0|) ends the root refinement at that level of u
    (:func:`_bracketed_root`).
    """
    t_max = tau_limit - tau_s
    if t_max <= 0.0:
        return None
    force = s * co.f_d
    noise *= 1.0 + abs(x0) + abs(v0)
    k, c, r, a, wd, rho = co.k, co.c, co.r, co.a, co.wd, co.rho
    minus_kx0 = -k * x0
    exp, sin, cos = math.exp, math.sin, math.cos

    def state(t: float) -> tuple[float, float]:
        # _slip_state with _basis inlined (the same operations in the same order: the same floats), for speed.
        if r * t < _SERIES_LIMIT:
            g = _horner(co.g_poly, t)
            gp = _horner(co.gp_poly, t)
            return x0 * (gp + c * g) + v0 * g + force * _horner(co.G1_poly, t), minus_kx0 * g + v0 * gp + force * g
        e = exp(-a * t)
        sn = sin(wd * t)
        cs = cos(wd * t)
        p = e * (cs + rho * sn)
        g = e * sn / wd
        return x0 * p + v0 * g + force * ((1.0 - p) / k), minus_kx0 * g + v0 * (e * (cs - rho * sn)) + force * g

    def su(t: float) -> float:
        return s * (cos(tau_s + t) - state(t)[1])

    def sdu(t: float) -> float:
        x, v = state(t)
        return s * (-sin(tau_s + t) - (force - k * x - c * v))

    def su_and_derivative(t: float) -> tuple[float, float]:
        x, v = state(t)
        tau = tau_s + t
        return s * (cos(tau) - v), s * (-sin(tau) - (force - k * x - c * v))

    cs, sn = cos(tau_s), sin(tau_s)
    weights = np.array(
        [
            s * cs, -s * sn,
            -s * sn, -s * cs,
            0.0, -s * force,
            0.0, s * k * x0,
            s * (k * x0 - force), s * (k * v0 - c * k * x0 + c * force),
            0.0, s * k * force,
            -s * v0, s * c * v0,
        ]
    ).reshape(7, 2)
    # The scan walks the grid in Python: a chunk has ~20 points, for which numpy's per-call overhead (searchsorted,
    # append, flatnonzero, masks: ~10 µs a slip phase) exceeds the work. The (s·u, s·u') columns come out as two
    # flat lists (one tolist of the transposed product: fewer Python objects than a list of rows).
    m = 0
    while True:
        t, B = _scan_grid(co, m)
        values, slopes = (B @ weights).T.tolist()  # s·u and s·u' at the grid points
        last_chunk = t[-1] >= t_max
        if last_chunk:
            nv = bisect.bisect_left(t, t_max)
            t = [*t[:nv], t_max]
            end_value, end_slope = su_and_derivative(t_max)
            values = [*values[:nv], end_value]
            slopes = [*slopes[:nv], end_slope]
        first_chunk = m == 0
        if first_chunk and from_zero:
            values[0] = 0.0
        # Local minima of s·u strictly inside intervals before the first sign change (a possible double zero),
        # then the first sign change, in the order of t.
        lo_index = 1 if (first_chunk and from_zero) else 0
        n = len(t)
        for j in range(1, n):
            u_j = values[j]
            if u_j <= 0.0:
                a_t, b_t = t[j - 1], t[j]
                fa = values[j - 1]
                if j == 1 and first_chunk and from_zero:
                    a_t = _positive_start(su, sdu, b_t)
                    if a_t is None:
                        return tau_s  # degenerate (grazing) slip: no positive relative velocity at all
                    fa = su(a_t)
                return tau_s + _bracketed_root(su_and_derivative, a_t, b_t, fa, u_j, noise)
            i = j - 1
            if i >= lo_index and slopes[i] < 0.0 < slopes[j]:
                a_t, b_t = t[i], t[j]
                t_min = brentq(sdu, a_t, b_t, xtol=_BRENT_XTOL)
                if su(t_min) <= 0.0:
                    return tau_s + _bracketed_root(su_and_derivative, a_t, t_min, values[i], su(t_min), noise)
        if last_chunk:
            return None
        m += 1


def _bracketed_root(fun, a: float, b: float, fa: float, fb: float, noise: float = 0.0) -> float:
    """Root of a smooth function in [a, b] with fa > 0 ≥ fb: Newton steps (``fun`` returns value and derivative),
    falling back to bisection whenever a step leaves the bracket; converged to a few ulps of t, or, with ``noise``
    > 0, once |f| ≤ noise.

    Near its root f is rounding noise and the last iterations only bisect the noise band (~6 of ~11 evaluations),
    moving t by ~1e-14. Stopping there by default would flip the computed stability of marginal orbits (the
    undamped r = 2 sliding orbit, whose position multiplier is 1 to rounding), so only callers that need event
    times to ~1e-13, not ulps, pass ``noise`` (:func:`_transient_period`)."""
    if fb == 0.0:
        return b
    if fa <= 0.0:
        return a
    t = b - fb * (b - a) / (fb - fa)  # regula falsi start
    if not a < t < b:
        t = 0.5 * (a + b)
    t_old = df_old = math.nan
    for _ in range(100):
        f, df = fun(t)
        if f == 0.0 or abs(f) <= noise:
            return t
        if f > 0.0:
            a = t
        else:
            b = t
        step = f / df if df != 0.0 else math.inf
        t_new = t - step
        if not a < t_new < b:
            t_new = 0.5 * (a + b)
        elif noise > 0.0 and abs((df - df_old) * step * step) <= 0.1 * noise * abs(t - t_old):
            # Quadratic regime: |f(t_new)| ≈ |f''| step² / 2 (f'' from the last two derivatives) is below the noise
            # level, where the next evaluation would stop at t_new: skip that evaluation.
            return t_new
        if abs(t_new - t) <= 4e-16 * abs(t) + 1e-300 or b - a <= 4e-16 * abs(b):
            return t_new
        t_old, df_old = t, df
        t = t_new
    return t


def _positive_start(su, sdu, b: float) -> float | None:
    """A point in (0, b) where s·u > 0, for a slip phase starting at u = 0 that returns to zero before b."""
    if sdu(b) < 0.0 and sdu(b * 1e-9) > 0.0:
        t_peak = brentq(sdu, b * 1e-9, b, xtol=_BRENT_XTOL)
        if su(t_peak) > 0.0:
            return t_peak
    t = b
    for _ in range(60):
        t *= 0.5
        if su(t) > 0.0:
            return t
    return None


def _arrest_outcome(co: _Coefficients, arrest: str, tau: float, x: float) -> int:
    """Outcome at a zero of relative velocity while not stuck: 0 = stick, ±1 = slip in that direction (App. A)."""
    F = -math.sin(tau) + co.c * math.cos(tau) + co.k * x  # _required_friction, inlined
    magnitude = abs(F)
    if magnitude <= co.f_d:
        return 0
    if magnitude > co.f_s:
        return 1 if F > 0 else -1
    if arrest == "static":
        return 0
    return 1 if F > 0 else -1


def _propagate(
    co: _Coefficients,
    arrest: str,
    tau: float,
    x: float,
    v: float,
    stuck: bool,
    tau_end: float,
    max_segments: int,
    noise: float = 0.0,
    max_lockups: int = 0,
) -> list[Segment]:
    """Phases from state (x, v, stuck) at tau up to tau_end (``noise``: see :func:`_slip_end`), or, with
    ``max_lockups`` > 0, up to that many lock-ups (slip → stick), marked by a last stick segment of zero length."""
    segments: list[Segment] = []
    lockups = 0
    direction = 0
    from_zero = False
    if stuck:
        v = math.cos(tau)
    else:
        u = math.cos(tau) - v
        if abs(u) <= _ZERO_VELOCITY:
            v = math.cos(tau)
            direction = _arrest_outcome(co, arrest, tau, x)
            stuck = direction == 0
            from_zero = True
        else:
            direction = 1 if u > 0 else -1
    zero_length = 0
    skip = False
    while tau < tau_end:
        if len(segments) >= max_segments:
            raise RuntimeError(
                f"more than {max_segments} stick/slip phases before tau = {tau_end:g} (accumulating events)"
            )
        if stuck:
            tau_b, s = _stick_end(co, tau, x, tau_end, skip)
            skip = False
            x_b = x + math.sin(tau_b) - math.sin(tau)
            if tau_b > tau:
                start_tau, start_x = tau, x
                if segments and segments[-1].kind == "stick" and segments[-1].tau_end == tau:
                    merged = segments.pop()  # continuation of a stick through a grazing touch
                    start_tau, start_x = merged.tau_start, merged.x_start
                segments.append(
                    _segment("stick", 0, start_tau, tau_b, start_x, math.cos(start_tau), x_b, math.cos(tau_b))
                )
            if s == 0:
                return segments
            tau, x, v = tau_b, x_b, math.cos(tau_b)
            stuck, direction, from_zero = False, s, True
            continue
        tau_e = _slip_end(co, tau, x, v, direction, from_zero, tau_end, noise)
        if tau_e is None:
            x_e, v_e = _slip_state(co, tau_end - tau, x, v, direction * co.f_d)
            _append_slip(co, segments, _segment("slip", direction, tau, tau_end, x, v, x_e, v_e))
            return segments
        if from_zero and tau_e - tau < _TINY:
            # Degenerate (grazing) slip that ends as soon as it starts: the block stays stuck through the touch.
            zero_length += 1
            if zero_length > 3:
                raise RuntimeError(f"degenerate grazing contact at tau = {tau:.15g}: zero-length slip phases")
            stuck, skip = True, True
            continue
        zero_length = 0
        x_e, _ = _slip_state(co, tau_e - tau, x, v, direction * co.f_d)
        v_e = math.cos(tau_e)
        _append_slip(co, segments, _segment("slip", direction, tau, tau_e, x, v, x_e, v_e))
        tau, x, v = tau_e, x_e, v_e
        outcome = _arrest_outcome(co, arrest, tau, x)
        if outcome == 0:
            stuck = True
            lockups += 1
            if lockups == max_lockups:
                segments.append(_segment("stick", 0, tau, tau, x, v, x, v))
                return segments
        else:
            # outcome == direction only when u touches zero without crossing (F_req = s f_d up to rounding): the
            # slip goes on in the same direction and the two pieces are merged into one phase.
            direction, from_zero = outcome, True
    return segments


def _append_slip(co: _Coefficients, segments: list[Segment], seg: Segment) -> None:
    """Append a slip phase, merging it with a preceding slip phase of the same direction (a touch of u = 0)."""
    if segments:
        prev = segments[-1]
        if prev.kind == "slip" and prev.direction == seg.direction and prev.tau_end == seg.tau_start:
            segments.pop()
            x_e, v_e = _slip_state(
                co, seg.tau_end - prev.tau_start, prev.x_start, prev.v_start, seg.direction * co.f_d
            )
            if seg.tau_end != seg.tau_start and seg.v_end == math.cos(seg.tau_end):
                v_e = seg.v_end  # keep the exact zero of relative velocity at an event
            seg = _segment("slip", seg.direction, prev.tau_start, seg.tau_end, prev.x_start, prev.v_start, x_e, v_e)
    segments.append(seg)


# ----------------------------------------------------------------------------------------------------------------
# Public API
# ----------------------------------------------------------------------------------------------------------------


def _check_point(point: OperatingPoint) -> None:
    if not isinstance(point, OperatingPoint):
        raise ValueError(f"point must be an OperatingPoint, got {type(point).__name__}")


def _check_arrest(arrest: str) -> str:
    if arrest not in ARREST_RULES:
        raise ValueError(f"arrest must be one of 'static', 'dynamic', got {arrest!r}")
    return arrest


def _max_segments(periods: float, co: _Coefficients) -> int:
    per_period = 64 + 16 * math.ceil(co.r)
    return int(per_period * (math.ceil(periods) + 1))


def simulate(
    point: OperatingPoint,
    *,
    x0: float = 0.0,
    v0: float = 1.0,
    tau0: float = 0.0,
    stuck: bool = False,
    periods: float = 50.0,
    arrest: ArrestRule = "static",
) -> Trajectory:
    """Simulate the damper exactly from an arbitrary initial state over ``periods`` base periods.

    Parameters
    ----------
    point : OperatingPoint
        Non-dimensional operating point (f_s, γ, r, ζ), Eq. (A.1) and Sec. 4.
    x0, v0 : float
        Initial block displacement x2/X0 and velocity dx/dτ = ẋ2/(ω0 X0). ``v0`` is ignored (set to the base
        velocity cos tau0) when ``stuck`` is true.
    tau0 : float
        Initial non-dimensional time ω0 t (base displacement sin τ).
    stuck : bool
        Start stuck to the base. If the stick cannot hold (|F_req| > f_s) the block breaks away at once. A
        non-stuck start with zero relative velocity is resolved by the arrest rule.
    periods : float
        Simulated length in base periods (> 0).
    arrest : {"static", "dynamic"}
        Rule at a zero of relative velocity with f_d < |F_req| ≤ f_s (module docstring, Appendix A).

    Returns
    -------
    Trajectory

    Raises
    ------
    ValueError
        Bad arrest rule, non-positive or non-finite ``periods``, non-finite initial state.
    """
    _check_point(point)
    _check_arrest(arrest)
    x0 = require_finite("x0", x0)
    v0 = require_finite("v0", v0)
    tau0 = require_finite("tau0", tau0)
    periods = require_finite("periods", periods)
    if periods <= 0.0:
        raise ValueError(f"periods must be in (0, inf), got {periods!r}")
    if not isinstance(stuck, bool | np.bool_):
        raise ValueError(f"stuck must be a bool, got {stuck!r}")
    co = _Coefficients(point)
    tau_end = tau0 + TWO_PI * periods
    segments = _propagate(co, arrest, tau0, x0, v0, bool(stuck), tau_end, _max_segments(periods, co))
    return Trajectory(point, arrest, tuple(segments), tau0, tau_end)


def _transient_period(
    point: OperatingPoint, tau: float, x: float, v: float, stuck: bool, arrest: str = "static",
    max_lockups: int = 0,
) -> list[Segment]:
    """One base period of motion from (x, v, stuck) at tau, with slip ends refined to u ~ 1e-15 (1 + |x| + |v|)
    rather than to ulps of τ (event times to ~1e-13: half the root-finding work). For a transient whose events
    seed and check a periodic solution computed otherwise (:mod:`.model`), not for orbits or Floquet analysis.
    ``max_lockups`` > 0 ends it earlier, at that lock-up (:func:`_propagate`)."""
    co = _Coefficients(point)
    return _propagate(co, arrest, tau, x, v, stuck, tau + TWO_PI, _max_segments(1, co), 1e-15, max_lockups)


def one_period_map(
    point: OperatingPoint,
    x: float,
    v: float,
    tau0: float,
    *,
    arrest: ArrestRule = "static",
    periods: int = 1,
) -> tuple[float, float]:
    """State (x, v) after exactly ``periods`` × 2π starting from a slipping state (x, v) at tau0.

    This is the stroboscopic (Poincaré) map whose Jacobian is the monodromy matrix of Eq. (11)–(12).
    A start with zero relative velocity is resolved by the arrest rule (it may stick).
    """
    _check_point(point)
    _check_arrest(arrest)
    x = require_finite("x", x)
    v = require_finite("v", v)
    tau0 = require_finite("tau0", tau0)
    if not isinstance(periods, int | np.integer) or periods < 1:
        raise ValueError(f"periods must be an integer in [1, inf), got {periods!r}")
    co = _Coefficients(point)
    segments = _propagate(co, arrest, tau0, x, v, False, tau0 + TWO_PI * periods, _max_segments(periods, co))
    last = segments[-1]
    return last.x_end, last.v_end


#: Largest |x| or |x'| (in units of the base amplitude X0 and velocity ω0 X0) of an accepted periodic orbit. An
#: undamped damper driven at a resonance (ζ = 0, an odd harmonic of the friction square wave at r) has no bounded
#: steady state; Newton then lands on states of order 1e12 whose residual is small only relative to their size.
MAX_ORBIT_STATE = 1e6


class PeriodicOrbitNotFoundError(RuntimeError):
    """No periodic steady state (of up to the allowed number of base periods) was found: the motion may be
    quasi-periodic or chaotic, or the transient too slow. Not an input error."""


@dataclass(frozen=True, eq=False)
class PeriodicOrbit:
    """A periodic steady state of the damper, refined by Newton shooting, with its Floquet analysis.

    Attributes
    ----------
    point : OperatingPoint
    arrest : str
    segments : tuple of Segment
        The phases of one orbit period, from ``tau_section`` to ``tau_section + 2π·periods``. The section lies inside
        a slip phase (Sec. 2.2: the monodromy matrix is taken from a sliding instant), so the first and last
        segments are the two parts of that slip phase. For a stuck orbit: one stick segment over 2π.
    periods : int
        Orbit period in base periods (1 for the period-2π orbits of the paper; > 1 for sub-harmonic motion).
    e_d : float
        Energy dissipated per base period normalized by m ω0² X0² (average over the orbit), Eqs. (19), (20).
    lockups_per_period : int
        Number of stick phases entered from slip in one orbit period (= per 2π when ``periods`` == 1); 0 for the
        stuck and sliding regimes.
    regime : {"stuck", "stick-slip", "sliding"}
    monodromy : numpy.ndarray
        2×2 monodromy matrix Φ_T at the section (Eqs. 11, 12, 15) from the phase transition matrices and the
        saltation matrices (Eq. B.3).
    floquet_multipliers : numpy.ndarray
        Its eigenvalues (complex), largest modulus first.
    stable : bool
        True when all |multipliers| < 1, except for a neutral mode: for r = 0 (free mass, Eqs. 14, 17) the
        position is a rigid-body coordinate with multiplier exactly 1, and a stuck orbit can sit at any admissible
        position (multiplier 1). In those cases the largest multiplier may be ≤ 1 + 1e-9 and the others must be < 1.
    neutral_mode : bool
        Whether such a neutral (multiplier 1) position mode exists: r = 0, a stuck orbit, or a spring so soft
        (r ≲ 1e-4) that its multiplier 1 − O(r²) is within 1e-9 of 1 (then the position is only weakly determined
        and ``x_section`` is one of a near-continuum of states; e_d and v are not affected).
    tau_section, x_section, v_section : float
        Section instant and the periodic state there.
    residual : float
        max-norm of P(z) − z at the returned state (P the orbit-period map).
    """

    point: OperatingPoint
    arrest: str
    segments: tuple[Segment, ...]
    periods: int
    e_d: float
    lockups_per_period: int
    regime: Literal["stuck", "stick-slip", "sliding"]
    monodromy: np.ndarray
    floquet_multipliers: np.ndarray
    stable: bool
    neutral_mode: bool
    tau_section: float
    x_section: float
    v_section: float
    residual: float

    def trajectory(self) -> Trajectory:
        """The orbit as a :class:`Trajectory` over one orbit period."""
        return Trajectory(
            self.point, self.arrest, self.segments, self.tau_section, self.tau_section + TWO_PI * self.periods
        )

    def switching_instants(self) -> np.ndarray:
        """Event instants within the orbit period (ends of all segments but the last)."""
        return np.array([s.tau_end for s in self.segments[:-1]])


def _classify(segments: list[Segment] | tuple[Segment, ...]) -> tuple[str, int]:
    kinds = [s.kind for s in segments]
    if "slip" not in kinds:
        return "stuck", 0
    lockups = sum(1 for s in segments if s.kind == "stick")
    return ("sliding" if lockups == 0 else "stick-slip"), lockups


def _stability(multipliers: np.ndarray, neutral: bool) -> bool:
    moduli = np.sort(np.abs(multipliers))[::-1]
    if neutral:
        return bool(moduli[0] <= 1.0 + 1e-9 and np.all(moduli[1:] < 1.0))
    return bool(np.all(moduli < 1.0))


def _stuck_orbit(co: _Coefficients, point: OperatingPoint, arrest: str, tau: float, x: float) -> PeriodicOrbit:
    tau_end = tau + TWO_PI
    seg = Segment("stick", 0, tau, tau_end, x, math.cos(tau), x + math.sin(tau_end) - math.sin(tau), math.cos(tau_end))
    # A perturbed velocity re-sticks at once (saltation S1 of Eq. 13); the position is neutral.
    monodromy = np.array([[1.0, 0.0], [0.0, 0.0]])
    multipliers = np.array([1.0 + 0j, 0.0 + 0j])
    return PeriodicOrbit(
        point, arrest, (seg,), 1, 0.0, 0, "stuck", monodromy, multipliers, True, True, tau, x, math.cos(tau), 0.0
    )


def _orbit_energy(f_d: float, segments: list[Segment]) -> float:
    return sum(_segment_energy(f_d, s) for s in segments)


def _newton(
    co: _Coefficients,
    point: OperatingPoint,
    arrest: str,
    tau_s: float,
    x: float,
    v: float,
    periods: int,
    tol: float,
    max_iter: int = 12,
) -> tuple[float, float, list[Segment], np.ndarray, float] | None:
    """Newton shooting on the orbit-period map at the section tau_s; returns (x, v, segments, M, residual)."""
    from frictiondamper_ros.physics.floquet import monodromy_matrix

    tau_end = tau_s + TWO_PI * periods
    max_segments = _max_segments(periods, co)
    rigid = co.r == 0.0
    # A soft spring (small r) makes x nearly neutral (multiplier 1 − O(r²)): the x-row of M − I is tiny, so a full
    # Newton step from a state whose velocity is not yet periodic throws x far away. Converge v at fixed x first,
    # then take full steps with x changes capped at 1 + |x|.
    soft = co.r < _SOFT_SPRING
    best = None
    for _ in range(max_iter):
        segments = _propagate(co, arrest, tau_s, x, v, False, tau_end, max_segments)
        last = segments[-1]
        rx, rv = last.x_end - x, last.v_end - v
        residual = max(abs(rx), abs(rv))
        if best is not None and residual > 1e3 * best + 1.0:
            return None  # diverging
        best = residual if best is None else min(best, residual)
        M = monodromy_matrix(point, segments)
        if residual <= tol * max(1.0, abs(x), abs(v)):
            return x, v, segments, M, residual
        if not np.all(np.isfinite(M)):
            return None
        if rigid or (soft and abs(rv) > 1e-9 * max(1.0, abs(v))):
            # r = 0: x is a rigid-body coordinate (multiplier 1); solve the velocity equation only.
            denominator = M[1, 1] - 1.0
            if denominator == 0.0:
                return None
            dv = -rv / denominator
            dx = 0.0
        else:
            J = M - np.eye(2)
            try:
                dx, dv = np.linalg.solve(J, [-rx, -rv])
            except np.linalg.LinAlgError:
                (dx, dv), *_ = np.linalg.lstsq(J, np.array([-rx, -rv]), rcond=None)
            if soft:
                cap = 1.0 + abs(x)
                dx = max(-cap, min(cap, float(dx)))
        if not (math.isfinite(dx) and math.isfinite(dv)):
            return None
        x += float(dx)
        v += float(dv)
    return None


def _section(segments: list[Segment]) -> tuple[float, float, float] | None:
    """Midpoint of the longest slip phase among ``segments`` (the Poincaré section) and the state there."""
    slips = [s for s in segments if s.kind == "slip"]
    if not slips:
        return None
    seg = max(slips, key=lambda s: s.duration)
    return seg.tau_start + 0.5 * seg.duration, seg.x_start, seg.v_start


def _state_in(co: _Coefficients, seg: Segment, tau: float) -> tuple[float, float]:
    if seg.kind == "stick":
        return seg.x_start + math.sin(tau) - math.sin(seg.tau_start), math.cos(tau)
    return _slip_state(co, tau - seg.tau_start, seg.x_start, seg.v_start, seg.direction * co.f_d)


def _build_orbit(
    co: _Coefficients,
    point: OperatingPoint,
    arrest: str,
    tau_s: float,
    result: tuple[float, float, list[Segment], np.ndarray, float],
    periods: int,
) -> PeriodicOrbit:
    from frictiondamper_ros.physics.floquet import floquet_multipliers

    x, v, segments, M, residual = result
    regime, lockups = _classify(segments)
    multipliers = floquet_multipliers(M)
    # r = 0: exact rigid-body mode. A very soft spring (r < 0.1 and |λ| within 1e-9 of 1, i.e. r ≲ 1e-4) leaves a
    # mode that is neutral to working precision and is treated the same way.
    neutral = co.r == 0.0 or (co.r < _SOFT_SPRING and abs(abs(multipliers[0]) - 1.0) <= 1e-9)
    return PeriodicOrbit(
        point=point,
        arrest=arrest,
        segments=tuple(segments),
        periods=periods,
        e_d=_orbit_energy(co.f_d, segments) / periods,
        lockups_per_period=lockups,
        regime=regime,  # type: ignore[arg-type]
        monodromy=M,
        floquet_multipliers=multipliers,
        stable=_stability(multipliers, neutral),
        neutral_mode=neutral,
        tau_section=tau_s,
        x_section=x,
        v_section=v,
        residual=residual,
    )


def periodic_orbit(
    point: OperatingPoint,
    *,
    arrest: ArrestRule = "static",
    x0: float | None = None,
    v0: float | None = None,
    stuck: bool | None = None,
    tau0: float = 0.0,
    tol: float = 1e-12,
    max_period: int = 8,
    max_transient_periods: int = 600,
    follow_transient: bool = False,
) -> PeriodicOrbit:
    """Periodic steady state reached from an initial state, refined by Newton shooting, with Floquet analysis.

    A transient simulation from the initial state runs until the stroboscopic states repeat (to detect the orbit
    period, up to ``max_period`` base periods), then Newton iterations on the orbit-period map at a section inside a
    slip phase, with the 2×2 Jacobian from the monodromy matrix (saltation matrices, Appendix B), converge the state
    to ``tol``. A warm start (``x0`` and ``v0`` given, slipping, ``stuck`` not true) first tries Newton directly at
    the section ``tau0`` with period 1 — pass the ``tau_section``, ``x_section``, ``v_section`` of a nearby orbit.
    Only stable orbits are returned.

    Coexisting steady states are selected by the initial state, as the physics does:

    - under ``arrest="dynamic"`` the stick-slip and continuous-sliding orbits of Appendix A for
      f_s1 ≤ f_s < 0.5370/γ (r = 0);
    - for r > 0 a whole family of stuck orbits exists when f_s ≥ R = sqrt((1 − r²)² + (2ζr)²)
      (:func:`stuck_force_amplitude`; R < 1 near r = 1 with little damping), next to any stick-slip orbit. The
      default start (stuck at x = 0) stays stuck there.
    - with γ = 1 and such a family, a slipping start may creep toward its edge, one ever smaller slip per period
      in the same direction (algebraic, not exponential, convergence); the limit, the stuck orbit on the edge
      (|C| = f_s − R), is returned.

    Parameters
    ----------
    point : OperatingPoint
    arrest : {"static", "dynamic"}
        Arrest rule (module docstring). In the uncertain band of Appendix A the two rules give different orbits;
        under "dynamic" two orbits can coexist and the initial state selects one.
    x0, v0, stuck, tau0 : optional
        Initial state; by default the block starts stuck to the base at x0 = 0, tau0 = 0.
    tol : float
        Convergence tolerance on the periodic state (max-norm, relative to max(1, |state|)).
    max_period : int
        Largest orbit period (in base periods) searched for.
    max_transient_periods : int
        Longest transient simulated before giving up.
    follow_transient : bool
        Skip the warm-start Newton short-cut: return the orbit the motion from the initial state settles to (where
        several orbits coexist, Newton from a guess may converge to another one than the transient reaches).

    Returns
    -------
    PeriodicOrbit

    Raises
    ------
    ValueError
        Bad arguments.
    PeriodicOrbitNotFoundError
        No stable periodic orbit of period ≤ max_period was found within the transient budget: the motion is
        quasi-periodic, chaotic, or neutral (e.g. undamped r = 2, 4 where the free oscillation period divides 2π).
    """
    _check_point(point)
    _check_arrest(arrest)
    tau0 = require_finite("tau0", tau0)
    tol = require_finite("tol", tol)
    if not 0.0 < tol < 1e-3:
        raise ValueError(f"tol must be in (0, 0.001), got {tol!r}")
    if not isinstance(max_period, int | np.integer) or max_period < 1:
        raise ValueError(f"max_period must be an integer in [1, inf), got {max_period!r}")
    if not isinstance(max_transient_periods, int | np.integer) or max_transient_periods < 1:
        raise ValueError(f"max_transient_periods must be an integer in [1, inf), got {max_transient_periods!r}")
    if stuck is not None and not isinstance(stuck, bool | np.bool_):
        raise ValueError(f"stuck must be a bool or None, got {stuck!r}")
    co = _Coefficients(point)
    warm = x0 is not None and v0 is not None and not stuck and not follow_transient
    x = 0.0 if x0 is None else require_finite("x0", x0)
    if stuck is None:
        stuck = v0 is None
    v = math.cos(tau0) if (v0 is None or stuck) else require_finite("v0", v0)

    if warm and abs(math.cos(tau0) - v) > _ZERO_VELOCITY:
        result = _newton(co, point, arrest, tau0, x, v, 1, tol, max_iter=8)
        if result is not None:
            orbit = _accept(co, point, arrest, tau0, result, 1)
            if orbit is not None:
                return orbit

    # Transient, one base period at a time, keeping the stroboscopic states.
    tau = tau0
    history: list[tuple[float, float]] = [(x, v)]
    period_segments: list[list[Segment]] = []
    threshold = 0.05
    max_segments = _max_segments(1, co)
    creep_excess = math.inf
    for k in range(1, max_transient_periods + 1):
        segments = _propagate(co, arrest, tau, x, v, bool(stuck), tau + TWO_PI, max_segments)
        period_segments.append(segments)
        last = segments[-1]
        tau, x, v = last.tau_end, last.x_end, last.v_end
        stuck = last.kind == "stick"
        history.append((x, v))
        if len(segments) == 1 and segments[0].kind == "stick":
            return _stuck_orbit(co, point, arrest, segments[0].tau_start, segments[0].x_start)
        creep = _creep_direction(co, segments)
        if creep and stuck:
            excess = _stuck_excess(co, tau, x)
            if excess < 0.05 * co.f_s and excess < creep_excess:
                if creep_excess < math.inf:
                    return _edge_stuck_orbit(co, point, arrest, tau, creep)
                creep_excess = excess
                continue
        creep_excess = math.inf
        if k < 2:
            continue
        scale = 1.0 + abs(x) + abs(v)
        for p in range(1, min(max_period, k - 1) + 1):
            xp, vp = history[-1 - p]
            if max(abs(x - xp), abs(v - vp)) < threshold * scale:
                orbit = _shoot(co, point, arrest, period_segments[-p:], p, tol)
                if orbit is not None:
                    return orbit
                threshold *= 0.1
                break
    raise PeriodicOrbitNotFoundError(
        f"no stable periodic orbit of period <= {max_period} base periods found after {max_transient_periods} "
        f"periods at {point} (arrest={arrest!r}): the steady state may be quasi-periodic or chaotic"
    )


def stuck_force_amplitude(point: OperatingPoint) -> float:
    """Amplitude R = sqrt((1 − r²)² + (2ζr)²) of the friction force a stuck block needs (errata box, Eq. 2).

    On a stuck orbit F_req(τ) = R sin(τ + φ) + C with a constant spring offset C = r² (x − sin τ), so stuck orbits
    exist iff R ≤ f_s, for every offset |C| ≤ f_s − R (a continuum when r > 0). For r = 0, R = 1: stuck iff f_s ≥ 1.
    Near r = 1 with little damping R is small, so stuck orbits coexist with the stick-slip motion of the paper for
    f_s ≥ R and the initial state selects one of them.
    """
    _check_point(point)
    return math.hypot(1.0 - point.r**2, 2.0 * point.zeta * point.r)


def _stuck_excess(co: _Coefficients, tau: float, x: float) -> float:
    """max_τ |F_req| − f_s on the stuck orbit through (tau, x): R + |C| − f_s (≤ 0: the stick holds forever)."""
    return math.hypot(co.k - 1.0, co.c) + abs(co.k * (x - math.sin(tau))) - co.f_s


def _creep_direction(co: _Coefficients, segments: list[Segment] | tuple[Segment, ...]) -> int:
    """±1 when a stretch with lock-ups has all its slips in one direction (γ = 1 creep toward the edge of the stuck
    family: each slip moves the spring offset C the same way, so it never repeats), else 0."""
    if co.f_d != co.f_s or co.r == 0.0:
        return 0
    directions = {s.direction for s in segments if s.kind == "slip"}
    if len(directions) != 1 or not any(s.kind == "stick" for s in segments):
        return 0
    return directions.pop()


def _edge_stuck_orbit(
    co: _Coefficients, point: OperatingPoint, arrest: str, tau: float, direction: int
) -> PeriodicOrbit:
    """Limit of a γ = 1 creep: the stuck orbit on the edge of the stuck family, C = s (f_s − R), where F_req touches
    s f_s once per period. The slips shrink to zero (algebraically, not exponentially) and so does e_d."""
    R = math.hypot(co.k - 1.0, co.c)
    offset = direction * (co.f_s - R) / co.k
    return _stuck_orbit(co, point, arrest, tau, math.sin(tau) + offset)


def _shoot(
    co: _Coefficients,
    point: OperatingPoint,
    arrest: str,
    last_periods: list[list[Segment]],
    p: int,
    tol: float,
) -> PeriodicOrbit | None:
    flat = [s for segs in last_periods for s in segs]
    section = _section(flat)
    if section is None:
        return None
    tau_s = section[0]
    seg = next(s for s in flat if s.kind == "slip" and s.tau_start <= tau_s <= s.tau_end)
    x, v = _state_in(co, seg, tau_s)
    result = _newton(co, point, arrest, tau_s, x, v, p, tol)
    if result is None:
        return None
    # Reduce to the minimal period.
    for q in range(1, p):
        if p % q == 0:
            segments = _propagate(co, arrest, tau_s, result[0], result[1], False, tau_s + TWO_PI * q, 10**6)
            last = segments[-1]
            if max(abs(last.x_end - result[0]), abs(last.v_end - result[1])) <= 1e3 * tol * (1.0 + abs(result[0])):
                refined = _newton(co, point, arrest, tau_s, result[0], result[1], q, tol)
                if refined is not None:
                    result, p = refined, q
                    break
    return _accept(co, point, arrest, tau_s, result, p)


def _accept(
    co: _Coefficients,
    point: OperatingPoint,
    arrest: str,
    tau_s: float,
    result: tuple[float, float, list[Segment], np.ndarray, float],
    p: int,
) -> PeriodicOrbit | None:
    """The orbit of a converged Newton result if it is a genuine stable orbit (a creep limit becomes stuck).

    The section must lie inside a slip phase (Sec. 2.2): a state with zero relative velocity may have stuck at
    once, and the map is not differentiable there."""
    segments = result[2]
    if segments[0].kind != "slip" or segments[-1].kind != "slip":
        return None
    if max(abs(result[0]), abs(result[1])) > MAX_ORBIT_STATE:
        return None  # Newton "converged" far out on an undamped resonance: no bounded orbit there
    creep = _creep_direction(co, result[2])
    if creep and _stuck_force_below(co):
        return _edge_stuck_orbit(co, point, arrest, tau_s, creep)
    orbit = _build_orbit(co, point, arrest, tau_s, result, p)
    return orbit if orbit.stable else None


def _stuck_force_below(co: _Coefficients) -> bool:
    return math.hypot(co.k - 1.0, co.c) < co.f_s
