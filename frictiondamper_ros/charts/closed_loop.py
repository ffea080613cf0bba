"""Chart of a closed-loop run: wheel amplitude, forces and ring power against time from enabling control."""

from __future__ import annotations

from pathlib import Path

from frictiondamper_ros.charts.drawing import require_matplotlib
from frictiondamper_ros.charts.figure_data import DPI


def render_closed_loop(summary, detection_amplitude: float, path: str | Path, forecast=None) -> Path:
    """Three panels (amplitude on a log axis with the detection amplitude and the forecast, applied and commanded
    force, true and predicted ring power) of a :class:`~frictiondamper_ros.scenario.closed_loop.ClosedLoopSummary`;
    PNG at ``path``."""
    require_matplotlib()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, (amplitude, force, power) = plt.subplots(3, 1, sharex=True, figsize=(8, 8), dpi=DPI)
    amplitude.semilogy(summary.time, summary.amplitude * 1e6, label="rig: wheel amplitude")
    if forecast is not None:
        amplitude.semilogy(forecast.time, forecast.amplitude * 1e6, "--", label="energy-balance forecast")
    amplitude.axhline(detection_amplitude * 1e6, color="grey", linestyle=":", label="detection amplitude")
    amplitude.axvline(summary.suppression_time, color="red", linewidth=0.8,
                      label=f"suppressed after {summary.suppression_time:.2f} s")
    amplitude.set_ylabel("amplitude [µm]")
    force.plot(summary.time, summary.applied_force, label="applied (rig)")
    force.step(summary.command_time, summary.command, where="post", label="command (monitor)")
    force.set_ylabel("normal force [N]")
    power.plot(summary.time, summary.ring_power, label="rig: true ring power")
    power.plot(summary.window_time, summary.predicted_power, ".", markersize=3, label="monitor: predicted power")
    power.set_ylabel("power [W]")
    power.set_xlabel("time from enabling control [s]")
    for axis in (amplitude, force, power):
        axis.axvline(0.0, color="black", linewidth=0.8)
        axis.grid(True, alpha=0.3)
        axis.legend(fontsize="small")
    figure.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path)
    plt.close(figure)
    return path
