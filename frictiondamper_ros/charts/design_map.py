"""The dimensional design map of one damper at one squeal: power versus normal force and versus natural frequency.

Every value is :func:`~frictiondamper_ros.physics.dimensional.predict`; nothing is retyped here.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from frictiondamper_ros.charts.figure_data import (
    Curve,
    FigureData,
    Marker,
    Panel,
    check_points,
)
from frictiondamper_ros.physics.dimensional import predict


def _excitation_text(excitation) -> str:
    return (f"squeal {excitation.frequency:g} Hz, X0 = {excitation.displacement_amplitude:.4g} m "
            f"({excitation.acceleration_amplitude:.4g} m/s²)")


def _damper_text(damper) -> str:
    return (f"m = {damper.mass:g} kg, fn = {damper.natural_frequency:g} Hz, ζ = {damper.damping_ratio:g}, "
            f"μs = {damper.static_friction_coefficient:g}, μd = {damper.dynamic_friction_coefficient:g}")


def _normal_forces(design, normal_force: float, points: int) -> np.ndarray:
    """Normal forces [N] of the sweep: up to 1.15 × the largest force of interest, the optimum and design included."""
    top = 1.15 * max(design.full_stick_normal_force, design.optimal_normal_force, normal_force)
    forces = np.linspace(0.0, top, points)[1:]
    return np.unique(np.concatenate([forces, [design.optimal_normal_force, normal_force]]))


def _normal_force_markers(design, normal_force: float) -> list[Marker]:
    """The optimum, the design force, the full-stick force and (if any) the onset of continuous sliding."""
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
    return markers


def _power_by_normal_force(damper, excitation, normal_force: float, design, points: int) -> FigureData:
    """``design_map_normal_force``: power versus normal force, both branches where the regime is uncertain."""
    forces = _normal_forces(design, normal_force, points)
    results = [predict(damper, excitation, float(n)) for n in forces]
    power = np.array([p.power for p in results])
    upper = np.array([np.nan if p.sliding_power is None else p.sliding_power for p in results])
    curves = [Curve("power P(N)", forces, power, color=0, extra=tuple(p.regime for p in results))]
    if np.isfinite(upper).any():
        curves.append(Curve("uncertain band: continuous-sliding branch (dynamic arrest)", forces, upper, color=0,
                            line="--", extra=tuple(p.regime for p in results)))
    return FigureData(
        key="design_map_normal_force",
        title=f"Design map — dissipated power vs normal force; {_excitation_text(excitation)}",
        panels=(Panel(_damper_text(damper), "normal force N [N]", "dissipated power P [W]",
                      x_limits=(0.0, float(forces[-1])), legend_location="outside"),),
        curves=tuple(curves),
        markers=tuple(_normal_force_markers(design, normal_force)),
        x_name="normal_force [N]",
        y_name="power [W]",
        extra_name="regime",
        size=(11.0, 5.0),
    )


def _natural_frequencies(damper, excitation, points: int) -> np.ndarray:
    """Ring natural frequencies [Hz] of the sweep: 0 … 0.99 × the squeal frequency, the damper's own included."""
    frequencies = np.linspace(0.0, 0.99 * excitation.frequency, points)
    frequencies = np.unique(np.concatenate([frequencies, [damper.natural_frequency]]))
    return frequencies[frequencies < excitation.frequency]


def _power_by_natural_frequency(damper, excitation, normal_force: float, design, points: int) -> FigureData:
    """``design_map_natural_frequency``: power at the design force and maximum power versus the ring's fn."""
    frequencies = _natural_frequencies(damper, excitation, points)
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
    return FigureData(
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
    points = check_points(points if points is not None else (21 if coarse else 161))
    design = predict(damper, excitation, normal_force)
    return (_power_by_normal_force(damper, excitation, normal_force, design, points),
            _power_by_natural_frequency(damper, excitation, normal_force, design, points))
