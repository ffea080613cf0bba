"""The paper's figures (Figs. 4, 5, 7, 8, 9, 10) as :class:`~.figure_data.FigureData`, computed by the physics core.

Every plotted number comes from :mod:`frictiondamper_ros.physics` — the closed forms, the numerical optimum search and
the exact event-driven simulator; nothing is retyped here. A :class:`FigureData` is what :mod:`.drawing` renders and
what :func:`write_figure_csv` writes (one row per plotted point, reference lines and marked points included), so the CSV
and the PNG cannot disagree.

Symbols (López, Busturia & Nijmeijer 2004): f_r = F_r / (m ω0² X0) normalized friction (Eq. 2), f_s = μs N /
(m ω0² X0) and γ = μd / μs (Eq. A.1), r = ωn / ω0 frequency ratio, ζ damping ratio, e_d = E_d / (m ω0² X0²) the
energy dissipated per cycle (Eq. 20).

References
----------
I. López, J. M. Busturia, H. Nijmeijer, "Energy dissipation of a friction damper", J. Sound Vib. 278 (2004) 539–561,
Figs. 4, 5, 7, 8, 9, 10.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from frictiondamper_ros.charts.figure_data import (
    E_D_LABEL,
    F_R_LABEL,
    F_S_LABEL,
    R_LABEL,
    Curve,
    FigureData,
    Marker,
    Panel,
    check_points,
)
from frictiondamper_ros.physics import OperatingPoint, closed_forms
from frictiondamper_ros.physics.closed_forms import moving_base
from frictiondamper_ros.physics.optimum import optimal_friction
from frictiondamper_ros.physics.simulation import PeriodicOrbitNotFoundError, periodic_orbit, simulate_motion
from frictiondamper_ros.physics.steady_state import solve_steady_state

# ------------------------------------------------------------------------------------------------------------------
# Helpers


def _clustered(start: float, end: float, points: int) -> np.ndarray:
    """``points`` abscissae on [start, end]: half uniform, half clustered (cubically) towards ``end``.

    Used where a curve changes fast just before it stops (Floquet multipliers near the onset of stick-slip).
    """
    uniform = np.linspace(start, end, max(points // 2, 2))
    u = np.linspace(0.0, 1.0, points - points // 2)
    cluster = end - (end - start) * (1.0 - u) ** 3
    return np.unique(np.concatenate([uniform, cluster]))


def _stop_ratio(threshold: Callable[[float], float], level: float, r_max: float) -> float:
    """Smallest r in [0, r_max] with threshold(r) = level (threshold decreasing through it), else r_max."""

    grid = np.linspace(0.0, r_max, 200)
    values = np.array([threshold(r) - level for r in grid])
    below = np.nonzero(values <= 0.0)[0]
    if below.size == 0:
        return r_max
    k = int(below[0])
    if k == 0:
        return 0.0
    return float(brentq(lambda r: threshold(r) - level, grid[k - 1], grid[k], xtol=1e-14, rtol=1e-15))


# ------------------------------------------------------------------------------------------------------------------
# Fig. 4: transient convergence of the half and full cycle


def figure4(
    friction: float = 0.2, initial_instants: Sequence[float] = (0.3, 1.2), half_cycles: int = 16
) -> FigureData:
    """Fig. 4: ω0Δt/π of each half cycle and ω0Δt/2π of each full cycle from two initial instants t1.

    The mass on a moving base (r = 0) starts at ω0 t1 with the base's velocity (zero relative velocity, Sec. 2.1) and is
    simulated exactly (:func:`~frictiondamper_ros.physics.simulation.simulate_motion`); t_j are the instants
    where the friction force changes sign (velocity extrema of the block), t_0 = t1. Half cycle j: t_j − t_{j−1}; full
    cycle: t_j − t_{j−2}. Both tend to 1 (period π and 2π, Eq. 7).
    """

    half_cycles = check_points(half_cycles, minimum=3)
    point = OperatingPoint(friction)
    curves = []
    notes = []
    for index, tau1 in enumerate(initial_instants):
        trajectory = simulate_motion(
            point, x0=0.0, v0=math.cos(tau1), tau0=tau1, stuck=False, periods=half_cycles / 2.0 + 1.0
        )
        reversals = np.concatenate([[tau1], trajectory.friction_sign_changes()])[: half_cycles + 1]
        if reversals.size < half_cycles + 1:
            notes.append(f"ω0 t1 = {tau1:g}: only {reversals.size - 1} friction reversals (the block stuck)")
        j = np.arange(1, reversals.size)
        half = np.diff(reversals) / math.pi
        full = (reversals[2:] - reversals[:-2]) / (2.0 * math.pi)
        label = f"ω0 t1 = {tau1:.2f} rad"
        curves.append(Curve(f"full cycle, {label}", j[1:], full, panel=0, color=index, marker="o"))
        curves.append(Curve(f"half cycle, {label}", j, half, panel=1, color=index, marker="s"))
    x_label = "friction reversal j (half cycles after t1)"
    panels = (
        Panel("full cycle (upper)", x_label, "ω0 (t_j − t_{j−2}) / 2π"),
        Panel("half cycle (lower)", x_label, "ω0 (t_j − t_{j−1}) / π"),
    )
    markers = tuple(Marker("periodic limit 1 (Eq. 7)", "hline", y=1.0, panel=k) for k in (0, 1))
    return FigureData(
        key="fig4",
        title=f"Fig. 4 — convergence to the periodic solution, mass on a moving base, f_r = {friction:g}",
        panels=panels,
        curves=tuple(curves),
        markers=markers,
        x_name="j",
        y_name="omega0_dt_normalized",
        size=(8.0, 6.0),
        layout=(2, 1),
        notes=tuple(notes),
    )


# ------------------------------------------------------------------------------------------------------------------
# Fig. 5: e_d versus f_r for the mass on a moving base


def evaluate_frictions(frictions: np.ndarray, gamma: float = 1.0, r: float = 0.0, zeta: float = 0.0) -> list:
    """:func:`~frictiondamper_ros.physics.solve_steady_state` at each f_s of ``frictions`` (γ, r, ζ fixed)."""

    return [solve_steady_state(OperatingPoint(float(f), gamma, r, zeta)) for f in frictions]


def figure5(points: int = 401, simulator_points: int = 12) -> FigureData:
    """Fig. 5: e_d versus f_r on (0, 1) for r = 0, γ = 1, with the sliding boundary and the optimum.

    The curve is :func:`~frictiondamper_ros.physics.solve_steady_state` (continuous sliding, Eq. 22, below f_r,th of
    Eq. 8 ≈ 0.5370; stick-slip, Eqs. 2, 4, 20, above it; stuck at f_r = 1), split by the regime it reports. Marked:
    the boundary (``Evaluation.friction_threshold``) and the optimum of
    :func:`~frictiondamper_ros.physics.optimal_friction` (Eqs. 23, 24: √2/π ≈ 0.4502, 4/π), and the periodic orbits of
    the exact simulator (Newton shooting on the one-period map) at a few frictions, which must lie on the curve.
    """

    points = check_points(points)
    frictions = np.linspace(0.0, 1.0, points)[1:]
    results = evaluate_frictions(frictions)
    threshold = results[0].friction_threshold
    # Both branches end on the boundary itself so that the drawn curve is continuous.
    boundary = evaluate_frictions(np.array([threshold]))[0]
    curves = []
    for index, (label, regimes) in enumerate((("continuous sliding, Eq. (22)", ("sliding",)),
                                              ("stick-slip, Eqs. (2), (4), (20)", ("stick-slip", "stuck")))):
        chosen = [(f, e) for f, e in zip(frictions, results, strict=True) if e.regime in regimes]
        chosen = sorted([*chosen, (threshold, boundary)], key=lambda item: item[0])
        tags = tuple("boundary" if f == threshold else e.regime for f, e in chosen)
        curves.append(Curve(label, np.array([f for f, _ in chosen]), np.array([e.e_d for _, e in chosen]),
                            color=index, extra=tags))
    sim_f = np.linspace(0.05, 0.95, check_points(simulator_points, minimum=2))
    orbits = [periodic_orbit(OperatingPoint(float(f))) for f in sim_f]
    curves.append(Curve("exact simulator (periodic orbit)", sim_f, np.array([o.e_d for o in orbits]), color=-1,
                        line="", marker="o", extra=tuple(o.regime for o in orbits)))
    best = optimal_friction(1.0, 0.0, 0.0)
    markers = (
        Marker(f"stick-slip / sliding boundary f_r,th = {threshold:.4f} (Eq. 8)", "vline", x=threshold, color=3),
        Marker(f"optimum f_r = {best.friction_opt:.4f}, e_d = {best.e_d_max:.4f} = 4/π (Eqs. 23, 24)", "point",
               x=best.friction_opt, y=best.e_d_max, color=3, symbol="*"),
    )
    return FigureData(
        key="fig5",
        title="Fig. 5 — energy dissipated per cycle, mass on a moving base (r = ωn/ω0 = 0, γ = 1)",
        panels=(Panel("r = 0, ζ = 0, γ = 1", F_R_LABEL, E_D_LABEL, x_limits=(0.0, 1.0), y_limits=(0.0, 1.4),
                      legend_location="lower center"),),
        curves=tuple(curves),
        markers=markers,
        x_name="f_r",
        y_name="e_d",
        extra_name="regime",
    )


# ------------------------------------------------------------------------------------------------------------------
# Fig. 7: threshold-to-optimum friction ratio


FIGURE7_DAMPING = (0.0, 0.1, 0.3, 0.5, 0.6, 0.7, 0.9)
#: Largest frequency ratio of Figs. 7, 8 and 10: the closed forms hold for ωn/ω0 < 1 (Sec. 2.1).
R_MAX = 0.99


def figure7(points: int = 100, damping_ratios: Sequence[float] = FIGURE7_DAMPING) -> FigureData:
    """Fig. 7: f_r,th (Eq. 38) / f_r,opt (Eq. 35 into Eq. 32) versus r for several ζ.

    Below the identity line (ratio 1) the sliding optimum of Eq. (35) lies in stick-slip and is not a real
    steady state: there the optimum must be found numerically (Fig. 8).
    """

    points = check_points(points)
    r = np.linspace(0.0, R_MAX, points)
    curves = []
    for index, zeta in enumerate(damping_ratios):
        optima = [closed_forms.sliding_optimum(float(ri), float(zeta)) for ri in r]
        thresholds = [closed_forms.friction_threshold(float(ri), float(zeta)) for ri in r]
        ratio = np.array([th / o.f_d for th, o in zip(thresholds, optima, strict=True)])
        extra = tuple("sliding" if o.in_sliding else "stick-slip" for o in optima)
        curves.append(Curve(f"ζ = {zeta:g}", r, ratio, color=index, extra=extra))
    markers = (Marker("identity: threshold = optimum", "hline", y=1.0, color=-1),)
    return FigureData(
        key="fig7",
        title="Fig. 7 — threshold friction over the friction of maximum dissipation (Eqs. 38 / 35)",
        panels=(Panel("γ = 1", R_LABEL, "friction ratio f_r,th / f_r,opt", x_limits=(0.0, 1.0),
                      legend_location="upper left"),),
        curves=tuple(curves),
        markers=markers,
        x_name="r",
        y_name="f_th_over_f_opt",
        extra_name="optimum_regime",
    )


# ------------------------------------------------------------------------------------------------------------------
# Fig. 8: maximum dissipation versus frequency ratio


FIGURE8_DAMPING = (0.0, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9)


def _stick_slip_maximum(r: float, zeta: float) -> tuple[float, float]:
    """(f_s, e_d) of the largest stick-slip dissipation for γ = 1, by a bounded Brent search on
    :func:`~frictiondamper_ros.physics.solve_steady_state` over [f_r,th (Eq. 38), min(full stick, 1)).

    Only used where :func:`~frictiondamper_ros.physics.optimal_friction` raises (reported in the figure's notes), so
    that Fig. 8 has no gaps; every e_d it sees is the physics core's.
    """


    low = closed_forms.friction_threshold(r, zeta)
    high = min(closed_forms.full_stick_threshold(r, zeta), 1.0)
    width = high - low

    def energy(f: float) -> float:
        return solve_steady_state(OperatingPoint(f, 1.0, r, zeta), stick_slip_threshold=False).e_d

    result = minimize_scalar(lambda f: -energy(f), bounds=(low + 1e-9 * width, high - 1e-6 * width),
                             method="bounded", options={"xatol": 1e-10})
    return float(result.x), float(-result.fun)


def _maximum_over_friction(r: np.ndarray, zeta: float) -> tuple[np.ndarray, list[str], list[str]]:
    """e_d,max over the friction at each r (γ = 1), the regime and method of each, and the r where optimal_friction()
    raised."""
    e_max = np.full(r.size, np.nan)
    methods = []
    failed = []
    for k, ri in enumerate(r):
        try:
            best = optimal_friction(1.0, float(ri), float(zeta))
        except (ArithmeticError, RuntimeError) as error:  # ClosedFormError, PeriodicOrbitNotFoundError
            failed.append(f"{ri:.3g} ({type(error).__name__})")
            _, e_max[k] = _stick_slip_maximum(float(ri), float(zeta))
            methods.append("stick-slip, numerical (charts: bounded search on solve_steady_state(), "
                           "optimal_friction() raised)")
            continue
        e_max[k] = best.e_d_max
        methods.append(f"{best.regime}, {best.method}")
    return e_max, methods, failed


def _figure8_curves(label: str, color: int, r: np.ndarray, e_max: np.ndarray,
                    methods: list[str]) -> tuple[list[Curve], list[Marker]]:
    """The closed-form (solid) part of one ζ curve and, where the optimum is numerical, its dashed part and start."""
    numerical = np.array([m.split(", ", 1)[-1].startswith("numerical") for m in methods])
    closed = np.where(~numerical, e_max, np.nan)
    curves = [Curve(label, r, closed, color=color, extra=tuple(methods))]
    if not numerical.any():
        return curves, []
    first = int(np.argmax(numerical))
    # The numerical part joins the closed-form part at the last closed-form point before it.
    lo = max(first - 1, 0)
    part = np.where(numerical | (np.arange(r.size) == lo), e_max, np.nan)
    curves.append(Curve(f"{label}, optimum in stick-slip (numerical)", r[lo:], part[lo:], color=color, line="--",
                        extra=tuple(methods[lo:]), legend=False))
    start = Marker("start of the numerical optimum (stick-slip)", "point", x=float(r[first]), y=float(e_max[first]),
                   color=-1, symbol="s")
    return curves, [start]


def figure8(points: int = 100, damping_ratios: Sequence[float] = FIGURE8_DAMPING) -> FigureData:
    """Fig. 8: maximum e_d over the friction versus r for several ζ (γ = 1), from
    :func:`~frictiondamper_ros.physics.optimal_friction`.

    Where the sliding optimum (Eq. 35 into 34) is a real steady state the maximum is in closed form (solid line);
    where it is not (below the identity line of Fig. 7: ζ ≳ 0.6 near r = 1) the optimum lies in stick-slip and is
    found numerically (dashed line), the square marking the first numerically computed point of each curve, as in
    the paper.
    """

    points = check_points(points)
    r = np.linspace(0.0, R_MAX, points)
    curves: list[Curve] = []
    markers: list[Marker] = []
    notes: list[str] = []
    for index, zeta in enumerate(damping_ratios):
        e_max, methods, failed = _maximum_over_friction(r, zeta)
        if failed:
            notes.append(f"ζ = {zeta:g}: optimal_friction() raised at r = {', '.join(failed)}; a bounded search on "
                         "solve_steady_state() stands in there")
        zeta_curves, zeta_markers = _figure8_curves(f"ζ = {zeta:g}", index, r, e_max, methods)
        curves += zeta_curves
        markers += zeta_markers
    reference = optimal_friction(1.0, 0.0, 0.0)
    markers.append(Marker(f"4/π = {reference.e_d_max:.4f} (Eq. 24, r = 0)", "hline", y=reference.e_d_max,
                          color=-1))
    return FigureData(
        key="fig8",
        title="Fig. 8 — maximum energy dissipated per cycle versus frequency ratio (γ = 1)",
        panels=(Panel("optimum friction at each r (solid: closed form, Eq. 35; dashed: numerical, stick-slip)",
                      R_LABEL, "maximum e_d over the friction, e_d,max", x_limits=(0.0, 1.0),
                      legend_location="outside"),),
        curves=tuple(curves),
        markers=tuple(markers),
        x_name="r",
        y_name="e_d_max",
        extra_name="regime_method",
        size=(10.0, 5.5),
        notes=tuple(notes),
    )


# ------------------------------------------------------------------------------------------------------------------
# Fig. 9: static and dynamic friction, both branches in the uncertain band


FIGURE9_GAMMAS = (0.7, 0.5)


def _band_top(first) -> float:
    """End of the uncertain band: the end of the sliding branch (f_r,th / γ) or full stick, whichever comes first."""
    return min(first.sliding_branch_threshold, first.full_stick_threshold)


def _figure9_frictions(first, points: int) -> np.ndarray:
    """The f_s of one panel: up to f_s2, across the uncertain band (both sides of f_s1), clustered towards stick."""
    f_s2, f_s1 = first.friction_threshold, first.stick_slip_threshold
    band_top = _band_top(first)
    n = max(points // 3, 5)
    if f_s1 is None or f_s1 >= band_top:
        in_band = np.linspace(f_s2, band_top, n)
    else:  # both sides of the paper's f_s1 sampled (the part past it is narrow: 0.7557 to 0.7672 at γ = 0.7)
        in_band = np.concatenate([np.linspace(f_s2, f_s1, n), np.linspace(f_s1, band_top, max(n // 2, 7))])
    return np.unique(np.concatenate([
        np.linspace(0.0, f_s2, n)[1:], in_band, _clustered(band_top, 1.0 - 1e-6, n),
    ]))


def _figure9_branches(frictions: np.ndarray, gamma: float, panel: int) -> list[Curve]:
    """evaluate() over ``frictions`` split by regime: sliding, both branches of the uncertain band, stick-slip."""
    results = evaluate_frictions(frictions, gamma)
    sliding = [(f, e) for f, e in zip(frictions, results, strict=True) if e.regime == "sliding"]
    band = [(f, e) for f, e in zip(frictions, results, strict=True) if e.regime == "uncertain"]
    stick = [(f, e) for f, e in zip(frictions, results, strict=True) if e.regime in ("stick-slip", "stuck")]
    return [
        Curve("continuous sliding", np.array([f for f, _ in sliding]), np.array([e.e_d for _, e in sliding]),
              panel=panel, color=0, extra=("sliding",) * len(sliding)),
        Curve("uncertain band, upper: continuous sliding (dynamic arrest)", np.array([f for f, _ in band]),
              np.array([e.sliding.e_d for _, e in band]), panel=panel, color=0, line="--",
              extra=tuple(f"uncertain: {e.sliding.regime}" for _, e in band)),
        Curve("uncertain band, lower: stick-slip (static arrest)", np.array([f for f, _ in band]),
              np.array([e.stick_slip.e_d for _, e in band]), panel=panel, color=1, line="--",
              extra=tuple(f"uncertain: {e.stick_slip.regime}" for _, e in band)),
        Curve("stick-slip", np.array([f for f, _ in stick]), np.array([e.e_d for _, e in stick]), panel=panel,
              color=1, extra=tuple(e.regime for _, e in stick)),
    ]


def _figure9_orbits_kept_sliding(gamma: float, f_s1: float | None, band_top: float, panel: int) -> list[Curve]:
    """Past f_s1, where only a damper already sliding keeps sliding: the simulator started on that orbit stays there."""
    if f_s1 is None or not band_top > f_s1:
        return []
    sim_f = np.linspace(f_s1, band_top, 4)[1:-1]
    orbits = []
    for f in sim_f:
        start = closed_forms.sliding_solution(gamma * f, 0.0, 0.0)
        orbits.append(periodic_orbit(OperatingPoint(float(f), gamma=gamma), arrest="dynamic",
                                     x0=start.x1, v0=math.cos(start.tau1), tau0=start.tau1))
    return [Curve("exact simulator, dynamic arrest, started on the sliding orbit", sim_f,
                  np.array([o.e_d for o in orbits]), panel=panel, color=0, line="", marker="o",
                  extra=tuple(o.regime for o in orbits))]


def _figure9_orbits_from_rest(gamma: float, simulator_points: int, panel: int) -> list[Curve]:
    """Exact simulator: the periodic orbits reached from rest under each arrest rule (static, dynamic)."""
    sim_f = np.linspace(0.1, 0.95, check_points(simulator_points, minimum=2))
    curves = []
    for arrest, symbol, color in (("static", "v", 1), ("dynamic", "^", 0)):
        orbits = [periodic_orbit(OperatingPoint(float(f), gamma=gamma), arrest=arrest) for f in sim_f]
        curves.append(Curve(f"exact simulator from rest, {arrest} arrest", sim_f,
                            np.array([o.e_d for o in orbits]), panel=panel, color=color, line="", marker=symbol,
                            extra=tuple(o.regime for o in orbits)))
    return curves


def _figure9_markers(first, gamma: float, panel: int) -> list[Marker]:
    """f_s2 and e_d there (Eqs. A.8, A.9), the sliding optimum, f_s1, the end of the sliding branch, full stick."""
    f_s2, f_s1 = first.friction_threshold, first.stick_slip_threshold
    band_top = _band_top(first)
    e_s2 = moving_base.energy_at_sliding_threshold(gamma)
    f_opt = moving_base.OPTIMUM_FRICTION / gamma
    markers = [
        Marker(f"f_s2 = {f_s2:.4f} (Eq. A.8)", "vline", x=f_s2, panel=panel, color=2),
        Marker(f"e_d(f_s2) = {e_s2:.4f} (Eq. A.9)", "point", x=f_s2, y=e_s2, panel=panel, color=2, symbol="D"),
        Marker(f"sliding optimum f_s = {f_opt:.4f}, e_d = 4/π (Eqs. 23, 24)", "point", x=f_opt,
               y=moving_base.MAX_ENERGY, panel=panel, color=3, symbol="*"),
    ]
    if f_s1 is not None:
        markers.append(Marker(f"f_s1 = {f_s1:.4f} (Eq. A.5)", "vline", x=f_s1, panel=panel, color=4))
    if band_top < first.full_stick_threshold:
        markers.append(Marker(f"end of the sliding branch f_s = f_r,th / γ = {band_top:.4f} (Eq. 8)", "vline",
                              x=band_top, panel=panel, color=0))
    stuck = evaluate_frictions(np.array([1.0]), gamma)[0]
    markers.append(Marker(f"full stick, f_s ≥ 1: e_d = {stuck.e_d:g} ({stuck.regime})", "point", x=1.0,
                          y=stuck.e_d, panel=panel, color=-1, symbol="s"))
    return markers


def _figure9_panel(gamma: float, panel: int, points: int,
                   simulator_points: int) -> tuple[list[Curve], list[Marker], Panel]:
    """Curves, markers and axes of the panel at γ = μd/μs."""
    first = evaluate_frictions(np.array([0.5]), gamma)[0]
    curves = [
        *_figure9_branches(_figure9_frictions(first, points), gamma, panel),
        *_figure9_orbits_kept_sliding(gamma, first.stick_slip_threshold, _band_top(first), panel),
        *_figure9_orbits_from_rest(gamma, simulator_points, panel),
    ]
    axes = Panel(f"γ = μd/μs = {gamma:g}", F_S_LABEL, E_D_LABEL, x_limits=(0.0, 1.02), y_limits=(0.0, 1.4),
                 legend_location="outside")
    return curves, _figure9_markers(first, gamma, panel), axes


def figure9(points: int = 301, gammas: Sequence[float] = FIGURE9_GAMMAS, simulator_points: int = 8) -> FigureData:
    """Fig. 9: e_d versus f_s for r = 0 and μd/μs = γ, with both branches over the uncertain band.

    The curves are :func:`~frictiondamper_ros.physics.solve_steady_state` split by the regime it reports: continuous
    sliding (Eq. 22 with f_d = γ f_s) below f_s2 (Eq. A.8); in the "uncertain" band f_s2 < f_s < min(f_r,th / γ,
    1) (``friction_threshold`` to ``sliding_branch_threshold`` or full stick) its two branches, continuous sliding
    (dynamic arrest, the upper curve, which exists while f_d = γ f_s < f_r,th of Eq. 8) and stick-slip (static
    arrest, the lower curve); stick-slip (Eqs. A.2, A.3, 20) from the band's end to full stick at f_s = 1.

    The paper's band ends at f_s1 (Eq. A.5), marked: below it the stick-slip orbit needs static arrest and a damper
    at rest under dynamic arrest slides; above it the stick-slip orbit re-sticks under either law, so a damper at
    rest settles in stick-slip while one already sliding keeps sliding (the exact simulator, started on the sliding
    orbit, stays there: open markers). Also marked: e_d at f_s2 (Eq. A.9), the sliding optimum f_s = f_r,opt / γ
    with e_d = 4/π (Eqs. 23, 24), and the periodic orbits reached from rest by the exact simulator under each arrest
    rule.
    """

    points = check_points(points)
    curves: list[Curve] = []
    markers: list[Marker] = []
    panels = []
    for panel, gamma in enumerate(gammas):
        panel_curves, panel_markers, axes = _figure9_panel(gamma, panel, points, simulator_points)
        curves += panel_curves
        markers += panel_markers
        panels.append(axes)
    return FigureData(
        key="fig9",
        title="Fig. 9 — static ≠ dynamic friction (r = 0): two branches in the uncertain band from f_s2",
        panels=tuple(panels),
        curves=tuple(curves),
        markers=tuple(markers),
        x_name="f_s",
        y_name="e_d",
        extra_name="regime",
        size=(12.0, 9.0),
        layout=(len(panels), 1),
    )


# ------------------------------------------------------------------------------------------------------------------
# Fig. 10: Floquet multipliers of continuous sliding


FIGURE10_DAMPING = (0.0, 0.1, 0.5)
FIGURE10_FRICTIONS = (0.1, 0.2, 0.3, 0.4)


def _sliding_multipliers(friction: float, zeta: float, r: np.ndarray) -> tuple[np.ndarray, list[str]]:
    """|λ1|, |λ2| of the sliding periodic orbit at each r (NaN where there is none) and the regime found there."""
    moduli = np.full((r.size, 2), np.nan)
    kinds = []
    for k, ri in enumerate(r):
        try:
            orbit = periodic_orbit(OperatingPoint(friction, r=float(ri), zeta=zeta))
        except PeriodicOrbitNotFoundError:
            kinds.append("not found")
            continue
        kinds.append(orbit.regime)
        if orbit.regime == "sliding":
            moduli[k] = np.abs(orbit.floquet_multipliers)
    return moduli, kinds


def _figure10_pair(friction: float, zeta: float, color: int, panel: int,
                   points: int) -> tuple[list[Curve], list[Marker], list[str]]:
    """The |λ1| and |λ2| curves at (f_r, ζ) up to the end of continuous sliding, that end marked, and the notes."""
    end = _stop_ratio(lambda r: closed_forms.friction_threshold(r, zeta), friction, R_MAX)
    if end == 0.0:
        return [], [], [f"ζ = {zeta:g}, f_r = {friction:g}: no continuous sliding at r = 0"]
    # Exactly at the threshold the sliding orbit grazes the stick condition (zero-length stick phase):
    # the last abscissa stays a hair inside continuous sliding.
    r = _clustered(0.0, end if end == R_MAX else end * (1.0 - 1e-9), points)
    moduli, kinds = _sliding_multipliers(friction, zeta, r)
    missing = [f"{ri:.4g}" for ri, kind in zip(r, kinds, strict=True) if kind != "sliding"]
    notes = [f"ζ = {zeta:g}, f_r = {friction:g}: no sliding orbit at r = {', '.join(missing)}"] if missing else []
    complex_pair = np.isclose(moduli[:, 0], moduli[:, 1], rtol=1e-9, atol=0.0)
    extra = tuple("complex pair" if c else kind for c, kind in zip(complex_pair, kinds, strict=True))
    curves = [
        Curve(f"f_r = {friction:g}: |λ1|", r, moduli[:, 0], panel=panel, color=color, extra=extra),
        Curve(f"f_r = {friction:g}: |λ2|", r, moduli[:, 1], panel=panel, color=color, line="--", extra=extra,
              legend=False),
    ]
    markers = [Marker("end of continuous sliding (f_r = f_r,th, Eq. 38)", "point", x=end, y=moduli[-1, 0],
                      panel=panel, color=-1, symbol="x")] if end < R_MAX else []
    return curves, markers, notes


def figure10(
    points: int = 60, damping_ratios: Sequence[float] = FIGURE10_DAMPING,
    frictions: Sequence[float] = FIGURE10_FRICTIONS,
) -> FigureData:
    """Fig. 10: moduli of the two Floquet multipliers of continuous sliding versus r, for several f_r and ζ.

    Each point is the periodic orbit of the exact simulator (Newton shooting) with its monodromy matrix built from
    the phase transition and saltation matrices (Eqs. 15, B.3). A curve stops where continuous sliding ends, at the
    r where f_r = f_r,th(r, ζ) (Eq. 38); the abscissae cluster towards that end, where the multipliers change fast.
    At r = 0 they are 1 and α² (Eq. 17).
    """

    points = check_points(points)
    curves: list[Curve] = []
    markers: list[Marker] = []
    panels = []
    notes = []
    for panel, zeta in enumerate(damping_ratios):
        for index, friction in enumerate(frictions):
            pair_curves, pair_markers, pair_notes = _figure10_pair(friction, zeta, index, panel, points)
            curves += pair_curves
            markers += pair_markers
            notes += pair_notes
        panels.append(Panel(f"ζ = {zeta:g}", R_LABEL, "Floquet multiplier norm |λ| (solid λ1, dashed λ2)",
                            x_limits=(0.0, 1.0), y_limits=(0.0, 1.05), legend_location="lower left"))
    return FigureData(
        key="fig10",
        title="Fig. 10 — Floquet multipliers of continuous sliding (exact simulator, saltation matrices)",
        panels=tuple(panels),
        curves=tuple(curves),
        markers=tuple(markers),
        x_name="r",
        y_name="floquet_norm",
        extra_name="multipliers",
        size=(15.0, 5.5),
        layout=(1, len(panels)),
        notes=tuple(notes),
        legend="figure",
    )


# ------------------------------------------------------------------------------------------------------------------
# Registry


#: Builders of the paper's figures by number, with their default and coarse (quick preview, tests) settings.
PAPER_FIGURES: dict[int, tuple[Callable[..., FigureData], dict, dict]] = {
    4: (figure4, {"half_cycles": 16}, {"half_cycles": 8}),
    5: (figure5, {"points": 401, "simulator_points": 12}, {"points": 41, "simulator_points": 4}),
    7: (figure7, {"points": 100}, {"points": 12}),
    8: (figure8, {"points": 100}, {"points": 12}),
    9: (figure9, {"points": 301, "simulator_points": 8}, {"points": 31, "simulator_points": 3}),
    10: (figure10, {"points": 60}, {"points": 8}),
}


def paper_figure(number: int, *, coarse: bool = False) -> FigureData:
    """The data of the paper's figure ``number`` (4, 5, 7, 8, 9 or 10); ``coarse`` for a quick low-resolution one."""
    if number not in PAPER_FIGURES:
        raise ValueError(f"figure must be one of {', '.join(map(str, sorted(PAPER_FIGURES)))}, got {number!r}")
    builder, default, quick = PAPER_FIGURES[number]
    return builder(**(quick if coarse else default))
