"""The fleet view of a results dataset: where and how often it squeals, and what the dampers would do there.

Pure functions of plain data (the summary rows as dicts, the squeal windows as arrays; see
:func:`frictiondamper_ros.analysis.results.read_results`), returning :class:`FigureData` like the other charts:

- ``fleet_occurrence``: squeal windows by frequency (all recordings), and each recording's squeal fraction (most
  squealing first), the failed recordings marked;
- ``fleet_distributions``: predicted power and optimal normal force over every squeal window, median and 95th
  percentile marked.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from frictiondamper_ros.charts.figure_data import Curve, FigureData, Marker, Panel

#: Statuses of rows without a squeal fraction, marked at zero after the ranked ones.
NOT_ANALYSED = ("failed", "unanalysable")
#: Up to this many recordings the rank axis names them; beyond, it numbers them (integers).
MAX_NAMED_RECORDINGS = 30


def _histogram(values: np.ndarray, width: float | None, label: str, panel: int, color: int,
               bins: int = 40) -> Curve | None:
    """A histogram as a stair curve (counts per bin, closed at zero on both ends); None without values."""
    values = values[np.isfinite(values)]
    if values.size == 0:
        return None
    low, high = float(values.min()), float(values.max())
    if width is not None:
        edges = np.arange(np.floor(low / width) * width, high + width, width)
    else:
        edges = np.linspace(low, high if high > low else low + 1.0, bins + 1)
    if edges.size < 2:
        edges = np.array([low, low + (width or 1.0)])
    counts, edges = np.histogram(values, bins=edges)
    x = np.repeat(edges, 2)
    y = np.concatenate([[0.0], np.repeat(counts.astype(float), 2), [0.0]])
    return Curve(label, x, y, panel=panel, color=color, line="-")


def _quantile_markers(values: np.ndarray, unit: str, panel: int) -> list[Marker]:
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return []
    median, p95 = np.percentile(finite, [50, 95])
    return [Marker(f"median {median:.4g} {unit}", "vline", x=float(median), panel=panel, color=-1),
            Marker(f"95th percentile {p95:.4g} {unit}", "vline", x=float(p95), panel=panel, color=3)]


def fleet_occurrence(rows: Sequence[Mapping[str, Any]], windows: Mapping[str, np.ndarray], *,
                     frequency_bin: float = 50.0) -> FigureData:
    """Squeal occurrence by frequency and by recording.

    Parameters
    ----------
    rows : sequence of mapping
        Summary rows (``recording``, ``status``, ``squeal_fraction``, ...), one per recording.
    windows : mapping of str to array
        Columns of the squeal windows with a prediction: ``mode0_frequency_hz`` (and ``mode1_frequency_hz``).
    frequency_bin : float
        Width of the frequency bins [Hz].
    """
    curves = []
    for index, column in enumerate(("mode0_frequency_hz", "mode1_frequency_hz")):
        values = np.asarray(windows.get(column, np.array([])), dtype=float)
        curve = _histogram(values, frequency_bin, f"mode {index} (strongest first)", 0, index)
        if curve is not None:
            curves.append(curve)
    analysed = [row for row in rows if row["status"] not in NOT_ANALYSED and row.get("squeal_fraction") is not None]
    analysed.sort(key=lambda row: row["squeal_fraction"], reverse=True)
    if analysed:
        curves.append(Curve("squeal fraction", np.arange(1, len(analysed) + 1),
                            np.array([row["squeal_fraction"] for row in analysed]), panel=1, color=0, line="",
                            marker="o", extra=tuple(row["recording"] for row in analysed)))
    ranked = list(analysed)
    notes = []
    for status, color, marker in (("unanalysable", 1, "s"), ("failed", 3, "x")):
        marked = [row for row in rows if row["status"] == status]
        if marked:
            start = len(ranked) + 1
            curves.append(Curve(f"{status} ({len(marked)})", np.arange(start, start + len(marked)),
                                np.zeros(len(marked)), panel=1, color=color, line="", marker=marker,
                                extra=tuple(row["recording"] for row in marked)))
            notes.append(f"{len(marked)} recording(s) {status}")
            ranked += marked
    names = tuple((float(rank), str(row["recording"])) for rank, row in enumerate(ranked, 1)) \
        if len(ranked) <= MAX_NAMED_RECORDINGS else ()
    if not windows.get("mode0_frequency_hz", np.array([])).size:
        notes.append("no squeal window with a damper prediction in the fleet")
    return FigureData(
        key="fleet_occurrence",
        title=f"Squeal occurrence over {len(rows)} recordings",
        panels=(Panel(f"squeal windows by frequency ({frequency_bin:g} Hz bins)", "frequency f [Hz]",
                      "squeal windows [-]"),
                Panel("squeal fraction by recording (most squealing first)",
                      "recording" if names else "recording rank [-]", "squeal windows / windows [-]",
                      y_limits=(-0.05, 1.05), x_ticks=names, x_integer=True)),
        curves=tuple(curves),
        x_name="x", y_name="y", extra_name="recording", size=(12.0, 5.0), layout=(1, 2), notes=tuple(notes),
    )


def fleet_distributions(windows: Mapping[str, np.ndarray]) -> FigureData:
    """Distributions of the predicted power and of the optimal normal force over the fleet's squeal windows."""
    power = np.asarray(windows.get("power_w", np.array([])), dtype=float)
    force = np.asarray(windows.get("optimal_normal_force_n", np.array([])), dtype=float)
    curves = [c for c in (_histogram(power, None, "predicted power P", 0, 0),
                          _histogram(force, None, "optimal normal force", 1, 2)) if c is not None]
    return FigureData(
        key="fleet_distributions",
        title=f"Predicted damper dissipation over {np.isfinite(power).sum()} squeal windows",
        panels=(Panel("dissipated power at the fitted normal force", "power P [W]", "squeal windows [-]"),
                Panel("normal force of maximum dissipation", "normal force N [N]", "squeal windows [-]")),
        curves=tuple(curves),
        markers=(*_quantile_markers(power, "W", 0), *_quantile_markers(force, "N", 1)),
        x_name="x", y_name="squeal windows", size=(12.0, 5.0), layout=(1, 2),
        notes=() if curves else ("no squeal window with a damper prediction in the fleet",),
    )
