"""Regime thresholds in f_s of a damper (γ, r, ζ): onset of continuous sliding, of the uncertain band, full stick.

Closed forms where the paper gives them (r < 1): Eq. (8) at r = 0, Eq. (38), f_s2 of Eq. (A.8) and f_s1 of Eq. (A.5)
(generalized to r > 0 in :mod:`~frictiondamper_ros.physics.closed_forms`); for r ≥ 1 the onset of sliding by bisection
on the exact simulator (:func:`regime_boundaries`). Full stick is √((1 − r²)² + (2ζr)²) (Eq. 2).

References
----------
I. López, J. M. Busturia, H. Nijmeijer, "Energy dissipation of a friction damper", J. Sound Vib. 278 (2004) 539–561.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import NamedTuple

from frictiondamper_ros.physics import closed_forms as smd
from frictiondamper_ros.physics.closed_forms import moving_base
from frictiondamper_ros.physics.parameters import OperatingPoint, require_in_range
from frictiondamper_ros.physics.simulation.periodic_orbits import PeriodicOrbitNotFoundError, periodic_orbit

__all__ = ["UNKNOWN_THRESHOLDS", "RegimeBoundaries", "RegimeThresholds", "regime_boundaries", "regime_thresholds"]

#: Closed forms are used below this frequency ratio (the paper's range, Sec. 2.1).
PAPER_MAX_RATIO = smd.PAPER_MAX_RATIO


class RegimeThresholds(NamedTuple):
    """The thresholds an :class:`~.evaluation.Evaluation` reports (see its attributes of the same names).

    ``friction``: onset of continuous sliding (Eq. 8 / 38, f_s2 of Eq. A.8); ``stick_slip``: f_s1 (Eq. A.5);
    ``sliding_branch``: f_r,th / γ; ``full_stick``: √((1 − r²)² + (2ζr)²). None where not known or not computed.
    """

    friction: float | None
    stick_slip: float | None
    sliding_branch: float | None
    full_stick: float


#: No thresholds known: for results whose thresholds are not reported (the r ≥ 1 optimum search).
UNKNOWN_THRESHOLDS = RegimeThresholds(None, None, None, math.inf)


@functools.lru_cache(maxsize=4096)
def _stick_slip_threshold_cached(gamma: float, r: float, zeta: float) -> float | None:
    try:
        return smd.stick_slip_threshold(gamma, r, zeta)
    except smd.ClosedFormError:
        return None


def _regime_thresholds(point: OperatingPoint, with_fs1: bool) -> RegimeThresholds:
    full = smd.full_stick_threshold(point.r, point.zeta)
    if point.r >= PAPER_MAX_RATIO:
        return RegimeThresholds(None, None, None, full)
    if point.r == 0.0:
        f_s2 = moving_base.sliding_threshold(point.gamma)
        f_th = moving_base.FRICTION_THRESHOLD
    else:
        f_s2 = smd.sliding_threshold(point.gamma, point.r, point.zeta)
        f_th = f_s2 if point.gamma == 1.0 else smd.friction_threshold(point.r, point.zeta)
    if point.gamma == 1.0:
        f_s1 = f_s2
    elif with_fs1:
        f_s1 = _stick_slip_threshold_cached(point.gamma, point.r, point.zeta)
    else:
        f_s1 = None
    return RegimeThresholds(f_s2, f_s1, f_th / point.gamma, full)




def regime_thresholds(point: OperatingPoint, with_fs1: bool) -> RegimeThresholds:
    """:class:`RegimeThresholds` of ``point``'s damper (γ, r, ζ); f_s1 (a root search of ~1 ms) only ``with_fs1``.
    Cached per (γ, r, ζ, with_fs1): every evaluation of a damper asks for the same ones."""
    return _cached_regime_thresholds(point.gamma, point.r, point.zeta, with_fs1)


@functools.lru_cache(maxsize=4096)
def _cached_regime_thresholds(gamma: float, r: float, zeta: float, with_fs1: bool) -> RegimeThresholds:
    return _regime_thresholds(OperatingPoint(1.0, gamma, r, zeta), with_fs1)


@dataclass(frozen=True)
class RegimeBoundaries:
    """Regime boundaries in f_s for a damper (γ, r, ζ), from closed forms or from the simulator.

    Attributes
    ----------
    sliding_onset : float
        f_s below which a damper at rest settles in continuous sliding (static arrest): Eq. (38) / (A.8) for r < 1.
    full_stick : float
        √((1 − r²)² + (2ζr)²): at and above it a damper at rest never slips.
    method : str
        "closed form" or "numerical (bisection on the simulator)".
    """

    sliding_onset: float
    full_stick: float
    method: str


@functools.lru_cache(maxsize=256)
def _regime_boundaries(gamma: float, r: float, zeta: float) -> RegimeBoundaries:
    full = smd.full_stick_threshold(r, zeta)
    if r < PAPER_MAX_RATIO:
        onset = moving_base.sliding_threshold(gamma) if r == 0.0 else smd.sliding_threshold(gamma, r, zeta)
        return RegimeBoundaries(min(onset, full), full, "closed form")

    def sliding(f: float) -> bool:
        try:
            return periodic_orbit(OperatingPoint(f, gamma, r, zeta), arrest="static").regime == "sliding"
        except PeriodicOrbitNotFoundError:
            return False

    low, high = 0.0, full
    if not sliding(1e-6 * full):
        return RegimeBoundaries(0.0, full, "numerical (bisection on the simulator)")
    low = 1e-6 * full
    while high - low > 1e-10 * full:
        mid = 0.5 * (low + high)
        if sliding(mid):
            low = mid
        else:
            high = mid
    return RegimeBoundaries(low, full, "numerical (bisection on the simulator)")


def regime_boundaries(gamma: float = 1.0, r: float = 0.0, zeta: float = 0.0) -> RegimeBoundaries:
    """Onset of continuous sliding and of full stick in f_s (the thresholds of Eqs. 8, 38, A.8 generalized).

    Closed form for r < 1. For r ≥ 1 the onset of sliding is found by bisection (to 1e-10 relative) on the regime
    of the simulator's steady state from rest, assuming a single sliding/non-sliding boundary (as the simulations
    show for r ≤ 3); about 35 shootings, tens of milliseconds, cached per (γ, r, ζ).
    """
    gamma = require_in_range("gamma", gamma, 0.0, 1.0, low_inclusive=False)
    r = require_in_range("ratio", r, 0.0, math.inf)
    zeta = require_in_range("damping_ratio", zeta, 0.0, 1.0, high_inclusive=False)
    return _regime_boundaries(gamma, r, zeta)


