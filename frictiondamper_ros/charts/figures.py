"""The data of each design chart: curves as numpy arrays with labels, computed by the physics core (no matplotlib).

Every plotted number comes from :mod:`frictiondamper_ros.physics` — the closed forms, the numerical optimum search
and the exact event-driven simulator; nothing is retyped here. A :class:`FigureData` is what :mod:`.drawing`
renders and what :func:`write_csv` writes (one row per plotted point, reference lines and marked points included),
so the CSV and the PNG cannot disagree.

Symbols (López, Busturia & Nijmeijer 2004): f_r = F_r / (m ω0² X0) normalized friction (Eq. 2), f_s = μs N /
(m ω0² X0) and γ = μd / μs (Eq. A.1), r = ωn / ω0 frequency ratio, ζ damping ratio, e_d = E_d / (m ω0² X0²) the
energy dissipated per cycle (Eq. 20).

References
----------
I. López, J. M. Busturia, H. Nijmeijer, "Energy dissipation of a friction damper", J. Sound Vib. 278 (2004) 539–561,
Figs. 4, 5, 7, 8, 9, 10.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from frictiondamper_ros.physics import evaluate, moving_base, optimum, spring_mass_damper
from frictiondamper_ros.physics.dimensional import predict
from frictiondamper_ros.physics.parameters import OperatingPoint
from frictiondamper_ros.physics.periodic_orbits import PeriodicOrbitNotFoundError, periodic_orbit
from frictiondamper_ros.physics.simulator import simulate

#: Resolution of every PNG [dots per inch]; a figure of ``size`` (w, h) inches is (150 w) × (150 h) pixels.
DPI = 150
#: Default figure size [in]: 8 × 5 in, i.e. 1200 × 750 px at :data:`DPI`.
DEFAULT_SIZE = (8.0, 5.0)

F_R_LABEL = "normalized friction force f_r = F_r / (m ω0² X0)"
F_S_LABEL = "normalized static friction f_s = μs N / (m ω0² X0)"
E_D_LABEL = "normalized energy per cycle e_d = E_d / (m ω0² X0²)"
R_LABEL = "frequency ratio r = ωn / ω0"


# ------------------------------------------------------------------------------------------------------------------
# Containers


@dataclass(frozen=True, eq=False)
class Curve:
    """One plotted series.

    Attributes
    ----------
    label : str
        Legend entry (also the ``curve`` column of the CSV).
    x, y : numpy.ndarray
        Coordinates (same length); NaN in y leaves a gap.
    panel : int
        Index of the panel (axes) it belongs to.
    color : int
        Index into the drawing palette; curves that belong together share it.
    line : str
        Matplotlib line style ("-", "--", ":", "-." or "" for markers only).
    marker : str
        Matplotlib marker ("" for none).
    extra : tuple of str, optional
        One string per point for the CSV's extra column (e.g. the regime).
    legend : bool
        Whether the curve gets a legend entry.
    """

    label: str
    x: np.ndarray
    y: np.ndarray
    panel: int = 0
    color: int = 0
    line: str = "-"
    marker: str = ""
    extra: tuple[str, ...] | None = None
    legend: bool = True

    def __post_init__(self) -> None:
        x = np.asarray(self.x, dtype=float)
        y = np.asarray(self.y, dtype=float)
        if x.shape != y.shape or x.ndim != 1:
            raise ValueError(f"curve {self.label!r}: x and y must be 1-D arrays of the same length")
        if self.extra is not None and len(self.extra) != x.size:
            raise ValueError(f"curve {self.label!r}: extra must have one entry per point")
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "y", y)


@dataclass(frozen=True)
class Marker:
    """A marked point or a reference line.

    Attributes
    ----------
    label : str
        Legend / annotation text.
    kind : {"point", "vline", "hline"}
        A point at (x, y), a vertical line at x, or a horizontal line at y.
    x, y : float
        Position (the unused coordinate of a line is NaN).
    panel : int
        Panel index.
    color : int
        Palette index (-1: black).
    symbol : str
        Matplotlib marker of a point.
    annotate : bool
        Write the label next to the point/line in addition to the legend entry.
    """

    label: str
    kind: str
    x: float = math.nan
    y: float = math.nan
    panel: int = 0
    color: int = -1
    symbol: str = "o"
    annotate: bool = False


@dataclass(frozen=True)
class Panel:
    """One axes: title, axis labels (symbols and units), optional limits."""

    title: str
    x_label: str
    y_label: str
    x_limits: tuple[float, float] | None = None
    y_limits: tuple[float, float] | None = None
    legend_location: str = "best"  # a matplotlib location, or "outside" (right of the axes)
    x_scale: str = "linear"  # a matplotlib axis scale ("linear", "log")
    y_scale: str = "linear"


@dataclass(frozen=True, eq=False)
class FigureData:
    """Everything needed to draw one chart and to write its CSV.

    Attributes
    ----------
    key : str
        File stem of the outputs (``fig5`` → ``fig5.png``, ``fig5.csv``).
    title : str
        Figure title.
    panels : tuple of Panel
        Axes, laid out in ``layout`` (rows, columns).
    curves : tuple of Curve
    markers : tuple of Marker
    x_name, y_name : str
        CSV column names of the coordinates (symbols, with units if any).
    extra_name : str
        CSV column name of the curves' extra strings ("" when there are none).
    size : (float, float)
        Figure size in inches; the PNG is ``size × DPI`` pixels.
    layout : (int, int)
        Panel grid (rows, columns).
    notes : tuple of str
        Remarks worth reporting (e.g. points the physics core could not compute).
    """

    key: str
    title: str
    panels: tuple[Panel, ...]
    curves: tuple[Curve, ...]
    markers: tuple[Marker, ...] = ()
    x_name: str = "x"
    y_name: str = "y"
    extra_name: str = ""
    size: tuple[float, float] = DEFAULT_SIZE
    layout: tuple[int, int] = (1, 1)
    notes: tuple[str, ...] = field(default=())
    legend: str = "panels"  # "panels": one legend per axes; "figure": one shared legend below the axes

    @property
    def pixel_size(self) -> tuple[int, int]:
        """(width, height) of the PNG in pixels."""
        return round(self.size[0] * DPI), round(self.size[1] * DPI)

    def curve(self, label: str, panel: int | None = None) -> Curve:
        """The curve with this label (and panel); KeyError if there is none."""
        for item in self.curves:
            if item.label == label and (panel is None or item.panel == panel):
                return item
        raise KeyError(label)

    def marker(self, label: str, panel: int | None = None) -> Marker:
        """The marker with this label (and panel); KeyError if there is none."""
        for item in self.markers:
            if item.label == label and (panel is None or item.panel == panel):
                return item
        raise KeyError(label)


def _number(value: float) -> str:
    return "" if not math.isfinite(value) else repr(float(value))


def write_csv(figure: FigureData, path: str | Path) -> Path:
    """Write one row per plotted point: panel, curve, kind, x, y (full precision) and the extra column.

    ``kind`` is "curve" for series points, "point" for marked points and "vline"/"hline" for reference lines (the
    unused coordinate left empty). NaN (gaps) is written as an empty cell.
    """
    path = Path(path)
    header = ["panel", "curve", "kind", figure.x_name, figure.y_name]
    if figure.extra_name:
        header.append(figure.extra_name)
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        for curve in figure.curves:
            title = figure.panels[curve.panel].title
            for index, (x, y) in enumerate(zip(curve.x, curve.y, strict=True)):
                row = [title, curve.label, "curve", _number(x), _number(y)]
                if figure.extra_name:
                    row.append(curve.extra[index] if curve.extra is not None else "")
                writer.writerow(row)
        for marker in figure.markers:
            row = [figure.panels[marker.panel].title, marker.label, marker.kind, _number(marker.x), _number(marker.y)]
            if figure.extra_name:
                row.append("")
            writer.writerow(row)
    return path


# ------------------------------------------------------------------------------------------------------------------
# Helpers


def _check_points(points: int, minimum: int = 5) -> int:
    if isinstance(points, bool) or not isinstance(points, int | np.integer) or points < minimum:
        raise ValueError(f"points must be an integer in [{minimum}, inf), got {points!r}")
    return int(points)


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

    The mass on a moving base (r = 0) starts at ω0 t1 with the base's velocity (zero relative velocity, Sec. 2.1)
    and is simulated exactly (:func:`~frictiondamper_ros.physics.simulator.simulate`); t_j are the instants where
    the friction force changes sign (velocity extrema of the block), t_0 = t1. Half cycle j: t_j − t_{j−1}; full
    cycle: t_j − t_{j−2}. Both tend to 1 (period π and 2π, Eq. 7).
    """

    half_cycles = _check_points(half_cycles, minimum=3)
    point = OperatingPoint(friction)
    curves = []
    notes = []
    for index, tau1 in enumerate(initial_instants):
        trajectory = simulate(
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


def _evaluate_grid(frictions: np.ndarray, gamma: float = 1.0, r: float = 0.0, zeta: float = 0.0) -> list:
    """:func:`~frictiondamper_ros.physics.evaluate` at each f_s of ``frictions`` (γ, r, ζ fixed)."""

    return [evaluate(OperatingPoint(float(f), gamma, r, zeta)) for f in frictions]


def figure5(points: int = 401, simulator_points: int = 12) -> FigureData:
    """Fig. 5: e_d versus f_r on (0, 1) for r = 0, γ = 1, with the sliding boundary and the optimum.

    The curve is :func:`~frictiondamper_ros.physics.evaluate` (continuous sliding, Eq. 22, below f_r,th of
    Eq. 8 ≈ 0.5370; stick-slip, Eqs. 2, 4, 20, above it; stuck at f_r = 1), split by the regime it reports. Marked:
    the boundary (``Evaluation.friction_threshold``) and the optimum of
    :func:`~frictiondamper_ros.physics.optimum` (Eqs. 23, 24: √2/π ≈ 0.4502, 4/π), and the periodic orbits of
    the exact simulator (Newton shooting on the one-period map) at a few frictions, which must lie on the curve.
    """

    points = _check_points(points)
    frictions = np.linspace(0.0, 1.0, points)[1:]
    results = _evaluate_grid(frictions)
    threshold = results[0].friction_threshold
    # Both branches end on the boundary itself so that the drawn curve is continuous.
    boundary = _evaluate_grid(np.array([threshold]))[0]
    curves = []
    for index, (label, regimes) in enumerate((("continuous sliding, Eq. (22)", ("sliding",)),
                                              ("stick-slip, Eqs. (2), (4), (20)", ("stick-slip", "stuck")))):
        chosen = [(f, e) for f, e in zip(frictions, results, strict=True) if e.regime in regimes]
        chosen = sorted([*chosen, (threshold, boundary)], key=lambda item: item[0])
        tags = tuple("boundary" if f == threshold else e.regime for f, e in chosen)
        curves.append(Curve(label, np.array([f for f, _ in chosen]), np.array([e.e_d for _, e in chosen]),
                            color=index, extra=tags))
    sim_f = np.linspace(0.05, 0.95, _check_points(simulator_points, minimum=2))
    orbits = [periodic_orbit(OperatingPoint(float(f))) for f in sim_f]
    curves.append(Curve("exact simulator (periodic orbit)", sim_f, np.array([o.e_d for o in orbits]), color=-1,
                        line="", marker="o", extra=tuple(o.regime for o in orbits)))
    best = optimum(1.0, 0.0, 0.0)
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

    points = _check_points(points)
    r = np.linspace(0.0, R_MAX, points)
    curves = []
    for index, zeta in enumerate(damping_ratios):
        optima = [spring_mass_damper.sliding_optimum(float(ri), float(zeta)) for ri in r]
        thresholds = [spring_mass_damper.friction_threshold(float(ri), float(zeta)) for ri in r]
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
    :func:`~frictiondamper_ros.physics.evaluate` over [f_r,th (Eq. 38), min(full stick, 1)).

    Only used where :func:`~frictiondamper_ros.physics.optimum` raises (reported in the figure's notes), so
    that Fig. 8 has no gaps; every e_d it sees is the physics core's.
    """


    low = spring_mass_damper.friction_threshold(r, zeta)
    high = min(spring_mass_damper.full_stick_threshold(r, zeta), 1.0)
    width = high - low

    def energy(f: float) -> float:
        return evaluate(OperatingPoint(f, 1.0, r, zeta), stick_slip_threshold=False).e_d

    result = minimize_scalar(lambda f: -energy(f), bounds=(low + 1e-9 * width, high - 1e-6 * width),
                             method="bounded", options={"xatol": 1e-10})
    return float(result.x), float(-result.fun)


def figure8(points: int = 100, damping_ratios: Sequence[float] = FIGURE8_DAMPING) -> FigureData:
    """Fig. 8: maximum e_d over the friction versus r for several ζ (γ = 1), from
    :func:`~frictiondamper_ros.physics.optimum`.

    Where the sliding optimum (Eq. 35 into 34) is a real steady state the maximum is in closed form (solid line);
    where it is not (below the identity line of Fig. 7: ζ ≳ 0.6 near r = 1) the optimum lies in stick-slip and is
    found numerically (dashed line), the square marking the first numerically computed point of each curve, as in
    the paper.
    """

    points = _check_points(points)
    r = np.linspace(0.0, R_MAX, points)
    curves: list[Curve] = []
    markers: list[Marker] = []
    notes: list[str] = []
    for index, zeta in enumerate(damping_ratios):
        e_max = np.full(r.size, np.nan)
        methods = []
        failed = []
        for k, ri in enumerate(r):
            try:
                best = optimum(1.0, float(ri), float(zeta))
            except (ArithmeticError, RuntimeError) as error:  # ClosedFormError, PeriodicOrbitNotFoundError
                failed.append(f"{ri:.3g} ({type(error).__name__})")
                _, e_max[k] = _stick_slip_maximum(float(ri), float(zeta))
                methods.append("stick-slip, numerical (charts: bounded search on evaluate(), optimum() raised)")
                continue
            e_max[k] = best.e_d_max
            methods.append(f"{best.regime}, {best.method}")
        if failed:
            notes.append(f"ζ = {zeta:g}: optimum() raised at r = {', '.join(failed)}; a bounded search on evaluate() "
                         "stands in there")
        numerical = np.array([m.split(", ", 1)[-1].startswith("numerical") for m in methods])
        closed = np.where(~numerical, e_max, np.nan)
        curves.append(Curve(f"ζ = {zeta:g}", r, closed, color=index, extra=tuple(methods)))
        if numerical.any():
            first = int(np.argmax(numerical))
            # The numerical part joins the closed-form part at the last closed-form point before it.
            lo = max(first - 1, 0)
            part = np.where(numerical | (np.arange(r.size) == lo), e_max, np.nan)
            curves.append(Curve(f"ζ = {zeta:g}, optimum in stick-slip (numerical)", r[lo:], part[lo:],
                                color=index, line="--", extra=tuple(methods[lo:]), legend=False))
            markers.append(Marker("start of the numerical optimum (stick-slip)", "point", x=float(r[first]),
                                  y=float(e_max[first]), color=-1, symbol="s"))
    reference = optimum(1.0, 0.0, 0.0)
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


def figure9(points: int = 301, gammas: Sequence[float] = FIGURE9_GAMMAS, simulator_points: int = 8) -> FigureData:
    """Fig. 9: e_d versus f_s for r = 0 and μd/μs = γ, with both branches over the uncertain band.

    The curves are :func:`~frictiondamper_ros.physics.evaluate` split by the regime it reports: continuous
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

    points = _check_points(points)
    curves: list[Curve] = []
    markers: list[Marker] = []
    panels = []
    for panel, gamma in enumerate(gammas):
        first = _evaluate_grid(np.array([0.5]), gamma)[0]
        f_s2, f_s1 = first.friction_threshold, first.stick_slip_threshold
        band_top = min(first.sliding_branch_threshold, first.full_stick_threshold)
        n = max(points // 3, 5)
        if f_s1 is None or f_s1 >= band_top:
            in_band = np.linspace(f_s2, band_top, n)
        else:  # both sides of the paper's f_s1 sampled (the part past it is narrow: 0.7557 to 0.7672 at γ = 0.7)
            in_band = np.concatenate([np.linspace(f_s2, f_s1, n), np.linspace(f_s1, band_top, max(n // 2, 7))])
        frictions = np.unique(np.concatenate([
            np.linspace(0.0, f_s2, n)[1:], in_band, _clustered(band_top, 1.0 - 1e-6, n),
        ]))
        results = _evaluate_grid(frictions, gamma)
        sliding = [(f, e) for f, e in zip(frictions, results, strict=True) if e.regime == "sliding"]
        band = [(f, e) for f, e in zip(frictions, results, strict=True) if e.regime == "uncertain"]
        stick = [(f, e) for f, e in zip(frictions, results, strict=True) if e.regime in ("stick-slip", "stuck")]
        curves += [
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
        # Past f_s1 the sliding branch is reached only by a damper already sliding: the exact simulator, started on
        # the sliding orbit under dynamic arrest, stays on it.
        if f_s1 is not None and band_top > f_s1:
            sim_f = np.linspace(f_s1, band_top, 4)[1:-1]
            orbits = []
            for f in sim_f:
                start = spring_mass_damper.sliding_solution(gamma * f, 0.0, 0.0)
                orbits.append(periodic_orbit(OperatingPoint(float(f), gamma=gamma), arrest="dynamic",
                                             x0=start.x1, v0=math.cos(start.tau1), tau0=start.tau1))
            curves.append(Curve("exact simulator, dynamic arrest, started on the sliding orbit", sim_f,
                                np.array([o.e_d for o in orbits]), panel=panel, color=0, line="", marker="o",
                                extra=tuple(o.regime for o in orbits)))
        # Exact simulator: periodic orbits reached from rest under each arrest rule.
        sim_f = np.linspace(0.1, 0.95, _check_points(simulator_points, minimum=2))
        for arrest, symbol, color in (("static", "v", 1), ("dynamic", "^", 0)):
            orbits = [periodic_orbit(OperatingPoint(float(f), gamma=gamma), arrest=arrest) for f in sim_f]
            curves.append(Curve(f"exact simulator from rest, {arrest} arrest", sim_f,
                                np.array([o.e_d for o in orbits]), panel=panel, color=color, line="", marker=symbol,
                                extra=tuple(o.regime for o in orbits)))
        e_s2 = moving_base.energy_at_sliding_threshold(gamma)
        f_opt = moving_base.OPTIMUM_FRICTION / gamma
        markers += [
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
        stuck = _evaluate_grid(np.array([1.0]), gamma)[0]
        markers.append(Marker(f"full stick, f_s ≥ 1: e_d = {stuck.e_d:g} ({stuck.regime})", "point", x=1.0,
                              y=stuck.e_d, panel=panel, color=-1, symbol="s"))
        panels.append(Panel(f"γ = μd/μs = {gamma:g}", F_S_LABEL, E_D_LABEL, x_limits=(0.0, 1.02),
                            y_limits=(0.0, 1.4), legend_location="outside"))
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

    points = _check_points(points)
    curves: list[Curve] = []
    markers: list[Marker] = []
    panels = []
    notes = []
    for panel, zeta in enumerate(damping_ratios):
        for index, friction in enumerate(frictions):
            end = _stop_ratio(lambda r, z=zeta: spring_mass_damper.friction_threshold(r, z), friction, R_MAX)
            if end == 0.0:
                notes.append(f"ζ = {zeta:g}, f_r = {friction:g}: no continuous sliding at r = 0")
                continue
            # Exactly at the threshold the sliding orbit grazes the stick condition (zero-length stick phase):
            # the last abscissa stays a hair inside continuous sliding.
            r = _clustered(0.0, end if end == R_MAX else end * (1.0 - 1e-9), points)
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
            missing = [f"{ri:.4g}" for ri, kind in zip(r, kinds, strict=True) if kind != "sliding"]
            if missing:
                notes.append(f"ζ = {zeta:g}, f_r = {friction:g}: no sliding orbit at r = {', '.join(missing)}")
            complex_pair = np.isclose(moduli[:, 0], moduli[:, 1], rtol=1e-9, atol=0.0)
            extra = tuple("complex pair" if c else kind for c, kind in zip(complex_pair, kinds, strict=True))
            curves.append(Curve(f"f_r = {friction:g}: |λ1|", r, moduli[:, 0], panel=panel, color=index, extra=extra))
            curves.append(Curve(f"f_r = {friction:g}: |λ2|", r, moduli[:, 1], panel=panel, color=index, line="--",
                                extra=extra, legend=False))
            if end < R_MAX:
                markers.append(Marker("end of continuous sliding (f_r = f_r,th, Eq. 38)", "point", x=end,
                                      y=moduli[-1, 0], panel=panel, color=-1, symbol="x"))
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
# Dimensional design map


def _excitation_text(excitation) -> str:
    return (f"squeal {excitation.frequency:g} Hz, X0 = {excitation.displacement_amplitude:.4g} m "
            f"({excitation.acceleration_amplitude:.4g} m/s²)")


def _damper_text(damper) -> str:
    return (f"m = {damper.mass:g} kg, fn = {damper.natural_frequency:g} Hz, ζ = {damper.damping_ratio:g}, "
            f"μs = {damper.static_friction_coefficient:g}, μd = {damper.dynamic_friction_coefficient:g}")


def design_map(damper, excitation, normal_force: float, *, coarse: bool = False,
               points: int | None = None) -> tuple[FigureData, FigureData]:
    """Dimensional design map of one damper at one squeal: power versus normal force and versus natural frequency.

    Every value is :func:`~frictiondamper_ros.physics.dimensional.predict` (power at a normal force, the optimal
    normal force and the maximum power, the normal forces of the onset of continuous sliding and of full stick).

    Parameters
    ----------
    damper : Damper
        The ring damper (SI units).
    excitation : Excitation
        Squeal frequency and wheel displacement amplitude at the damper.
    normal_force : float
        The design normal force [N], marked on both charts.
    coarse : bool
        Low resolution (quick preview, tests).
    points : int, optional
        Points per curve (default 161, coarse 21).

    Returns
    -------
    (FigureData, FigureData)
        ``design_map_normal_force``: power [W] versus normal force [N] (both branches where the regime is
        uncertain), the optimum, the design force, the sliding-onset and full-stick forces marked.
        ``design_map_natural_frequency``: power at the design normal force and maximum power (at the optimal normal
        force) versus the ring's natural frequency, 0 … 0.99 × squeal frequency (the paper's range ωn/ω0 < 1), the
        design marked.
    """


    points = _check_points(points if points is not None else (21 if coarse else 161))
    design = predict(damper, excitation, normal_force)
    top = 1.15 * max(design.full_stick_normal_force, design.optimal_normal_force, normal_force)
    forces = np.linspace(0.0, top, points)[1:]
    forces = np.unique(np.concatenate([forces, [design.optimal_normal_force, normal_force]]))
    results = [predict(damper, excitation, float(n)) for n in forces]
    power = np.array([p.power for p in results])
    upper = np.array([np.nan if p.sliding_power is None else p.sliding_power for p in results])
    curves = [Curve("power P(N)", forces, power, color=0, extra=tuple(p.regime for p in results))]
    if np.isfinite(upper).any():
        curves.append(Curve("uncertain band: continuous-sliding branch (dynamic arrest)", forces, upper, color=0,
                            line="--", extra=tuple(p.regime for p in results)))
    markers = [
        Marker(f"optimum: N = {design.optimal_normal_force:.4g} N, P = {design.max_power:.4g} W", "point",
               x=design.optimal_normal_force, y=design.max_power, color=3, symbol="*"),
        Marker(f"design: N = {normal_force:.4g} N, P = {design.power:.4g} W ({design.regime})", "point",
               x=normal_force, y=design.power, color=2, symbol="D"),
        Marker(f"full stick above N = {design.full_stick_normal_force:.4g} N", "vline",
               x=design.full_stick_normal_force, color=-1),
    ]
    if design.sliding_onset_normal_force is not None:
        markers.append(Marker(f"continuous sliding below N = {design.sliding_onset_normal_force:.4g} N", "vline",
                              x=design.sliding_onset_normal_force, color=1))
    by_force = FigureData(
        key="design_map_normal_force",
        title=f"Design map — dissipated power vs normal force; {_excitation_text(excitation)}",
        panels=(Panel(_damper_text(damper), "normal force N [N]", "dissipated power P [W]",
                      x_limits=(0.0, float(forces[-1])), legend_location="outside"),),
        curves=tuple(curves),
        markers=tuple(markers),
        x_name="normal_force [N]",
        y_name="power [W]",
        extra_name="regime",
        size=(11.0, 5.0),
    )
    frequencies = np.linspace(0.0, 0.99 * excitation.frequency, points)
    frequencies = np.unique(np.concatenate([frequencies, [damper.natural_frequency]]))
    frequencies = frequencies[frequencies < excitation.frequency]
    sweep = [predict(replace(damper, natural_frequency=float(fn)), excitation, normal_force) for fn in frequencies]
    at_design = np.array([p.power for p in sweep])
    best = np.array([p.max_power for p in sweep])
    k = int(np.nanargmax(best))
    curves = (
        Curve(f"power at the design normal force N = {normal_force:.4g} N", frequencies, at_design, color=0,
              extra=tuple(p.regime for p in sweep)),
        Curve("maximum power (at the optimal normal force)", frequencies, best, color=3, line="--",
              extra=tuple(f"optimal N = {p.optimal_normal_force:.6g} N" for p in sweep)),
    )
    markers = (
        Marker(f"design: fn = {damper.natural_frequency:g} Hz, P = {design.power:.4g} W, "
               f"P_max = {design.max_power:.4g} W", "vline", x=damper.natural_frequency, color=2),
        Marker(f"largest P_max of the sweep: fn = {frequencies[k]:.4g} Hz, P_max = {best[k]:.4g} W", "point",
               x=float(frequencies[k]), y=float(best[k]), color=3, symbol="*"),
    )
    by_frequency = FigureData(
        key="design_map_natural_frequency",
        title=f"Design map — dissipated power vs ring natural frequency; {_excitation_text(excitation)}",
        panels=(Panel(_damper_text(damper), "ring natural frequency fn = ωn / 2π [Hz]", "dissipated power P [W]",
                      x_limits=(0.0, excitation.frequency), legend_location="outside"),),
        curves=curves,
        markers=markers,
        x_name="natural_frequency [Hz]",
        y_name="power [W]",
        extra_name="regime_or_optimum",
        size=(11.0, 5.0),
    )
    return by_force, by_frequency


# ------------------------------------------------------------------------------------------------------------------
# Report of a replay: time series and operating points


def _value(record, key: str) -> float:
    try:
        return float(record.values[key])
    except (KeyError, ValueError):
        return math.nan


def _predicted(record) -> bool:
    """A squeal window with a damper prediction (what the node publishes on the numeric topics)."""
    return record.values.get("squeal") == "true" and "power [W]" in record.values


def report_timeseries(records: Sequence, title: str = "") -> FigureData:
    """Time series of a replay's ``/diagnostics``: squeal frequency, amplitude, predicted power, optimal normal force.

    Parameters
    ----------
    records : sequence of DiagnosticRecord
        As :func:`frictiondamper_ros.replay.read_diagnostics` returns them (objects with ``stamp_ns`` and
        ``values``, the node's key/value strings). Only analysed windows (``kind`` = "window") are plotted; the
        numbers of windows without squeal are left out (gaps), as the node publishes none for them.
    title : str
        Figure title suffix (e.g. the bag's name).
    """
    windows = [r for r in records if r.values.get("kind", "window") == "window"]
    origin = windows[0].stamp_ns if windows else 0
    t = np.array([(r.stamp_ns - origin) / 1e9 for r in windows])
    squeal = np.array([_predicted(r) for r in windows], dtype=bool)

    def series(key: str) -> np.ndarray:
        return np.where(squeal, np.array([_value(r, key) for r in windows]), np.nan)

    regimes = tuple(r.values.get("regime", "") if _predicted(r) else "" for r in windows)
    spec = (
        (0, "mode 0 frequency", "mode0.frequency [Hz]", 0, "-"),
        (0, "mode 1 frequency", "mode1.frequency [Hz]", 1, "--"),
        (1, "mode 0 displacement amplitude X0", "mode0.displacement_amplitude [m]", 0, "-"),
        (2, "predicted power P", "power [W]", 0, "-"),
        (2, "maximum power (at the optimal normal force)", "max_power [W]", 3, "--"),
        (3, "optimal normal force", "optimal_normal_force [N]", 0, "-"),
        (3, "continuous sliding below", "sliding_onset_normal_force [N]", 1, ":"),
        (3, "full stick above", "full_stick_normal_force [N]", 7, ":"),
    )
    # Where windows are missing (a dropout, a rejected stretch) the lines break instead of bridging the hole.
    step = float(np.median(np.diff(t))) if t.size > 2 else math.inf
    holes = np.flatnonzero(np.diff(t) > 1.5 * step) + 1
    t_broken = np.insert(t, holes, np.nan)
    regimes_broken = tuple(np.insert(np.array(regimes, dtype=object), holes, "").tolist())
    curves = []
    for panel, label, key, color, line in spec:
        y = series(key)
        if np.isfinite(y).any():
            curves.append(Curve(f"{label} [{key.rsplit('[', 1)[-1]}", t_broken, np.insert(y, holes, np.nan),
                                panel=panel, color=color, line=line, marker="." if line == "-" else "",
                                extra=regimes_broken))
    x_label = "time since the first window t [s]"
    panels = (
        Panel("squeal frequency", x_label, "frequency f [Hz]", legend_location="outside"),
        Panel("wheel vibration amplitude at the damper", x_label, "displacement amplitude X0 [m]",
              legend_location="outside"),
        Panel("dissipated power", x_label, "power P [W]", legend_location="outside"),
        Panel("normal force", x_label, "normal force N [N]", legend_location="outside"),
    )
    notes = () if squeal.any() else ("no squeal window with a damper prediction",)
    return FigureData(
        key="report_timeseries",
        title="Squeal and predicted damper dissipation" + (f" — {title}" if title else ""),
        panels=panels,
        curves=tuple(curves),
        x_name="t [s]",
        y_name="value [unit in the curve name]",
        extra_name="regime",
        size=(12.0, 10.0),
        layout=(4, 1),
        notes=notes,
    )


def report_operating_points(records: Sequence, points: int = 201, max_groups: int = 3,
                            title: str = "") -> FigureData | None:
    """The squeal windows' operating points (f_s, e_d) on Fig. 5-type curves e_d(f_s) at the run's (r, ζ, γ).

    Windows are grouped by their frequency ratio r (to two decimals: one group per squealing wheel mode); each group
    (the ``max_groups`` largest) gets the curve of :func:`~frictiondamper_ros.physics.evaluate` at its median
    r, ζ, γ — both branches where the regime is uncertain — its optimum
    (:func:`~frictiondamper_ros.physics.optimum`) and its windows' points. Returns None without any
    prediction.
    """

    points = _check_points(points)
    needed = ("frequency_ratio", "damping_ratio", "friction_ratio", "normalized_friction", "normalized_energy")
    predicted = [r for r in records if _predicted(r) and all(math.isfinite(_value(r, key)) for key in needed)]
    if not predicted:
        return None
    origin = min(r.stamp_ns for r in records)
    # One group per squealing mode: sorted by r, a new group where r jumps by more than 2 %.
    groups: list[list] = []
    for record in sorted(predicted, key=lambda g: _value(g, "frequency_ratio")):
        r = _value(record, "frequency_ratio")
        if groups and r <= 1.02 * _value(groups[-1][-1], "frequency_ratio") + 1e-3:
            groups[-1].append(record)
        else:
            groups.append([record])
    chosen = [sorted(g, key=lambda item: item.stamp_ns) for g in sorted(groups, key=len, reverse=True)[:max_groups]]
    curves: list[Curve] = []
    markers: list[Marker] = []
    notes = []
    if len(groups) > max_groups:
        notes.append(f"{len(groups) - max_groups} smaller groups of windows (other frequency ratios) not drawn")
    # The curves span 0 … 1.2 × full stick (f_s beyond it dissipates nothing); windows further out (a stuck damper at
    # a small amplitude has a large f_s) stay in the CSV but outside the drawn range, and are counted in the legend.
    setups = []
    for group in chosen:
        r = float(np.median([_value(g, "frequency_ratio") for g in group]))
        zeta = float(np.median([_value(g, "damping_ratio") for g in group]))
        gamma = float(np.median([_value(g, "friction_ratio") for g in group]))
        best = optimum(gamma, r, zeta)
        full_stick = _evaluate_grid(np.array([best.friction_opt]), gamma, r, zeta)[0].full_stick_threshold
        setups.append((group, r, zeta, gamma, best, full_stick))
    f_top = 1.2 * max(max(s[5], s[4].friction_opt) for s in setups)
    for index, (group, r, zeta, gamma, best, _) in enumerate(setups):
        f_points = np.array([_value(g, "normalized_friction") for g in group])
        e_points = np.array([_value(g, "normalized_energy") for g in group])
        frictions = np.linspace(0.0, f_top, points)[1:]
        results = _evaluate_grid(frictions, gamma, r, zeta)
        lower = np.array([e.e_d for e in results])
        upper = np.array([e.sliding.e_d if e.sliding is not None else np.nan for e in results])
        label = f"r = {r:.3g}, ζ = {zeta:.3g}, γ = {gamma:.3g}"
        curves.append(Curve(f"e_d(f_s) at {label}", frictions, lower, color=index,
                            extra=tuple(e.regime for e in results)))
        if np.isfinite(upper).any():
            curves.append(Curve(f"uncertain band, sliding branch at {label}", frictions, upper, color=index,
                                line="--", extra=tuple(e.regime for e in results)))
        outside = int(np.sum(f_points > f_top))
        count = f"{len(group)} windows" + (f", {outside} beyond f_s = {f_top:.3g}" if outside else "")
        curves.append(Curve(f"squeal windows at {label} ({count})", f_points, e_points, color=index, line="",
                            marker="o",
                            extra=tuple(f"t = {(g.stamp_ns - origin) / 1e9:.3f} s, {g.values.get('regime', '')}"
                                        for g in group)))
        markers.append(Marker(f"optimum at {label}: f_s = {best.friction_opt:.4g}, e_d = {best.e_d_max:.4g}",
                              "point", x=best.friction_opt, y=best.e_d_max, color=index, symbol="*"))
    return FigureData(
        key="report_operating_points",
        title="Operating points of the squeal windows on the e_d(f_s) curve" + (f" — {title}" if title else ""),
        panels=(Panel("each point: one squeal window", F_S_LABEL, E_D_LABEL, x_limits=(0.0, f_top),
                      legend_location="outside"),),
        curves=tuple(curves),
        markers=tuple(markers),
        x_name="f_s",
        y_name="e_d",
        extra_name="regime_or_window",
        size=(12.0, 5.5),
        notes=tuple(notes),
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
