"""The non-dimensional operating point of the damper model and its validation.

Symbols (López, Busturia & Nijmeijer 2004; non-dimensional time τ = ω0 t, displacement x = x2 / X0):

- ``f_s``   normalized static friction force μs N / (m ω0² X0), Eq. (A.1); equals f_r of Eq. (2) when γ = 1.
- ``gamma`` ratio of dynamic to static friction γ = μd / μs, Eq. (A.1), in (0, 1].
- ``r``     frequency ratio ωn / ω0 of the damper's natural frequency to the excitation frequency, Sec. 4.
- ``zeta``  viscous damping ratio ζ = c / (2 m ωn) of the damper, Sec. 4, in [0, 1).

With these, the relative motion obeys x'' + 2ζ r x' + r² x = γ f_s sign(cos τ − x') while slipping, and
x' = cos τ while sticking, which holds as long as |−sin τ + 2ζ r cos τ + r² x| ≤ f_s (errata box of the paper).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from frictiondamper_ros.errors import InputError


def require_finite(name: str, value: float) -> float:
    """Return ``value`` as a float, or raise InputError naming ``name`` if it is not a finite number."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a finite number, got {value!r}") from None
    if not math.isfinite(number):
        raise InputError(f"{name} must be a finite number, got {value!r}")
    return number


def interval_text(low: float, high: float, *, low_inclusive: bool, high_inclusive: bool, unit: str = "") -> str:
    """``"[0, 1)"``-style text of an interval (an infinite end is always open), followed by the unit if any."""
    opening = "[" if low_inclusive and math.isfinite(low) else "("
    closing = "]" if high_inclusive and math.isfinite(high) else ")"
    return f"{opening}{low:g}, {high:g}{closing}" + (f" {unit}" if unit else "")


def require_in_range(
    name: str,
    value: float,
    low: float,
    high: float,
    *,
    low_inclusive: bool = True,
    high_inclusive: bool = True,
    unit: str = "",
) -> float:
    """Return ``value`` as a float if it is finite and lies in the interval, else raise InputError naming both.

    The one validation message of the project: ``"damping_ratio must be in [0, 1), got 1.2"``, with the unit after
    the interval where there is one (``"mass must be in (0, inf) kg, got -1"``), and ``"must be a number in ..."``
    for a value that is not a number at all.
    """
    try:
        number = float(value)
    except (TypeError, ValueError):
        interval = interval_text(low, high, low_inclusive=low_inclusive, high_inclusive=high_inclusive, unit=unit)
        raise InputError(f"{name} must be a number in {interval}, got {value!r}") from None
    above = number >= low if low_inclusive else number > low
    below = number <= high if high_inclusive else number < high
    if not (above and below and math.isfinite(number)):
        interval = interval_text(low, high, low_inclusive=low_inclusive, high_inclusive=high_inclusive, unit=unit)
        raise InputError(f"{name} must be in {interval}, got {value!r}")
    return number


@dataclass(frozen=True)
class OperatingPoint:
    """One non-dimensional operating point (f_s, γ, r, ζ) of the ring-damper model, validated on construction.

    Parameters
    ----------
    f_s : float
        Normalized static friction force μs N / (m ω0² X0), Eq. (A.1); > 0.
    gamma : float
        Dynamic-to-static friction ratio μd / μs, Eq. (A.1); in (0, 1].
    r : float
        Frequency ratio ωn / ω0; ≥ 0 (r = 0 is the mass on a moving base of Sec. 3).
    zeta : float
        Damping ratio of the damper; in [0, 1).
    """

    f_s: float
    gamma: float = 1.0
    r: float = 0.0
    zeta: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "f_s", require_in_range("friction", self.f_s, 0.0, math.inf, low_inclusive=False))
        object.__setattr__(
            self, "gamma", require_in_range("gamma", self.gamma, 0.0, 1.0, low_inclusive=False)
        )
        object.__setattr__(self, "r", require_in_range("ratio", self.r, 0.0, math.inf))
        object.__setattr__(
            self, "zeta", require_in_range("damping_ratio", self.zeta, 0.0, 1.0, high_inclusive=False)
        )

    @property
    def f_d(self) -> float:
        """Normalized dynamic friction force γ f_s, Eq. (A.1)."""
        return self.gamma * self.f_s
