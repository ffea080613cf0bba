"""Drawing of :class:`~frictiondamper_ros.charts.figure_data.FigureData` as PNG, headless.

matplotlib is an optional dependency (the ``plot`` extra) and is imported only inside :func:`render`, through
its object-oriented API and the Agg canvas (no pyplot, no GUI backend, no global state). A PNG is exactly
``FigureData.size × DPI`` pixels (no tight bounding box).
"""

from __future__ import annotations

import math
from pathlib import Path

from frictiondamper_ros.charts.figure_data import DPI, Curve, FigureData, Marker, Panel
from frictiondamper_ros.errors import MissingDependencyError

#: The message shown when matplotlib is not installed.
MISSING_MATPLOTLIB = "matplotlib is needed for drawing: pip install 'frictiondamper_ros[plot]'"

#: Colour cycle (matplotlib's tab10, colour-blind friendlier than the old default); index -1 is black.
PALETTE = (
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf",
)


class MatplotlibMissingError(MissingDependencyError):
    """matplotlib cannot be imported; the message says how to install it."""


def require_matplotlib(alternative: str = "") -> None:
    """Raise :class:`MatplotlibMissingError` (with :data:`MISSING_MATPLOTLIB`, then ``alternative`` in brackets when
    given) unless matplotlib imports."""
    try:
        import matplotlib  # noqa: F401
        from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: F401
        from matplotlib.figure import Figure  # noqa: F401
    except ImportError:
        raise MatplotlibMissingError(MISSING_MATPLOTLIB + (f" ({alternative})" if alternative else "")) from None


def _color(index: int) -> str:
    return "black" if index < 0 else PALETTE[index % len(PALETTE)]


def _draw_curve(ax, curve: Curve) -> None:
    """One series: a line, markers only (open symbols) or both."""
    ax.plot(curve.x, curve.y, linestyle=curve.line or "none", marker=curve.marker or None,
            color=_color(curve.color), markersize=5 if curve.line else 6, linewidth=1.8,
            label=curve.label if curve.legend else "_nolegend_",
            markerfacecolor="none" if curve.marker and not curve.line else None)


def _draw_marker(ax, marker: Marker, key: str) -> None:
    """A reference line (dashed vertical, dotted horizontal) or a marked point, skipped if not finite."""
    color = _color(marker.color)
    if marker.kind == "vline":
        ax.axvline(marker.x, color=color, linestyle="--", linewidth=1.4, label=marker.label)
    elif marker.kind == "hline":
        ax.axhline(marker.y, color=color, linestyle=":", linewidth=1.2, label=marker.label)
    elif marker.kind == "point":
        if not (math.isfinite(marker.x) and math.isfinite(marker.y)):
            return
        ax.plot([marker.x], [marker.y], linestyle="none", marker=marker.symbol, color=color,
                markersize=11 if marker.symbol == "*" else 8, label=marker.label, zorder=5)
        if marker.annotate:
            ax.annotate(marker.label, (marker.x, marker.y), xytext=(6, 6), textcoords="offset points", fontsize=8)
    else:
        raise ValueError(f"{key}: unknown marker kind {marker.kind!r}")


def _style_axes(ax, panel: Panel) -> None:
    """The panel's title, axis labels, scales, limits and a light grid."""
    ax.set_title(panel.title, fontsize=11)
    ax.set_xlabel(panel.x_label)
    ax.set_ylabel(panel.y_label)
    ax.set_xscale(panel.x_scale)
    ax.set_yscale(panel.y_scale)
    if panel.x_limits is not None:
        ax.set_xlim(*panel.x_limits)
    if panel.y_limits is not None:
        ax.set_ylim(*panel.y_limits)
    if panel.x_ticks:
        ax.set_xticks([position for position, _ in panel.x_ticks], [label for _, label in panel.x_ticks],
                      rotation=60, ha="right", fontsize=7)
    elif panel.x_integer:
        from matplotlib.ticker import MaxNLocator

        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.grid(True, alpha=0.3)


def _legend_entries(ax) -> dict[str, object]:
    """The axes' legend handles by label, the first of each label kept."""
    handles, labels = ax.get_legend_handles_labels()
    unique = {}
    for handle, label in zip(handles, labels, strict=True):
        unique.setdefault(label, handle)
    return unique


def _panel_legend(ax, panel: Panel, entries: dict[str, object]) -> None:
    """The panel's own legend: right of the axes for ``"outside"``, else at its location (none if no entry)."""
    if entries and panel.legend_location == "outside":
        ax.legend(list(entries.values()), list(entries.keys()), loc="center left", bbox_to_anchor=(1.02, 0.5),
                  fontsize=8)
    elif entries:
        ax.legend(list(entries.values()), list(entries.keys()), loc=panel.legend_location, fontsize=7.5,
                  framealpha=0.85)


def render(figure: FigureData, path: str | Path) -> Path:
    """Draw ``figure`` into the PNG file ``path`` (``figure.pixel_size`` pixels at :data:`DPI`).

    Raises
    ------
    MatplotlibMissingError
        matplotlib is not installed.
    """
    require_matplotlib()
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    path = Path(path)
    rows, columns = figure.layout
    fig = Figure(figsize=figure.size, dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, columns, squeeze=False).ravel()
    if len(axes) < len(figure.panels):
        raise ValueError(f"{figure.key}: layout {figure.layout} has fewer axes than the {len(figure.panels)} panels")
    for curve in figure.curves:
        _draw_curve(axes[curve.panel], curve)
    for marker in figure.markers:
        _draw_marker(axes[marker.panel], marker, figure.key)
    shared: dict[str, object] = {}
    for ax, panel in zip(axes, figure.panels, strict=False):
        _style_axes(ax, panel)
        entries = _legend_entries(ax)
        if figure.legend == "figure":
            for label, handle in entries.items():
                shared.setdefault(label, handle)
        else:
            _panel_legend(ax, panel, entries)
    for ax in axes[len(figure.panels):]:
        ax.set_visible(False)
    if shared:
        fig.legend(list(shared.values()), list(shared.keys()), loc="outside lower center",
                   ncols=min(len(shared), 5), fontsize=9)
    fig.suptitle(figure.title, fontsize=12)
    fig.savefig(path, dpi=DPI, format="png")
    return path
