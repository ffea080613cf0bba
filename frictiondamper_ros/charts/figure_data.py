"""What a chart is, independent of how it is drawn: curves, marked points and panels as numpy arrays with labels.

A :class:`FigureData` is what :mod:`.drawing` renders and what :func:`write_figure_csv` writes (one row per plotted
point, reference lines and marked points included), so the CSV and the PNG cannot disagree. The builders live beside it:
:mod:`.figures` (the paper's figures), :mod:`.design_map`, :mod:`.report`, :mod:`.suppression`, :mod:`.fleet`.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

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
    x_ticks: tuple[tuple[float, str], ...] = ()  # (position, label) of each x tick, when they name things
    x_integer: bool = False  # x counts things (a rank): ticks at integers only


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


def write_figure_csv(figure: FigureData, path: str | Path) -> Path:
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



def check_points(points: int, minimum: int = 5) -> int:
    if isinstance(points, bool) or not isinstance(points, int | np.integer) or points < minimum:
        raise ValueError(f"points must be an integer in [{minimum}, inf), got {points!r}")
    return int(points)


