"""Charts of a calibration (``frictiondamper calibrate --plot DIR``): the fit, as a user would rather look than read.

- ``calibration_fit.png``: log amplitude against time, the windows with their 1-σ, each event's fitted onset growth
  and its plateaus' levels;
- ``calibration_forces.png``: the calibrated model's residual amplitude X_res(N) against the normal force, with the
  observed plateaus at the forces applied.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from frictiondamper_ros.charts.drawing import require_matplotlib
from frictiondamper_ros.charts.figure_data import DPI
from frictiondamper_ros.physics.coupled import KnownParameters, onset_amplitude, suppression_point

__all__ = ["draw_calibration"]

#: Forces of the X_res(N) curve, relative to the smallest and largest applied [-], and their count.
_FORCE_SPAN, _FORCE_POINTS = (0.3, 3.0), 25


def _figure(rows: int):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(8, 3.5 * rows), dpi=DPI)
    FigureCanvasAgg(figure)
    return figure


def _draw_fit(calibrated, known: KnownParameters, path: Path) -> Path:
    series, calibration = calibrated.series, calibrated.calibration
    figure = _figure(1)
    axis = figure.add_subplot(1, 1, 1)
    axis.errorbar(series.time, series.amplitude * 1e9, yerr=series.amplitude_sigma * 1e9, fmt=".", markersize=3,
                  color="#7f7f7f", label="windows (±1 σ)")
    for k, event in enumerate(calibration.events):
        if event.onset_fit is not None:
            first, last, log_x0 = event.onset_fit
            t = np.linspace(first, last, 100)
            x = onset_amplitude(known, event.negative_damping.value, log_x0, t - first)
            axis.plot(t, x * 1e9, color="#d62728", label=f"event {k}: onset, ζ_n = {event.negative_damping.value:.4g}")
        for plateau in event.plateaus:
            axis.hlines(plateau.amplitude * 1e9, plateau.start, plateau.end, color="#1f77b4", linewidth=2.0,
                        label=f"plateau at {plateau.normal_force:.4g} N: μs = {plateau.static_friction.value:.3g}")
    axis.set_yscale("log")
    axis.set_xlabel("time [s]")
    axis.set_ylabel("displacement amplitude [nm]")
    axis.set_title(f"calibration fit: {calibration.fit.status}")
    axis.grid(True, alpha=0.3)
    axis.legend(fontsize="small")
    figure.tight_layout()
    figure.savefig(path)
    return path


def _draw_forces(calibrated, known: KnownParameters, path: Path) -> Path | None:
    calibration = calibrated.calibration
    mu, zeta = calibration.static_friction, calibration.negative_damping
    plateaus = [p for e in calibration.events for p in e.plateaus]
    if not plateaus or not (mu.value == mu.value and zeta.value == zeta.value):  # NaN: nothing calibrated
        return None
    applied = [p.normal_force for p in plateaus]
    forces = np.geomspace(_FORCE_SPAN[0] * min(applied), _FORCE_SPAN[1] * max(applied), _FORCE_POINTS)
    residual = [suppression_point(known.system(zeta.value, mu.value, float(n)), float(n), points=81)
                .residual_amplitude for n in forces]
    figure = _figure(1)
    axis = figure.add_subplot(1, 1, 1)
    axis.plot(forces, np.array(residual) * 1e9, color="#1f77b4",
              label=f"calibrated X_res(N): μs = {mu.value:.3g} ({mu.status})")
    axis.errorbar(applied, [p.amplitude * 1e9 for p in plateaus], yerr=[p.amplitude_sigma * 1e9 for p in plateaus],
                  fmt="o", color="#d62728", markerfacecolor="none", label="observed plateaus")
    axis.set_xscale("log")
    axis.set_yscale("log")
    axis.set_xlabel("normal force [N]")
    axis.set_ylabel("residual amplitude [nm]")
    axis.grid(True, alpha=0.3)
    axis.legend(fontsize="small")
    figure.tight_layout()
    figure.savefig(path)
    return path


def draw_calibration(calibrated, known: KnownParameters, folder: str | Path) -> list[Path]:
    """Both charts of a :class:`~frictiondamper_ros.analysis.calibration.RecordingCalibration` into ``folder``
    (created); the forces chart only when μs and ζ_n were calibrated. Returns the paths written."""
    require_matplotlib()
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    written = [_draw_fit(calibrated, known, folder / "calibration_fit.png")]
    forces = _draw_forces(calibrated, known, folder / "calibration_forces.png")
    return written + ([forces] if forces is not None else [])
