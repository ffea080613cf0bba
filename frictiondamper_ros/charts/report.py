"""Charts of a monitor's output (an offline analysis or a recording of the live node): its window records as a time
series, and its squeal windows as operating points on the e_d(f_s) curve of the physics core.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from frictiondamper_ros.charts.figure_data import (
    E_D_LABEL,
    F_S_LABEL,
    Curve,
    FigureData,
    Marker,
    Panel,
    check_points,
)
from frictiondamper_ros.charts.figures import evaluate_frictions
from frictiondamper_ros.monitor import record_keys as keys
from frictiondamper_ros.physics.optimum import FrictionOptimum, optimal_friction

#: The time series drawn: (panel, label, key of the window record, colour, line style).
TIMESERIES_CURVES = (
    (0, "mode 0 frequency", keys.mode_key(0, keys.FREQUENCY), 0, "-"),
    (0, "mode 1 frequency", keys.mode_key(1, keys.FREQUENCY), 1, "--"),
    (1, "mode 0 displacement amplitude X0", keys.mode_key(0, keys.DISPLACEMENT_AMPLITUDE), 0, "-"),
    (2, "predicted power P", keys.POWER, 0, "-"),
    (2, "maximum power (at the optimal normal force)", keys.MAX_POWER, 3, "--"),
    (3, "optimal normal force", keys.OPTIMAL_NORMAL_FORCE, 0, "-"),
    (3, "continuous sliding below", keys.SLIDING_ONSET_NORMAL_FORCE, 1, ":"),
    (3, "full stick above", keys.FULL_STICK_NORMAL_FORCE, 7, ":"),
)
#: Window values an operating point needs.
OPERATING_POINT_KEYS = (keys.FREQUENCY_RATIO, keys.DAMPING_RATIO, keys.FRICTION_RATIO, keys.NORMALIZED_FRICTION,
                        keys.NORMALIZED_ENERGY)


def _value(record, key: str) -> float:
    try:
        return float(record.values[key])
    except (KeyError, ValueError):
        return math.nan


def _predicted(record) -> bool:
    """A squeal window with a damper prediction (what the node publishes on the numeric topics)."""
    return record.values.get(keys.SQUEAL) == "true" and keys.POWER in record.values


def _holes(t: np.ndarray) -> np.ndarray:
    """Where windows are missing (a gap over 1.5 median steps): the indices at which the lines break."""
    step = float(np.median(np.diff(t))) if t.size > 2 else math.inf
    return np.flatnonzero(np.diff(t) > 1.5 * step) + 1


def _timeseries_curves(windows: list, origin: int) -> list[Curve]:
    """One curve per series of :data:`TIMESERIES_CURVES` with a value, NaN outside squeal and across holes (times
    in s from ``origin`` [ns])."""
    t = np.array([(r.stamp_ns - origin) / 1e9 for r in windows])
    squeal = np.array([_predicted(r) for r in windows], dtype=bool)
    regimes = tuple(r.values.get(keys.REGIME, "") if _predicted(r) else "" for r in windows)
    # Where windows are missing (a dropout, a rejected stretch) the lines break instead of bridging the hole.
    holes = _holes(t)
    t_broken = np.insert(t, holes, np.nan)
    regimes_broken = tuple(np.insert(np.array(regimes, dtype=object), holes, "").tolist())
    curves = []
    for panel, label, key, color, line in TIMESERIES_CURVES:
        y = np.where(squeal, np.array([_value(r, key) for r in windows]), np.nan)
        if np.isfinite(y).any():
            curves.append(Curve(f"{label} [{key.rsplit('[', 1)[-1]}", t_broken, np.insert(y, holes, np.nan),
                                panel=panel, color=color, line=line, marker="." if line == "-" else "",
                                extra=regimes_broken))
    return curves


def _timeseries_panels(x_label: str) -> tuple[Panel, ...]:
    """Frequency, amplitude, power and normal force over time, each with its legend outside."""
    return (
        Panel("squeal frequency", x_label, "frequency f [Hz]", legend_location="outside"),
        Panel("wheel vibration amplitude at the damper", x_label, "displacement amplitude X0 [m]",
              legend_location="outside"),
        Panel("dissipated power", x_label, "power P [W]", legend_location="outside"),
        Panel("normal force", x_label, "normal force N [N]", legend_location="outside"),
    )


def report_timeseries(records: Sequence, title: str = "", origin_ns: int | None = None) -> FigureData:
    """Time series of a replay's ``/diagnostics``: squeal frequency, amplitude, predicted power, optimal normal force.

    Parameters
    ----------
    records : sequence of DiagnosticRecord
        As :func:`frictiondamper_ros.replay.read_diagnostics` returns them (objects with ``stamp_ns`` and
        ``values``, the node's key/value strings). Only analysed windows (``kind`` = "window") are plotted; the
        numbers of windows without squeal are left out (gaps), as the node publishes none for them.
    title : str
        Figure title suffix (e.g. the bag's name).
    origin_ns : int, optional
        The time origin [ns since the epoch]: the recording's start
        (:func:`~frictiondamper_ros.analysis.diagnostics.recording_start`), as every summary gives times; default
        the first window (the axis label says which).
    """
    windows = [r for r in records if r.values.get(keys.KIND, "window") == "window"]
    origin = origin_ns if origin_ns is not None else (windows[0].stamp_ns if windows else 0)
    x_label = "time since the recording's start t [s]" if origin_ns is not None else "time since the first window t [s]"
    squealing = any(_predicted(r) for r in windows)
    notes = () if squealing else ("no squeal window with a damper prediction",)
    return FigureData(
        key="report_timeseries",
        title="Squeal and predicted damper dissipation" + (f" — {title}" if title else ""),
        panels=_timeseries_panels(x_label),
        curves=tuple(_timeseries_curves(windows, origin)),
        x_name="t [s]",
        y_name="value [unit in the curve name]",
        extra_name="regime",
        size=(12.0, 10.0),
        layout=(4, 1),
        notes=notes,
    )


class _WindowGroup(NamedTuple):
    """The squeal windows of one wheel mode, at their median r, ζ, γ, with the optimum and full stick there."""

    windows: list
    r: float
    zeta: float
    gamma: float
    best: FrictionOptimum
    full_stick: float


def _mode_groups(predicted: list) -> list[list]:
    """One group per squealing mode: sorted by r, a new group where r jumps by more than 2 %."""
    groups: list[list] = []
    for record in sorted(predicted, key=lambda g: _value(g, "frequency_ratio")):
        r = _value(record, "frequency_ratio")
        if groups and r <= 1.02 * _value(groups[-1][-1], "frequency_ratio") + 1e-3:
            groups[-1].append(record)
        else:
            groups.append([record])
    return groups


def _window_group(windows: list) -> _WindowGroup:
    """The group's median r, ζ, γ, the optimum there (physics core) and the f_s of full stick."""
    r = float(np.median([_value(g, "frequency_ratio") for g in windows]))
    zeta = float(np.median([_value(g, "damping_ratio") for g in windows]))
    gamma = float(np.median([_value(g, "friction_ratio") for g in windows]))
    best = optimal_friction(gamma, r, zeta)
    full_stick = evaluate_frictions(np.array([best.friction_opt]), gamma, r, zeta)[0].full_stick_threshold
    return _WindowGroup(windows, r, zeta, gamma, best, full_stick)


def _group_chart(group: _WindowGroup, color: int, f_top: float, points: int,
                 origin: int) -> tuple[list[Curve], Marker]:
    """e_d(f_s) at the group's r, ζ, γ (both branches where uncertain), its windows' points and its optimum."""
    f_points = np.array([_value(g, "normalized_friction") for g in group.windows])
    e_points = np.array([_value(g, "normalized_energy") for g in group.windows])
    frictions = np.linspace(0.0, f_top, points)[1:]
    results = evaluate_frictions(frictions, group.gamma, group.r, group.zeta)
    lower = np.array([e.e_d for e in results])
    upper = np.array([e.sliding.e_d if e.sliding is not None else np.nan for e in results])
    label = f"r = {group.r:.3g}, ζ = {group.zeta:.3g}, γ = {group.gamma:.3g}"
    curves = [Curve(f"e_d(f_s) at {label}", frictions, lower, color=color, extra=tuple(e.regime for e in results))]
    if np.isfinite(upper).any():
        curves.append(Curve(f"uncertain band, sliding branch at {label}", frictions, upper, color=color,
                            line="--", extra=tuple(e.regime for e in results)))
    outside = int(np.sum(f_points > f_top))
    count = f"{len(group.windows)} windows" + (f", {outside} beyond f_s = {f_top:.3g}" if outside else "")
    curves.append(Curve(f"squeal windows at {label} ({count})", f_points, e_points, color=color, line="",
                        marker="o",
                        extra=tuple(f"t = {(g.stamp_ns - origin) / 1e9:.3f} s, {g.values.get('regime', '')}"
                                    for g in group.windows)))
    best = group.best
    marker = Marker(f"optimum at {label}: f_s = {best.friction_opt:.4g}, e_d = {best.e_d_max:.4g}", "point",
                    x=best.friction_opt, y=best.e_d_max, color=color, symbol="*")
    return curves, marker


def report_operating_points(records: Sequence, points: int = 201, max_groups: int = 3,
                            title: str = "", origin_ns: int | None = None) -> FigureData | None:
    """The squeal windows' operating points (f_s, e_d) on Fig. 5-type curves e_d(f_s) at the run's (r, ζ, γ).

    Windows are grouped by their frequency ratio r (to two decimals: one group per squealing wheel mode); each group
    (the ``max_groups`` largest) gets the curve of :func:`~frictiondamper_ros.physics.solve_steady_state` at its median
    r, ζ, γ — both branches where the regime is uncertain — its optimum
    (:func:`~frictiondamper_ros.physics.optimal_friction`) and its windows' points. Returns None without any
    prediction.

    Raises
    ------
    ValueError
        If ``points`` < 5 or ``max_groups`` < 1 (or either is not an integer).
    """

    points = check_points(points)
    if isinstance(max_groups, bool) or not isinstance(max_groups, int | np.integer) or max_groups < 1:
        raise ValueError(f"max_groups must be an integer in [1, inf), got {max_groups!r}")
    predicted = [r for r in records
                 if _predicted(r) and all(math.isfinite(_value(r, key)) for key in OPERATING_POINT_KEYS)]
    if not predicted:
        return None
    origin = origin_ns if origin_ns is not None else min(r.stamp_ns for r in records)  # the windows' "t = ..."
    groups = _mode_groups(predicted)
    chosen = [sorted(g, key=lambda item: item.stamp_ns) for g in sorted(groups, key=len, reverse=True)[:max_groups]]
    notes = []
    if len(groups) > max_groups:
        notes.append(f"{len(groups) - max_groups} smaller groups of windows (other frequency ratios) not drawn")
    # The curves span 0 … 1.2 × full stick (f_s beyond it dissipates nothing); windows further out (a stuck damper at
    # a small amplitude has a large f_s) stay in the CSV but outside the drawn range, and are counted in the legend.
    window_groups = [_window_group(group) for group in chosen]
    f_top = 1.2 * max(max(g.full_stick, g.best.friction_opt) for g in window_groups)
    curves: list[Curve] = []
    markers: list[Marker] = []
    for index, group in enumerate(window_groups):
        group_curves, marker = _group_chart(group, index, f_top, points, origin)
        curves += group_curves
        markers.append(marker)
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
