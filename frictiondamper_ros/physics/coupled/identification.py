"""Calibration: the ring's friction and each squeal's self-excitation, identified from the squeal itself (SI units).

Input: the monitor's per-window series of one recording (:class:`WindowSeries`: time, the dominant tone's
displacement amplitude with its CRLB σ, its frequency, the applied normal force) and what is configured
(:class:`KnownParameters`: the wheel mode, the van der Pol saturation velocity, the ring's mass, natural frequency,
damping ratio and friction ratio γ = μd/μs).

An *event* is a run of windows with a tone well above the noise. In it:

- **onset** — the windows before the amplitude first reaches half its first plateau. The ring is stuck, so the
  system is linear but for the van der Pol saturation: with u = X², du/dt = 2u (α − β u),

      α = (c_n − c_w − c) / (2 (M + m)),   β = ¾ c_n ω² / (2 (M + m) v_s²),   c_n = 2 ζ_n M ω_w,

  whose solution u(t) = α u₀ e^{2αt} / (α + β u₀ (e^{2αt} − 1)) is fitted to ln X by weighted least squares in
  (ζ_n, ln X₀): ζ_n of the event, its σ from the Gauss-Newton covariance. The stuck frequency
  √((K + k)/(M + m)) checks the configured masses.
- **plateaus** — at each applied force, the windows where ln X is steady. At a plateau the harmonic energy balance
  (:func:`~.balance.energy_surplus`, the loaded frequency included) vanishes: solved for μs (γ held) with the
  event's ζ_n, on the root whose limit cycle is stable. σ(μs) is propagated from σ(X_sat) and σ(ζ_n) by central
  differences.

Across events μs is the inverse-variance mean of the plateaus' values (the damper's property); their χ² (against
the noise alone: the balance's model error is common to the plateaus, so it cannot hide their disagreement) is the
goodness of fit together with the onset fits' normalised residuals. One plateau's X_sat fixes one combination of μs
and μd. Where plateaus weigh them differently (one on the break-away jump, where X_sat = μs N / (m ω² |1 − r²|)
whatever μd; one sliding, where it is μd that counts), μs and γ = μd/μs are fitted together from each plateau's
sensitivity ∂μs_i/∂γ, and μd is identified when γ is fixed to ± MAX_GAMMA_SIGMA; otherwise μd is γ μs held at the
configured ratio, and says so. Every number carries a status and a reason (:class:`Estimate`).

The plateaus alone cannot tell a friction law the model does not have: μs from X_sat at two forces fits any law
whose X_sat ∝ N. What does tell is that a rate-independent ring friction (Coulomb, any γ), with the van der Pol
input linear at the plateaus (:data:`HOMOGENEITY`), makes the equations of motion homogeneous in (X, N): the limit
cycle at λN is λ times the one at N, one μs and one *frequency* at every force. A friction with a velocity scale
(falling with the slip speed) moves both with the force. :class:`FrictionLawCheck` is the χ² of the plateaus' μs
(noise σ) and mean frequencies (σ from the windows' scatter) about their means, against the χ² quantile at
:data:`FALSE_ALARM`; above it the fit is poor and says "friction law mismatch". Measured (test/independent_wheels.py,
test_calibration_independent_wheels.py, 20 noise seeds): a ring falling 0.3 → 0.15 over 0.5 mm/s gives χ² 10.4–42
on 2 dof (limit 9.21), over 0.2 mm/s 40–89; the model's own rig (five wheels, γ 0.6–1, 100 runs) at most 7.1, the
independent integrator with Coulomb friction at most 4.8.

References: Feeny & Liang, JSV 195 (1996) (decrement of Coulomb plus viscous damping); Meehan & Liu, JSV 413 (2018)
(energy-balance squeal amplitude); López, Busturia & Nijmeijer, JSV 278 (2004) (the ring's dissipation).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import brentq, least_squares
from scipy.special import chdtri  # the χ² quantile: scipy.stats would cost the monitor 0.36 s of import

from frictiondamper_ros.errors import computation
from frictiondamper_ros.physics.coupled.balance import (
    closed_form_verdict,
    energy_surplus,
    free_squeal_amplitude,
    suppression_point,
)
from frictiondamper_ros.physics.coupled.model import CoupledSystem, SelfExcitation, Wheel
from frictiondamper_ros.physics.coupled.reaction import ClosedFormOutOfRangeError
from frictiondamper_ros.physics.dimensional import Damper

__all__ = [
    "CONSISTENT",
    "FALSE_ALARM",
    "HELD",
    "IDENTIFIED",
    "MIN_EVENT_SNR",
    "MISMATCH",
    "NOT_CHECKED",
    "NOT_IDENTIFIABLE",
    "POOR_FIT",
    "Calibration",
    "Estimate",
    "FitQuality",
    "FrictionLawCheck",
    "KnownParameters",
    "Plateau",
    "Predictions",
    "SquealEvent",
    "WindowSeries",
    "calibrated_predictions",
    "identify",
    "onset_amplitude",
]

IDENTIFIED, HELD, NOT_IDENTIFIABLE, POOR_FIT = "identified", "held", "not identifiable", "poor fit"
#: The friction-law check's statuses (:class:`FrictionLawCheck`).
CONSISTENT, MISMATCH, NOT_CHECKED = "consistent", "mismatch", "not checked"
#: A window counts as squeal when its amplitude exceeds this many CRLB σ.
MIN_EVENT_SNR = 8.0
#: Windows further apart than this many median hops split events.
EVENT_GAP_HOPS = 3.0
#: A force change larger than this fraction starts a new force segment.
FORCE_CHANGE = 0.01
#: A plateau: its last windows' ln X varies (max − min) by less than this.
PLATEAU_SPREAD = 0.06
MIN_PLATEAU_WINDOWS, MIN_ONSET_WINDOWS = 4, 4
#: A plateau's frequency σ is taken from the scatter of at least this many windows (from 4 it is itself uncertain by
#: ±40 %, which would make the friction-law check's false alarms several times its stated rate).
MIN_FREQUENCY_WINDOWS = 8
#: The onset must start at least this factor below the first plateau to show the growth.
MIN_ONSET_RANGE = 4.0
#: Onset χ²/dof (whitened by the windows' σ, after the overlap scaling) and stuck-frequency mismatch [-] beyond which
#: the fit is called poor. The onset's limit allows the growth law's own shape error: honest onsets measured at most
#: 2.6 (the rig, 100 runs) and 3.5 (the independent integrator, 20), a modulated squeal's 1.3e3. (Its RMS relative
#: residual is reported, not judged: the first windows, 8–20 σ above the noise, scatter by 5–12 % on their own.)
POOR_CHI2, POOR_FREQUENCY = 9.0, 0.005
#: The plateaus' tests (their μs' agreement, the friction-law check) call an honest recording — the model's own
#: friction law, noise only — a poor fit with this probability each: their χ² limits are the χ² distribution's
#: upper 1 % quantiles for their degrees of freedom (6.63 for two plateaus).
FALSE_ALARM = 0.01
#: The friction-law check takes the plateaus where the van der Pol input is linear to this fraction, ¾ (ω X/v_s)²:
#: there a rate-independent friction's limit cycles at two forces are scaled copies of one another (X ∝ N).
HOMOGENEITY = 0.01
#: Relative model error of a plateau's μs where the harmonic balance is not within 1 % of the simulator there
#: (an irregular stick/slip alternation at break-away, a light wheel): measured up to 1 % in bench_calibration.py.
MODEL_ERROR = 0.01
#: Friction coefficients searched for a plateau's balance, relative to the configured μs.
_MU_GRID = np.geomspace(0.02, 5.0, 25)


@dataclass(frozen=True, eq=False)
class WindowSeries:
    """Per-window observations (arrays of one length), in time order.

    Attributes: ``time`` [s], ``amplitude`` and ``amplitude_sigma`` [m] (displacement, CRLB 1-σ), ``frequency``
    [Hz], ``normal_force`` [N]; ``window_duration`` [s] (overlapping windows share noise: σ of fitted means is
    scaled by √(window / hop)); ``flags``: per window a problem the caller saw ("" for none: a clipped sensor, a
    second mode beating), which keeps the window out of the fit and is reported.
    """

    time: np.ndarray
    amplitude: np.ndarray
    amplitude_sigma: np.ndarray
    frequency: np.ndarray
    normal_force: np.ndarray
    window_duration: float
    flags: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        arrays = [np.asarray(getattr(self, n), dtype=float) for n in
                  ("time", "amplitude", "amplitude_sigma", "frequency", "normal_force")]
        if len({a.shape for a in arrays}) != 1 or arrays[0].ndim != 1:
            raise ValueError("window series: time, amplitude, amplitude_sigma, frequency and normal_force must be "
                             "1-D arrays of one length")
        if arrays[0].size > 1 and np.any(np.diff(arrays[0]) <= 0.0):
            raise ValueError("window series: time must increase")
        for name, value in zip(("time", "amplitude", "amplitude_sigma", "frequency", "normal_force"), arrays,
                               strict=True):
            object.__setattr__(self, name, value)
        flags = tuple(self.flags) or ("",) * arrays[0].size
        if len(flags) != arrays[0].size:
            raise ValueError("window series: one flag per window")
        object.__setattr__(self, "flags", flags)
        if not (math.isfinite(self.window_duration) and self.window_duration > 0.0):
            raise ValueError(f"window_duration must be in (0, inf) s, got {self.window_duration!r}")


@dataclass(frozen=True)
class KnownParameters:
    """What the calibration takes as configured: the wheel mode, v_s [m/s] and the ring (μs: the prior value)."""

    wheel: Wheel
    saturation_velocity: float
    ring: Damper

    def system(self, negative_damping_ratio: float, static_friction: float, normal_force: float) -> CoupledSystem:
        ring = replace(self.ring, static_friction_coefficient=static_friction,
                       dynamic_friction_coefficient=self.ring.gamma * static_friction)
        return CoupledSystem(self.wheel, SelfExcitation(negative_damping_ratio, self.saturation_velocity), ring,
                             normal_force)

    @property
    def stuck_frequency(self) -> float:
        """√((K + k)/(M + m)) / 2π [Hz]: the wheel with the ring stuck to it."""
        w, r = self.wheel, self.ring
        stiffness = w.stiffness + r.mass * (2.0 * math.pi * r.natural_frequency) ** 2
        return math.sqrt(stiffness / (w.modal_mass + r.mass)) / (2.0 * math.pi)


@dataclass(frozen=True)
class Estimate:
    """A calibrated number: ``value`` ± ``sigma`` (1-σ), never without ``status`` and ``reason``."""

    value: float
    sigma: float
    status: str
    reason: str


def _unknown(reason: str) -> Estimate:
    return Estimate(math.nan, math.nan, NOT_IDENTIFIABLE, reason)


@dataclass(frozen=True)
class Plateau:
    """A steady amplitude at one force: times [s], N [N], X_sat ± σ [m], frequency [Hz], and its μs."""

    start: float
    end: float
    normal_force: float
    amplitude: float
    amplitude_sigma: float
    frequency: float
    static_friction: Estimate
    negative_damping_ratio: float = math.nan  # the ζ_n its balance used (its event's, or an earlier one's)
    frequency_sigma: float = math.nan  # σ [Hz] of ``frequency``, the mean over the windows after the force settled


@dataclass(frozen=True)
class SquealEvent:
    """One squeal event: its onset (growth, stuck frequency, ζ_n) and its plateaus."""

    start: float
    end: float
    onset_time: float
    growth_rate: Estimate
    stuck_frequency: float
    negative_damping: Estimate
    plateaus: tuple[Plateau, ...]
    onset_residual: float
    problems: tuple[str, ...] = ()
    onset_fit: tuple[float, float, float] | None = None  # (first, last onset window [s], fitted ln X₀ [ln m])

    @property
    def peak_amplitude(self) -> float:
        return max((p.amplitude for p in self.plateaus), default=math.nan)


@dataclass(frozen=True)
class FrictionLawCheck:
    """Whether the plateaus are the scaled copies a rate-independent (Coulomb) ring friction makes.

    Under such a friction, with the van der Pol input linear (:data:`HOMOGENEITY`), the equations of motion are
    homogeneous in (X, N): the limit cycle at λN is λ times the one at N, so every plateau has one X/N (one μs) and
    one frequency. A friction with a velocity scale (falling with the slip speed) breaks that: μs and frequency drift
    with the force. ``chi2`` is that of the plateaus' μs (noise σ) and frequencies (window scatter σ) about their
    means, on ``dof`` = 2 (n − 1) degrees of freedom; ``status`` is :data:`MISMATCH` above ``limit``, the
    :data:`FALSE_ALARM` quantile, :data:`CONSISTENT` below, :data:`NOT_CHECKED` with fewer than two such plateaus.
    """

    chi2: float
    dof: int
    limit: float
    status: str
    reason: str


_UNCHECKED = FrictionLawCheck(math.nan, 0, math.nan, NOT_CHECKED, "friction law not checked: no plateau")


@dataclass(frozen=True)
class FitQuality:
    """Goodness of fit: plateau χ²/dof of the common μs, onset RMS relative residual, stuck-frequency mismatch, and
    the friction-law check on the plateaus' μs and frequencies."""

    chi2_per_dof: float
    onset_residual: float
    frequency_mismatch: float
    status: str
    reason: str
    friction_law: FrictionLawCheck = _UNCHECKED


@dataclass(frozen=True)
class Calibration:
    """The calibration of one recording (module docstring)."""

    events: tuple[SquealEvent, ...]
    static_friction: Estimate
    dynamic_friction: Estimate
    negative_damping: Estimate
    fit: FitQuality
    problems: tuple[str, ...] = field(default_factory=tuple)

    @property
    def identifiable(self) -> bool:
        """At least one number was identified (a poor fit is not)."""
        estimates = [self.static_friction, self.negative_damping, *(e.negative_damping for e in self.events)]
        return any(e.status == IDENTIFIED for e in estimates)


# ----------------------------------------------------------------------------------------------------------------
# Events


def _events(series: WindowSeries) -> list[np.ndarray]:
    """Index arrays of the runs of squeal windows (amplitude above MIN_EVENT_SNR σ), split at gaps."""
    with np.errstate(invalid="ignore", divide="ignore"):
        loud = (series.amplitude > MIN_EVENT_SNR * series.amplitude_sigma) & (series.amplitude_sigma > 0.0)
    loud &= np.isfinite(series.amplitude) & np.isfinite(series.frequency) & (series.normal_force > 0.0)
    index = np.flatnonzero(loud)
    if index.size == 0:
        return []
    hop = float(np.median(np.diff(series.time))) if series.time.size > 1 else series.window_duration
    breaks = np.flatnonzero(np.diff(series.time[index]) > EVENT_GAP_HOPS * hop) + 1
    return [run for run in np.split(index, breaks) if run.size >= MIN_PLATEAU_WINDOWS]


def _independence(series: WindowSeries) -> float:
    """√(window / hop) ≥ 1: the σ of a mean over overlapping windows."""
    hop = float(np.median(np.diff(series.time))) if series.time.size > 1 else series.window_duration
    return math.sqrt(max(1.0, series.window_duration / hop))


def _force_segments(series: WindowSeries, run: np.ndarray) -> list[np.ndarray]:
    forces = series.normal_force[run]
    breaks = np.flatnonzero(np.abs(np.diff(forces)) > FORCE_CHANGE * forces[:-1]) + 1
    return np.split(run, breaks)


def _plateau_windows(series: WindowSeries, segment: np.ndarray) -> np.ndarray | None:
    """The longest tail of a force segment whose ln X spread is below PLATEAU_SPREAD (None if too short), a
    trailing decay (the squeal dying, as every live event ends) left out: windows after the last one within
    PLATEAU_SPREAD of the segment's peak."""
    log_x = np.log(series.amplitude[segment])
    end = int(np.flatnonzero(log_x >= log_x.max() - PLATEAU_SPREAD)[-1]) + 1
    segment, log_x = segment[:end], log_x[:end]
    start = segment.size - MIN_PLATEAU_WINDOWS
    if start < 0 or np.ptp(log_x[start:]) > PLATEAU_SPREAD:
        return None
    while start > 0 and np.ptp(log_x[start - 1:]) <= PLATEAU_SPREAD:
        start -= 1
    return segment[start:]


# ----------------------------------------------------------------------------------------------------------------
# Onset: ζ_n


def _onset_model(known: KnownParameters, zeta_n: float, log_x0: float, t: np.ndarray) -> np.ndarray:
    """ln X(t) of the stuck wheel's van der Pol growth (module docstring), t from the first onset window."""
    w, ring = known.wheel, known.ring
    total = w.modal_mass + ring.mass
    c_n = 2.0 * zeta_n * w.modal_mass * w.angular_frequency
    c_ring = 2.0 * ring.damping_ratio * ring.mass * 2.0 * math.pi * ring.natural_frequency
    alpha = (c_n - w.damping_coefficient - c_ring) / (2.0 * total)
    omega = 2.0 * math.pi * known.stuck_frequency
    beta = 0.75 * c_n * omega**2 / (2.0 * total * known.saturation_velocity**2)
    u0 = math.exp(2.0 * log_x0)
    grow = np.expm1(2.0 * alpha * t)
    with np.errstate(over="ignore", invalid="ignore"):
        u = u0 * (1.0 + grow) / (1.0 + beta * u0 * grow / alpha) if alpha != 0.0 else u0 / (1.0 + 2 * beta * u0 * t)
    return 0.5 * np.log(np.maximum(u, 1e-300))


def onset_amplitude(known: KnownParameters, negative_damping_ratio: float, log_x0: float,
                    time: np.ndarray) -> np.ndarray:
    """The fitted onset X(t) [m], ``time`` [s] from its first window (module docstring's growth law)."""
    return np.exp(_onset_model(known, negative_damping_ratio, log_x0, np.asarray(time, dtype=float)))


def _fit_onset(series: WindowSeries, known: KnownParameters, onset: np.ndarray,
               scale: float) -> tuple[Estimate, Estimate, float, float]:
    """(ζ_n, growth rate α [1/s], RMS relative residual, fitted ln X₀) from the onset windows."""
    t = series.time[onset] - series.time[onset[0]]
    log_x = np.log(series.amplitude[onset])
    sigma = series.amplitude_sigma[onset] / series.amplitude[onset]
    slope = np.polyfit(t, log_x, 1)[0]
    w = known.wheel
    guess = max(1e-6, (slope * 2.0 * (w.modal_mass + known.ring.mass)) / (2.0 * w.modal_mass * w.angular_frequency)
                + w.damping_ratio)
    fit = least_squares(lambda p: (_onset_model(known, p[0], p[1], t) - log_x) / sigma, [guess, log_x[0]],
                        bounds=([0.0, -80.0], [0.99, 0.0]), x_scale=[guess, 1.0], method="trf")
    dof = max(1, t.size - 2)
    covariance = np.linalg.pinv(fit.jac.T @ fit.jac) * scale**2
    zeta_sigma = math.sqrt(max(covariance[0, 0], 0.0))
    residual = float(np.sqrt(np.mean((fit.fun * sigma) ** 2)))
    zeta = float(fit.x[0])
    total = w.modal_mass + known.ring.mass
    per_zeta = w.modal_mass * w.angular_frequency / total  # dα/dζ_n
    c_ring = 2.0 * known.ring.damping_ratio * known.ring.mass * 2.0 * math.pi * known.ring.natural_frequency
    alpha = ((2.0 * zeta * w.modal_mass - 2.0 * w.damping_ratio * w.modal_mass) * w.angular_frequency - c_ring) \
        / (2.0 * total)
    chi2 = float(np.sum(fit.fun**2)) / dof
    status = IDENTIFIED if chi2 <= POOR_CHI2 * scale**2 else POOR_FIT
    reason = (f"onset over {t.size} windows, {t[-1]:.3g} s, growth x{math.exp(log_x[-1] - log_x[0]):.3g}"
              + ("" if status == IDENTIFIED else f"; the growth is not the stuck wheel's (χ²/dof {chi2:.3g})"))
    return (Estimate(zeta, zeta_sigma, status, reason), Estimate(alpha, per_zeta * zeta_sigma, status, reason),
            residual, float(fit.x[1]))


# ----------------------------------------------------------------------------------------------------------------
# Plateaus: μs


def _balance_roots(known: KnownParameters, zeta_n: float, amplitude: float, force: float) -> list[float]:
    """μs values whose energy balance holds at X_sat with a stable limit cycle there."""
    grid = _MU_GRID * known.ring.static_friction_coefficient

    def surplus(mu: float, x: float = amplitude) -> float:
        return energy_surplus(known.system(zeta_n, mu, force), x)

    values = np.array([surplus(mu) for mu in grid])
    roots = []
    for k in np.flatnonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0):
        mu = brentq(surplus, grid[k], grid[k + 1], rtol=1e-10)
        if surplus(mu, amplitude * 1.001) < 0.0 < surplus(mu, amplitude * 0.999):
            roots.append(mu)
    return roots


def _root_near(known: KnownParameters, zeta_n: float, amplitude: float, force: float, mu: float) -> list[float]:
    """The balance's root within 5 % of ``mu`` (a perturbed plateau's), else the full search's roots."""
    def surplus(value: float) -> float:
        return energy_surplus(known.system(zeta_n, value, force), amplitude)

    low, high = 0.95 * mu, 1.05 * mu
    if surplus(low) * surplus(high) < 0.0:
        return [brentq(surplus, low, high, rtol=1e-10)]
    return _balance_roots(known, zeta_n, amplitude, force)


def _plateau_friction(known: KnownParameters, zeta: Estimate, amplitude: float, sigma: float,
                      force: float) -> Estimate:
    """μs ± σ at one plateau (ζ_n ± σ of its event)."""
    try:
        roots = _balance_roots(known, zeta.value, amplitude, force)
    except (ValueError, ClosedFormOutOfRangeError) as error:
        return _unknown(f"no energy balance at this plateau: {error}")
    if not roots:
        free = free_squeal_amplitude(known.system(zeta.value, known.ring.static_friction_coefficient, force))
        if math.isfinite(free) and abs(amplitude / free - 1.0) < 0.05:
            return _unknown("the squeal saturated at the bare wheel's level: the ring never slipped (μs is only "
                            "bounded below)")
        return _unknown(f"no friction coefficient balances X = {amplitude:.3g} m at {force:.4g} N with ζ_n = "
                        f"{zeta.value:.4g}: the model does not fit")
    if len(roots) > 1:
        return _unknown(f"two friction coefficients ({roots[0]:.3g}, {roots[1]:.3g}) balance this plateau")
    mu = roots[0]
    d_x, d_zeta = amplitude * 1e-3, max(zeta.value * 1e-3, 1e-7)
    shifted = [_root_near(known, zeta.value, amplitude + d_x, force, mu),
               _root_near(known, zeta.value, amplitude - d_x, force, mu),
               _root_near(known, zeta.value + d_zeta, amplitude, force, mu),
               _root_near(known, max(zeta.value - d_zeta, 0.0), amplitude, force, mu)]
    if not all(len(roots) == 1 for roots in shifted):
        return Estimate(mu, math.nan, NOT_IDENTIFIABLE, "the balance changes branch within 1e-3 of X_sat")
    per_x = (shifted[0][0] - shifted[1][0]) / (2.0 * d_x)
    per_zeta = (shifted[2][0] - shifted[3][0]) / (2.0 * d_zeta)
    zeta_sigma = zeta.sigma if math.isfinite(zeta.sigma) else 0.0
    noise = math.hypot(per_x * sigma, per_zeta * zeta_sigma)
    reason = f"energy balance at X = {amplitude:.4g} m, N = {force:.4g} N"
    verdict = closed_form_verdict(known.system(zeta.value, mu, force), amplitude, force)
    if verdict:  # the balance's own error, up to 1 % of X_sat there (balance module): into σ, in quadrature
        return Estimate(mu, math.hypot(noise, MODEL_ERROR * mu), IDENTIFIED,
                        f"{reason} (σ includes the balance's {MODEL_ERROR:.0%}: {verdict})")
    return Estimate(mu, noise, IDENTIFIED, reason)


# ----------------------------------------------------------------------------------------------------------------
# The whole recording


def _no_plateau_reason(series: WindowSeries, segment: np.ndarray) -> str:
    """Why a force segment has no plateau: still growing at its end, or never steady."""
    tail = segment[segment.size // 2:]
    log_x = np.log(series.amplitude[tail])
    if tail.size >= 4:
        rise = float(np.polyfit(series.time[tail], log_x, 1)[0]) * float(np.ptp(series.time[tail]))
        quartiles = float(np.subtract(*np.percentile(log_x, [75.0, 25.0])))
        if rise < quartiles:
            return (f"the amplitude never settled (its middle half spans {quartiles:.0%}: a modulated squeal or "
                    f"beating modes): no plateau to balance the ring's friction against")
    return "the amplitude never saturated: no plateau to balance the ring's friction against"


def _event(series: WindowSeries, known: KnownParameters, run: np.ndarray, previous: Estimate | None) -> SquealEvent:
    """One event: onset fit, plateaus and their μs (ζ_n of the previous event where no onset is seen)."""
    scale = _independence(series)
    problems = sorted({series.flags[i] for i in run if series.flags[i]})
    segments = _force_segments(series, run)
    plateaus_idx = [(seg, _plateau_windows(series, seg)) for seg in segments]
    first_level = next((float(np.median(series.amplitude[p])) for _, p in plateaus_idx if p is not None), math.nan)
    level = first_level if math.isfinite(first_level) else float(series.amplitude[run].max())
    onset = run[series.amplitude[run] < 0.5 * level]
    onset = onset[onset < (run[np.argmax(series.amplitude[run] >= 0.5 * level)])] if onset.size else onset
    zeta, growth, residual, onset_time = _unknown(""), _unknown(""), math.nan, float(series.time[run[0]])
    fitted = None
    stuck = float(np.median(series.frequency[onset])) if onset.size else math.nan
    if onset.size < MIN_ONSET_WINDOWS or series.amplitude[onset[0]] * MIN_ONSET_RANGE > level:
        reason = "no onset seen (the squeal was already saturated at its start): negative damping not identifiable"
        zeta = growth = _unknown(reason)
    elif np.ptp(series.normal_force[onset]) > FORCE_CHANGE * series.normal_force[onset].mean():
        zeta = growth = _unknown("the force changed during the onset: negative damping not identifiable")
    elif any(series.flags[i] for i in onset):
        zeta = growth = _unknown(f"onset windows flagged ({problems[0]}): negative damping not identifiable")
    else:
        zeta, growth, residual, log_x0 = _fit_onset(series, known, onset, scale)
        fitted = (float(series.time[onset[0]]), float(series.time[onset[-1]]), log_x0)
    used = zeta if zeta.status in (IDENTIFIED, POOR_FIT) else previous
    plateaus = [_plateau(series, known, used, p, scale, float(series.time[seg[0]])) for seg, p in plateaus_idx
                if p is not None]
    if used is not zeta and used is not None:
        plateaus = [replace(p, static_friction=replace(p.static_friction, reason=p.static_friction.reason
                                                       + "; ζ_n assumed from the previous event")) for p in plateaus]
    if not plateaus:
        problems.append(_no_plateau_reason(series, segments[-1]))
    return SquealEvent(float(series.time[run[0]]), float(series.time[run[-1]]), onset_time, growth, stuck, zeta,
                      tuple(plateaus), residual, tuple(problems), fitted)


def _settled_frequency(series: WindowSeries, index: np.ndarray, segment_start: float, scale: float) -> tuple[float,
                                                                                                           float]:
    """Mean frequency [Hz] ± σ (the windows' scatter, overlap-scaled; none from fewer than MIN_FREQUENCY_WINDOWS)
    of a plateau's windows more than a window duration after its force segment began (those hold the force change's
    transient: 4 Hz off in a 20 ms window)."""
    settled = index[series.time[index] >= segment_start + series.window_duration]
    frequency = series.frequency[settled if settled.size >= MIN_PLATEAU_WINDOWS else index]
    if frequency.size < MIN_FREQUENCY_WINDOWS:
        return float(np.mean(frequency)), math.nan
    return float(np.mean(frequency)), float(np.std(frequency, ddof=1)) / math.sqrt(frequency.size) * scale


def _plateau(series: WindowSeries, known: KnownParameters, zeta: Estimate | None, index: np.ndarray,
             scale: float, segment_start: float) -> Plateau:
    x = series.amplitude[index]
    weights = 1.0 / series.amplitude_sigma[index] ** 2
    mean = float(np.sum(weights * x) / np.sum(weights))
    crlb = 1.0 / math.sqrt(float(np.sum(weights)))
    scatter = float(np.std(x, ddof=1)) / math.sqrt(index.size) if index.size > 1 else 0.0
    sigma = max(crlb, scatter) * scale
    force = float(np.median(series.normal_force[index]))
    flagged = next((series.flags[i] for i in index if series.flags[i]), "")
    if flagged:
        mu = _unknown(f"plateau windows flagged ({flagged}): μs not identifiable")
    elif zeta is None:
        mu = _unknown("no onset seen in this or an earlier event: ζ_n unknown, so μs not identifiable")
    else:
        mu = _plateau_friction(known, zeta, mean, sigma, force)
    frequency, frequency_sigma = _settled_frequency(series, index, segment_start, scale)
    return Plateau(float(series.time[index[0]]), float(series.time[index[-1]]), force, mean, sigma, frequency, mu,
                   math.nan if zeta is None else zeta.value, frequency_sigma)


def _noise_sigma(estimate: Estimate) -> float:
    """σ of a plateau's μs from the noise alone: the balance's common MODEL_ERROR taken out in quadrature."""
    if "σ includes the balance's" not in estimate.reason:
        return estimate.sigma
    return math.sqrt(max(estimate.sigma**2 - (MODEL_ERROR * estimate.value) ** 2, (1e-3 * estimate.sigma) ** 2))


def _linear_input(known: KnownParameters, plateau: Plateau) -> bool:
    """Whether the van der Pol input is linear to HOMOGENEITY at the plateau: ¾ (ω X / v_s)²."""
    speed = 2.0 * math.pi * plateau.frequency * plateau.amplitude / known.saturation_velocity
    return 0.75 * speed**2 <= HOMOGENEITY


def _spread(values: np.ndarray, sigmas: np.ndarray) -> float:
    """χ² of ``values`` about their inverse-variance mean."""
    weights = 1.0 / sigmas**2
    return float(np.sum(weights * (values - np.sum(weights * values) / np.sum(weights)) ** 2))


def _law_plateaus(events: list[SquealEvent], known: KnownParameters) -> list[list[Plateau]]:
    """Per event with two or more: its plateaus with an identified μs, a frequency σ and a linear input."""
    groups = [[p for p in e.plateaus if p.static_friction.status == IDENTIFIED and p.static_friction.sigma > 0.0
               and p.frequency_sigma > 0.0 and _linear_input(known, p)] for e in events]
    return [g for g in groups if len(g) >= 2]


def _friction_law(events: list[SquealEvent], known: KnownParameters) -> FrictionLawCheck:
    """The plateaus' μs and frequencies against the one of each a rate-independent friction gives, within each event
    (between events the wheel's frequency and the ring's μs may drift) (:class:`FrictionLawCheck`)."""
    groups = _law_plateaus(events, known)
    if not groups:
        return replace(_UNCHECKED, reason="friction law not checked: no event with two plateaus (two forces) that "
                                          "have μs, a settled frequency and a linear van der Pol input")
    mu_chi2 = sum(_spread(np.array([p.static_friction.value for p in g]),
                          np.array([_noise_sigma(p.static_friction) for p in g])) for g in groups)
    frequency_chi2 = sum(_spread(np.array([p.frequency for p in g]), np.array([p.frequency_sigma for p in g]))
                         for g in groups)
    plateaus = [p for g in groups for p in g]
    dof = 2 * (len(plateaus) - len(groups))
    total, limit = mu_chi2 + frequency_chi2, float(chdtri(dof, FALSE_ALARM))
    forces = ", ".join(f"{p.frequency:.2f} Hz at {p.normal_force:.4g} N" for p in plateaus)
    if len(plateaus) == 2:
        parts = (f"the plateaus' frequencies differ by {abs(plateaus[0].frequency - plateaus[1].frequency):.2g} Hz "
                 f"({math.sqrt(frequency_chi2):.1f} σ) and their μs by {math.sqrt(mu_chi2):.1f} σ")
    else:
        parts = f"the plateaus' frequencies spread χ² {frequency_chi2:.3g}, their μs χ² {mu_chi2:.3g}"
    statistic = f"χ² {total:.3g} on {dof} dof, limit {limit:.3g} at {FALSE_ALARM:.0%} false alarm"
    if total > limit:
        return FrictionLawCheck(total, dof, limit, MISMATCH,
                                f"friction law mismatch: {parts} ({forces}), where a rate-independent ring friction "
                                f"gives one of each ({statistic}): does the ring's friction depend on the slip "
                                f"speed?")
    return FrictionLawCheck(total, dof, limit, CONSISTENT,
                            f"friction law consistent with a rate-independent ring friction: {parts} ({statistic})")


def _chi2_limit(dof: int) -> float:
    """χ²/dof above which ``dof`` degrees of freedom of noise alone are exceeded with probability FALSE_ALARM."""
    return float(chdtri(dof, FALSE_ALARM)) / dof


def _common_friction(events: list[SquealEvent], known: KnownParameters) -> tuple[Estimate, float, int]:
    """The inverse-variance mean μs over every identified plateau, the χ²/dof of their agreement and its dof."""
    values = [p.static_friction for e in events for p in e.plateaus if p.static_friction.status == IDENTIFIED
              and math.isfinite(p.static_friction.sigma) and p.static_friction.sigma > 0.0]
    if not values:
        reasons = [p.static_friction.reason for e in events for p in e.plateaus] + [q for e in events
                                                                                     for q in e.problems]
        return _unknown(reasons[0] if reasons else "no plateau seen: μs not identifiable"), math.nan, 0
    mu = np.array([v.value for v in values])
    weights = 1.0 / np.array([v.sigma for v in values]) ** 2
    mean = float(np.sum(weights * mu) / np.sum(weights))
    sigma = 1.0 / math.sqrt(float(np.sum(weights)))
    # agreement is judged on the noise alone: the balance's model error is common to the plateaus (it does not
    # average, below), so it cannot hide a disagreement between them
    noise = 1.0 / np.array([_noise_sigma(v) for v in values]) ** 2
    dof = mu.size - 1
    chi2 = float(np.sum(noise * (mu - mean) ** 2)) / dof if dof else math.nan
    if dof and chi2 > _chi2_limit(dof):
        return Estimate(mean, sigma * math.sqrt(chi2), POOR_FIT,
                        f"{mu.size} plateaus disagree (χ²/dof {chi2:.3g} > {_chi2_limit(dof):.3g}): the model or its "
                        f"configured wheel does not fit"), chi2, dof
    if any("σ includes the balance's" in v.reason for v in values):
        sigma = max(sigma, MODEL_ERROR * mean)  # the balance's error is common to the plateaus: it does not average
    where = "one plateau" if mu.size == 1 else f"{mu.size} plateaus"
    return Estimate(mean, sigma, IDENTIFIED, f"energy balance at {where}"
                    + (" (one force only: drift and the model are not checked)" if mu.size == 1 else "")), chi2, dof


def _fit_quality(events: list[SquealEvent], known: KnownParameters, chi2: float, dof: int,
                 law: FrictionLawCheck) -> FitQuality:
    stuck = [e.stuck_frequency for e in events if math.isfinite(e.stuck_frequency)]
    mismatch = float(np.median(stuck)) / known.stuck_frequency - 1.0 if stuck else math.nan
    residuals = [e.onset_residual for e in events if math.isfinite(e.onset_residual)]
    residual = float(max(residuals)) if residuals else math.nan
    problems = []
    if math.isfinite(mismatch) and abs(mismatch) > POOR_FREQUENCY:
        problems.append(f"the onset's stuck frequency is {mismatch:+.2%} off the configured wheel + ring's "
                        f"{known.stuck_frequency:.1f} Hz: check wheel.modal_mass, the wheel and ring frequencies")
    problems += [f"the onset at {e.onset_time:.3g} s: {e.negative_damping.reason}" for e in events
                 if e.negative_damping.status == POOR_FIT]
    if dof and math.isfinite(chi2) and chi2 > _chi2_limit(dof):
        problems.append(f"the plateaus disagree on μs (χ²/dof {chi2:.3g} > {_chi2_limit(dof):.3g})")
    if law.status == MISMATCH:
        problems.append(law.reason)
    status = POOR_FIT if problems else "good"
    return FitQuality(chi2, residual, mismatch, status, "; ".join(problems) or "residuals within the noise", law)


#: μd is reported as identified when the plateaus fix γ = μd/μs to this 1-σ or better.
MAX_GAMMA_SIGMA = 0.05


def _with_gamma(known: KnownParameters, gamma: float) -> KnownParameters:
    ring = known.ring
    return replace(known, ring=replace(ring, dynamic_friction_coefficient=gamma * ring.static_friction_coefficient))


def _gamma_sensitivity(known: KnownParameters, events: list[SquealEvent],
                       guess: float | None = None) -> list[tuple[float, float, float]]:
    """(μs_i, σ_i, ∂μs_i/∂γ) of each identified plateau at the ring's γ: how its balance's μs moves with γ.
    ``guess``: where to look for the roots (the plateaus' own μs when None)."""
    rows = []
    step = 0.02 if known.ring.gamma <= 0.98 else -0.02
    shifted = _with_gamma(known, known.ring.gamma + step)
    for event in events:
        for p in event.plateaus:
            mu = p.static_friction
            if not (math.isfinite(p.negative_damping_ratio) and mu.status == IDENTIFIED and mu.sigma > 0.0):
                continue
            start = mu.value if guess is None else guess
            here = _root_near(known, p.negative_damping_ratio, p.amplitude, p.normal_force, start)
            moved = _root_near(shifted, p.negative_damping_ratio, p.amplitude, p.normal_force, start)
            if len(here) == 1 and len(moved) == 1:
                rows.append((here[0], mu.sigma, (moved[0] - here[0]) / step))
    return rows


#: Gauss-Newton steps of the joint (μs, γ) fit (each re-solves every plateau's balance at the new γ).
_JOINT_ITERATIONS = 3


def _joint_step(rows: list[tuple[float, float, float]]):
    """One linearised least-squares step: (μs, δγ, covariance, whitened residual)."""
    values, sigmas, slopes = (np.array(c) for c in zip(*rows, strict=True))
    # μs_i(γ) ≈ μs_i + g_i (γ' − γ) must equal one μs: least squares in (μs, δγ), rows [1, −g_i] / σ_i
    design = np.column_stack([np.ones_like(values), -slopes]) / sigmas[:, None]
    covariance = np.linalg.pinv(design.T @ design)
    mu, delta = covariance @ design.T @ (values / sigmas)
    return float(mu), float(delta), covariance, design @ np.array([mu, delta]) - values / sigmas


def _joint_friction(events: list[SquealEvent],
                    known: KnownParameters) -> tuple[Estimate, Estimate, float, int] | None:
    """(μs, μd, χ²/dof, dof) fitted together where the plateaus' balances depend differently on γ = μd/μs (a plateau on
    the break-away jump fixes μs alone, a sliding one μd); None where they do not fix γ to ± MAX_GAMMA_SIGMA."""
    rows, gamma, mu = _gamma_sensitivity(known, events), known.ring.gamma, None
    for _ in range(_JOINT_ITERATIONS):
        if len(rows) < 2:
            return None
        mu, delta, covariance, residual = _joint_step(rows)
        gamma_sigma = math.sqrt(max(covariance[1, 1], 0.0))
        if not (gamma_sigma <= MAX_GAMMA_SIGMA and 0.0 < gamma + delta <= 1.0):
            return None
        gamma += delta
        if abs(delta) < 0.1 * gamma_sigma:
            break
        rows = _gamma_sensitivity(_with_gamma(known, gamma), events, mu)
    dof = len(rows) - 2
    chi2 = float(residual @ residual) / dof if dof else math.nan
    mu_sigma = math.sqrt(max(covariance[0, 0], 0.0))
    if any("σ includes the balance's" in p.static_friction.reason for e in events for p in e.plateaus):
        mu_sigma = max(mu_sigma, MODEL_ERROR * mu)
    mu_d_sigma = math.hypot(gamma * mu_sigma, mu * gamma_sigma)  # first order, μs and γ taken apart
    where = f"{len(rows)} plateaus whose balances weigh μs and μd differently"
    check = "" if len(rows) > 2 else " (two plateaus for two coefficients: the model is not checked)"
    return (Estimate(mu, mu_sigma, IDENTIFIED, f"energy balance at {where}{check}"),
            Estimate(gamma * mu, mu_d_sigma, IDENTIFIED,
                     f"energy balance at {where}: μd/μs = {gamma:.3g} ± {gamma_sigma:.2g}{check}"), chi2, dof)


def _held_ratio(known: KnownParameters, mu_s: Estimate) -> Estimate:
    gamma = known.ring.gamma
    if mu_s.status == NOT_IDENTIFIABLE:
        return replace(mu_s)
    return Estimate(gamma * mu_s.value, gamma * mu_s.sigma, HELD,
                    f"held at the configured ratio μd/μs = {gamma:.3g}: the plateaus do not separate μd from μs")


@computation
def identify(series: WindowSeries, known: KnownParameters, previous: Estimate | None = None) -> Calibration:
    """Events, ζ_n per event, the ring's μs across events, μd held at the configured ratio (module docstring).

    ``previous``: an earlier recording's ζ_n, used for a first event that shows no onset (said in its reason).
    """
    runs = _events(series)
    if not runs:
        reason = f"no squeal: no window with a tone {MIN_EVENT_SNR:g} σ above the noise"
        return Calibration((), _unknown(reason), _unknown(reason), _unknown(reason),
                           FitQuality(math.nan, math.nan, math.nan, NOT_IDENTIFIABLE, reason), (reason,))
    events: list[SquealEvent] = []
    for run in runs:
        event = _event(series, known, run, previous)
        events.append(event)
        if event.negative_damping.status in (IDENTIFIED, POOR_FIT):
            previous = event.negative_damping
    joint = _joint_friction(events, known)
    if joint is None:
        mu_s, chi2, dof = _common_friction(events, known)
        mu_d = _held_ratio(known, mu_s)
        if mu_s.status == IDENTIFIED:  # the balance weighs μd too: μs is as right as the configured ratio
            mu_s = replace(mu_s, reason=f"{mu_s.reason}, with μd/μs = {known.ring.gamma:.3g} as configured")
    else:
        mu_s, mu_d, chi2, dof = joint
    fit = _fit_quality(events, known, chi2, dof, _friction_law(events, known))
    if fit.status == POOR_FIT:
        mu_s, mu_d = (replace(e, status=POOR_FIT, reason=f"{e.reason}; {fit.reason}") if e.status in
                      (IDENTIFIED, HELD) else e for e in (mu_s, mu_d))
    last = events[-1].negative_damping
    zeta = last if last.status != NOT_IDENTIFIABLE or previous is None else replace(
        previous, reason=f"{previous.reason} (an earlier event's: the last one shows no onset)")
    problems = tuple(dict.fromkeys(q for e in events for q in e.problems))
    return Calibration(tuple(events), mu_s, mu_d, zeta, fit, problems)


@dataclass(frozen=True)
class Predictions:
    """What the calibrated model predicts (all None when μs or ζ_n is not identified; ``reason`` says why).

    Attributes
    ----------
    normal_force : float
        The force asked about [N] (the configured one).
    residual_amplitude : float or None
        Where a squeal from onset settles at it [m].
    closed_form_holds : bool
        Whether that is within 1 % of the coupled simulator (:class:`~.balance.PredictedLimitCycle`).
    largest_squeal : float
        The largest amplitude seen [m].
    catching_force : float or None
        The smallest force that brings a squeal of that amplitude down to its residual [N] (within 1 %).
    reason : str
    """

    normal_force: float
    residual_amplitude: float | None
    closed_form_holds: bool
    largest_squeal: float
    catching_force: float | None
    reason: str


#: Forces [N] searched for the catching force, and the amplitude grid of each balance there (coarse: 1 % roots).
_CATCH_SEARCH, _PREDICTION_POINTS = (1e-2, 1e5), 81


def _catches(system: CoupledSystem, force: float, amplitude: float) -> bool:
    return suppression_point(system, force, points=_PREDICTION_POINTS).catch_amplitude >= amplitude


def _catching_force(system: CoupledSystem, amplitude: float) -> float | None:
    """Smallest N whose catch amplitude reaches ``amplitude`` [m], by bisection in log N to 1 %."""
    low, high = _CATCH_SEARCH
    if not _catches(system, high, amplitude):
        return None
    if _catches(system, low, amplitude):
        return low
    while high / low > 1.01:
        middle = math.sqrt(low * high)
        low, high = (low, middle) if _catches(system, middle, amplitude) else (middle, high)
    return high


@computation
def calibrated_predictions(calibration: Calibration, known: KnownParameters, normal_force: float,
            largest_squeal: float) -> Predictions:
    """The residual amplitude at ``normal_force`` [N] and the force catching ``largest_squeal`` [m], from the
    calibrated μs (μd at its ratio) and the last identified ζ_n."""
    mu, zeta = calibration.static_friction, calibration.negative_damping
    usable = (IDENTIFIED, POOR_FIT)
    if mu.status not in usable or zeta.status not in usable:
        missing = mu if mu.status not in usable else zeta
        return Predictions(normal_force, None, False, largest_squeal, None, f"no prediction: {missing.reason}")
    system = known.system(zeta.value, mu.value, normal_force)
    point = suppression_point(system, normal_force)
    residual = point.cycles[0] if point.cycles else None
    catching = _catching_force(system, largest_squeal) if math.isfinite(largest_squeal) else None
    return Predictions(normal_force, point.residual_amplitude if math.isfinite(point.residual_amplitude) else None,
                       bool(residual and residual.closed_form_holds), largest_squeal, catching,
                       "calibrated energy balance" + ("" if mu.status == IDENTIFIED else f" ({mu.reason})"))
