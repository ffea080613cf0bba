"""Squeal tone estimation at the Cramér–Rao bound, from one window of wheel-vibration samples.

Method, per window of N samples (time index centred, m = n − (N − 1)/2, so the Fisher information of frequency and
phase decouples and the cosine and sine columns are orthogonal):

1. Candidate search on the Hann-windowed spectrum (one ``rfft``) in the search band, clipped below Nyquist; coarse
   frequency from the 3-bin Hann interpolation of the magnitudes.
2. Refinement by the real-signal least-squares fit of ``a·cos(ωm) + b·sin(ωm) + d`` (the maximum-likelihood
   estimator in white Gaussian noise). The linear parameters are eliminated in closed form (variable projection),
   so the fit maximises J(ω) = C(ω)²/P(ω) + S(ω)²/Q(ω), with C, S the correlations of the mean-removed window with
   cos(ωm), sin(ωm) and P, Q their exact (mean-removed) energies from the Dirichlet kernel
   D(θ) = Σ cos(θm) = sin(Nθ/2)/sin(θ/2). Newton's method on J needs C, S and their first two derivatives, which
   come from the six moments Z_p = Σ u^p x_m e^{jωm} (u = 2m/N) evaluated once at the coarse frequency and carried
   to nearby frequencies by their Taylor series, so a tone costs one pass over the samples. Because the model is the
   real tone itself (its negative-frequency image included exactly through D(ω ± ω_k)), there is no image bias at
   any SNR, unlike complex-exponential interpolators.
3. Further components: the Hann spectrum of the fitted tones is computed in closed form and subtracted; residual
   peaks standing ``peak_threshold`` above a cell-averaging CFAR noise mean are, strongest first: further modes
   (in the band, local maxima of the measured spectrum, not harmonics; up to ``max_tones``), harmonics k·f of a mode
   (anywhere below Nyquist), or other peaks whose rectangular leakage r/(πΔ) [bins] onto a mode would exceed a
   fifth of its CRLB σ. All are fitted with the others subtracted (block coordinate descent, a few sweeps) and the
   linear amplitudes solved jointly: a harmonic at −18 dB, left out, biases the mode by tens of σ at high SNR.
   Only modes are reported; harmonics are listed with their mode. Two modes closer than about two bins cannot be
   separated: a residual in the main lobe far above noise (and above −20 dB of the tone) marks them unresolved.
4. Noise σ from the residual: broadband from the time-domain residual energy, locally (for each tone's SNR, CRLB
   and tonality) from the residual Hann spectrum 8 … 31 bins around the tone, so harmonics and coloured noise
   elsewhere do not inflate the uncertainties.

Cost (``benchmarks/bench_estimator.py``): a window with one tone and nothing else standing out costs about five
numpy rffts of the same length at N = 2048 and three and a half at 4096: one rfft, one pass of block moments,
usually one Newton step (plus a chord step below ~30 dB SNR) in Python floats, the tone's Hann spectrum over ±16 bins
and the block CFAR, all in preallocated per-thread work arrays (numpy's per-call overhead, not arithmetic, is most of
it at N = 2048). A harmonic or a second mode adds the joint fit, about as much again.

Uncertainties are the Cramér–Rao bounds at the measured SNR η = A²/(2σ²) (Rife & Boorstyn 1974; Kay 1993, §3.7):
var(ω̂) = 12 / (η N (N² − 1)) [rad²/sample²] and var(Â) = 2σ²/N, which the estimator attains in white noise (see
``benchmarks/bench_estimator.py``). They describe a stationary tone: amplitude modulation, drift or growth within
the window make the estimate the window's energy-weighted mean, which can differ from the value at the window's
centre by more than these bounds at high SNR.

Tonality: the tone-to-noise ratio in the spirit of ECMA-418-1, TNR = 10·log10(tone power / noise power in the
critical band around the tone), the critical bandwidth Δf_c = 25 + 75 (1 + 1.4 (f/kHz)²)^0.69 Hz (Zwicker and
Terhardt 1980), widened to at least ``MIN_NOISE_BINS`` frequency bins so a noise-only window scores about 0 dB or
less whatever the window length. ECMA-418-1 calls a tone prominent above about 8 dB (1 kHz and up).

References
----------
D. C. Rife and R. R. Boorstyn, "Single-tone parameter estimation from discrete-time observations", IEEE Trans.
Inf. Theory 20 (1974) 591–598. S. M. Kay, Fundamentals of Statistical Signal Processing, Vol. I: Estimation Theory,
Prentice Hall 1993, §3.7 and §7. ECMA-418-1, Psychoacoustic metrics for ITT equipment — Part 1: Prominent discrete
tones (2nd ed.), Ecma International 2022.
"""

from __future__ import annotations

import itertools
import math
import threading
from dataclasses import dataclass
from typing import Literal, get_args

import numpy as np
import scipy.fft

try:  # pocketfft's entry point behind scipy.fft.rfft, without the dispatch and argument checks (~3 µs a call)
    from scipy.fft._pocketfft.pypocketfft import r2c as _r2c

    def _rfft(x: np.ndarray, out: np.ndarray) -> None:
        """Unnormalised rfft of a 1-D float64 array (scipy.fft.rfft) into ``out`` (complex128, N//2 + 1)."""
        _r2c(x, (0,), True, 0, out, 1)
except ImportError:  # pragma: no cover - a scipy without that module

    def _rfft(x: np.ndarray, out: np.ndarray) -> None:
        """Unnormalised rfft of a 1-D float64 array (scipy.fft.rfft) into ``out`` (complex128, N//2 + 1)."""
        out[...] = scipy.fft.rfft(x)

Quantity = Literal["acceleration", "velocity", "displacement"]
QUANTITIES: tuple[str, ...] = get_args(Quantity)
#: Power of ω dividing the measured amplitude to give the displacement amplitude X0 = a/ω², v/ω or x.
_DISPLACEMENT_ORDER = {"acceleration": 2, "velocity": 1, "displacement": 0}

#: Shortest window the estimator analyses [samples].
MIN_WINDOW = 64
#: Narrowest analysable search band after clipping [bins].
MIN_BAND_BINS = 4
#: Lowest noise bandwidth used for the tone-to-noise ratio [bins] (see module docstring).
MIN_NOISE_BINS = 8

_EDGE_BINS = 3  # bins kept clear of DC and Nyquist
_LOBE = 2  # Hann main-lobe half-width [bins]
_GUARD = 3  # half-width around a fitted tone within which no further peak is sought [bins]
_MODEL = 16  # half-width over which a fitted tone's Hann spectrum is subtracted [bins]; leakage beyond < −84 dB
_MOMENTS = 6  # moments u^0 .. u^5 kept for the Taylor continuation
_REACH = 0.4  # |δω|·N/2 [rad] beyond which the moments are evaluated afresh (Taylor remainder < 1e-6)
_NEWTON_STEPS = 8
_NEWTON_TOLERANCE = 1e-3  # [bins]; a step below ten times this is followed by one chord step, then done
_THIRD = 1.0 / 3.0
_SWEEPS = 4


@dataclass(frozen=True)
class Tone:
    """One tonal component (a wheel mode) of a window.

    Attributes
    ----------
    frequency : float
        Frequency [Hz].
    amplitude : float
        Peak amplitude in the measured quantity [m/s², m/s or m].
    displacement_amplitude : float
        Displacement amplitude X0 [m]: a/ω², v/ω or x with ω = 2π·frequency.
    phase : float
        Phase φ [rad] in (−π, π] of ``amplitude·cos(2π f t + φ)`` at the window's first sample.
    snr : float
        Per-sample SNR η = A²/(2σ²) [-] (linear), σ the local noise level at the tone (``noise_std``).
    frequency_std, amplitude_std : float
        1-σ Cramér–Rao bounds at the measured SNR [Hz] and [measured quantity].
    displacement_amplitude_std : float
        1-σ of X0 [m], propagated from the amplitude and (through ω) the frequency uncertainties.
    harmonics : tuple of float
        Frequencies [Hz] of significant peaks at integer multiples k·f (k ≥ 2, within the search band).
    noise_std : float
        Local noise σ at the tone's frequency, as the σ of equivalent white noise [measured quantity].
    tonality : float
        Tone-to-noise ratio of this tone [dB] (the module docstring defines it).
    """

    frequency: float
    amplitude: float
    displacement_amplitude: float
    phase: float
    snr: float
    frequency_std: float
    amplitude_std: float
    displacement_amplitude_std: float
    harmonics: tuple[float, ...] = ()
    noise_std: float = math.nan
    tonality: float = math.nan

    @property
    def snr_db(self) -> float:
        """Per-sample SNR η in dB."""
        return 10.0 * math.log10(self.snr) if self.snr > 0.0 else -math.inf


@dataclass(frozen=True)
class ToneAnalysis:
    """The analysis of one window.

    Attributes
    ----------
    tones : tuple of Tone
        Wheel modes, largest amplitude first, at most ``max_tones``; harmonics are not modes. Empty when the window
        is invalid or holds no tone above the detection threshold.
    noise_std : float
        Broadband noise σ [measured quantity]: RMS of the residual after fitting the modes (NaN when invalid).
    tonality : float
        Tone-to-noise ratio of the strongest tonal candidate [dB] (module docstring); computed even when that
        candidate is below the tone detection threshold; NaN when the window is invalid.
    valid : bool
        False when the window cannot be analysed (``reason`` says why).
    reason : str or None
        Why the window is invalid, or notes on a valid one (unresolved modes, no tone above threshold).
    unresolved : bool
        True when a second mode closer than the resolution was detected next to a reported one: that tone is then
        a blend of the two and should not be taken for a single mode.
    sample_rate : float
        Sample rate [Hz].
    window_size : int
        Samples in the window.
    """

    tones: tuple[Tone, ...]
    noise_std: float
    tonality: float
    valid: bool
    reason: str | None
    unresolved: bool
    sample_rate: float
    window_size: int

    @classmethod
    def invalid(cls, reason: str, sample_rate: float, window_size: int) -> ToneAnalysis:
        """The result for a window that cannot be analysed: no tones, NaN numbers, the reason."""
        return cls((), math.nan, math.nan, False, reason, False, sample_rate, window_size)


_new = object.__new__  # results are built as object.__new__(cls) + __dict__.update(fields): a microsecond a Tone


def critical_bandwidth(frequency: float) -> float:
    """Critical bandwidth Δf_c [Hz] at ``frequency`` [Hz] (Zwicker & Terhardt 1980, as used by ECMA-418-1)."""
    khz = frequency / 1000.0
    return 25.0 + 75.0 * (1.0 + 1.4 * khz * khz) ** 0.69


def _dirichlet(theta: float, n: int) -> tuple[float, float, float]:
    """D(θ) = Σ_m cos(θ m) over the N centred indices, with D'(θ) and D''(θ); θ must not be a multiple of 2π.

    The reference for the same formulas inlined in ``ToneEstimator._newton`` (with the sines and cosines shared).
    """
    s = math.sin(0.5 * theta)
    co = math.cos(0.5 * theta)
    sn = math.sin(0.5 * n * theta)
    cn = math.cos(0.5 * n * theta)
    d0 = sn / s
    v = n * cn * s - sn * co
    d1 = v / (2.0 * s * s)
    d2 = sn * (1.0 - n * n) / (4.0 * s) - v * co / (2.0 * s * s * s)
    return d0, d1, d2


def _solve(matrix: list[list[float]], rhs: list[float]) -> list[float]:
    """x with matrix·x = rhs for a few unknowns: Gaussian elimination with partial pivoting in Python floats
    (np.linalg.solve costs ~10 µs a call at these sizes). Modifies its arguments."""
    k = len(rhs)
    if k == 2:  # Cramer's rule
        (a, b), (c, d) = matrix
        determinant = a * d - b * c
        if determinant == 0.0:
            raise np.linalg.LinAlgError("Singular matrix")
        return [(rhs[0] * d - b * rhs[1]) / determinant, (a * rhs[1] - c * rhs[0]) / determinant]
    for col in range(k):
        pivot = max(range(col, k), key=lambda row: abs(matrix[row][col]))
        if matrix[pivot][col] == 0.0:
            raise np.linalg.LinAlgError("Singular matrix")
        if pivot != col:
            matrix[col], matrix[pivot] = matrix[pivot], matrix[col]
            rhs[col], rhs[pivot] = rhs[pivot], rhs[col]
        head, value = matrix[col], rhs[col]
        for row in range(col + 1, k):
            factor = matrix[row][col] / head[col]
            if factor:
                line = matrix[row]
                for c in range(col, k):
                    line[c] -= factor * head[c]
                rhs[row] -= factor * value
    x = [0.0] * k
    for row in range(k - 1, -1, -1):
        line = matrix[row]
        x[row] = (rhs[row] - sum(line[c] * x[c] for c in range(row + 1, k))) / line[row]
    return x


def _dirichlet_array(theta: np.ndarray, n: int) -> np.ndarray:
    """D(θ) for an array, equal to N where sin(θ/2) = 0 (θ = 0 in use)."""
    s = np.sin(0.5 * theta)
    return np.divide(np.sin((0.5 * n) * theta), s, out=np.full_like(theta, float(n)), where=s != 0.0)


def _require_positive_finite(name: str, value: float) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}") from None
    if not (math.isfinite(number) and number > 0.0):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return number


def _require_int(name: str, value: int, low: int, high: float = math.inf) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or not low <= value <= high:
        interval = f"[{low}, {high:g}]" if math.isfinite(high) else f"[{low}, inf)"
        raise ValueError(f"{name} must be an integer in {interval}, got {value!r}")
    return int(value)


def _longest_run(mask: np.ndarray) -> int:
    """Length of the longest run of True in a boolean array."""
    edges = np.diff(np.concatenate(([0], mask.view(np.int8), [0])))
    starts = np.flatnonzero(edges == 1)
    if starts.size == 0:
        return 0
    return int((np.flatnonzero(edges == -1) - starts).max())


class _Plan:
    """Everything that depends only on the window length: window, index powers, band bins, CFAR indices."""

    def __init__(self, n: int, sample_rate: float, band: tuple[float, float], peak_ratio: float) -> None:
        self.n = n
        self.half = 0.5 * n
        self.centre = 0.5 * (n - 1)
        self.bin_width = sample_rate / n
        index = np.arange(n, dtype=np.float64)
        self.window = 0.5 - 0.5 * np.cos(2.0 * math.pi * index / n)  # periodic Hann: 3 taps in the DFT domain
        self.window_power = float(self.window @ self.window)  # Σ w² = 3N/8
        self.ones = np.ones(n)
        # Moments by blocks, n = qL + r: u = α_q + β_r with α_q = (qL − c)/h, β_r = r/h, and e^{jωm} = a_q·b_r, so
        # Z_p = Σ_q a_q Σ_j V[q, j, p] Y[q, j] with Y[q, j] = Σ_r x[q, r] b_r β_r^j and V[q, j, p] = C(p, j) α_q^(p−j):
        # one real matrix product over the samples and one over the blocks (complex ones are several times slower).
        block = 1 << max(3, math.ceil(math.log2(math.sqrt(n))))
        blocks = -(-n // block)
        self.block = block
        self.blocks = blocks
        offsets = np.arange(blocks, dtype=np.float64) * block - self.centre
        steps = np.arange(block, dtype=np.float64)
        self.phase_indices = 1j * np.concatenate((offsets, steps))[:, None]  # e^{jω·} of these: a_q, then b_r
        self.beta_powers = np.vander(steps / self.half, _MOMENTS, increasing=True).astype(np.complex128)  # (L, 6)
        alpha_powers = np.vander(offsets / self.half, _MOMENTS, increasing=True)  # (Q, 6)
        weights = np.zeros((blocks, _MOMENTS, _MOMENTS))
        for i in range(_MOMENTS):
            for j in range(_MOMENTS - i):
                weights[:, j, i + j] = math.comb(i + j, i) * alpha_powers[:, i]
        self.moment_weights = np.ascontiguousarray(weights.reshape(blocks * _MOMENTS, _MOMENTS).T)  # (6, 6Q)

        nyquist_bin = n // 2
        k_lo = max(math.ceil(band[0] / self.bin_width - 1e-9), _EDGE_BINS)
        k_hi = min(math.floor(band[1] / self.bin_width + 1e-9), nyquist_bin - _EDGE_BINS)
        self.k_lo, self.k_hi = k_lo, k_hi
        self.usable = k_hi - k_lo + 1 >= MIN_BAND_BINS
        # Analysed region: every bin but DC and Nyquist (harmonics beyond the band are fitted too); the search band
        # for modes is a part of it.
        self.e_lo = 1
        self.e_hi = nyquist_bin - 1
        self.s_lo = k_lo - self.e_lo  # search range, as indices into the extended region
        self.s_hi = k_hi - self.e_lo
        size = self.e_hi - self.e_lo + 1
        self.size = size
        # Bins e_lo − 1 .. e_hi + 1 (Hann taps need one neighbour each side): frequency and DFT phase factor.
        bins = np.arange(self.e_lo - 1, self.e_hi + 2, dtype=np.float64)
        self.bin_omega = 2.0 * math.pi * bins / n
        self.bin_phase = np.exp(-1j * self.bin_omega * self.centre)
        self.bin_sign_phase = np.where(bins % 2 == 0, 1.0, -1.0) * self.bin_phase
        self.half_angles = np.stack((-0.5 * self.bin_omega, 0.5 * self.bin_omega))  # sin((ω ∓ ω_k)/2) arguments − ω/2
        # sin and cos of those angles, so that sin((ω ∓ ω_k)/2) = (sin, cos) · (cos ω/2, sin ω/2): row 2k + t holds
        # angle t at bin k, so a slice of bins is one matrix-vector product.
        self.half_trig = np.stack((np.sin(self.half_angles.T), np.cos(self.half_angles.T)), axis=-1).reshape(-1, 2)
        self.slice_phase = np.exp(1j * math.pi / n * np.arange(size)).tolist()  # e^{jπ i0/N}
        self.bins_per_radian = n / (2.0 * math.pi)
        self.min_noise_bandwidth = MIN_NOISE_BINS * self.bin_width
        self.bin_omega_step = 2.0 * math.pi / n
        # n, N/2, 2/N, 1 − N², Newton's tolerance and step limit (¼ bin) [rad/sample], (N/2)².
        self.newton_constants = (n, 0.5 * n, 2.0 / n, 1.0 - n * n, _NEWTON_TOLERANCE * self.bin_omega_step,
                                 0.25 * self.bin_omega_step, 0.25 * n * n)
        self.omega_lo = 2.0 * math.pi * (k_lo - 0.5) / n
        self.omega_hi = 2.0 * math.pi * (k_hi + 0.5) / n
        self.edge_lo = 2.0 * math.pi * (_EDGE_BINS - 0.5) / n  # bounds for harmonics outside the band
        self.edge_hi = 2.0 * math.pi * (nyquist_bin - _EDGE_BINS + 0.5) / n
        # Significance by a cell-averaging CFAR on blocks of _BLOCK bins: a block's noise mean is the mean power of
        # the blocks 2 and 3 away on either side (bins 8 … 31 away; clipped at the ends of the region).
        self.cfar_blocks = size // _BLOCK
        b = np.arange(self.cfar_blocks)
        count = (np.minimum(self.cfar_blocks, b + 4) - np.maximum(0, b - 3)) - (
            np.minimum(self.cfar_blocks, b + 2) - np.maximum(0, b - 1))
        self.cfar_scale = peak_ratio / (_BLOCK * np.maximum(count, 1))  # sums of those blocks → threshold
        # Hann taps on the rectangular spectrum of a tone, with the bins' DFT phase e^{jπk/N} (relative to the first
        # bin of a model slice; the slice's own phase goes into the tone's coefficients).
        self.hann_taps = _HANN_TAPS * np.exp(1j * math.pi / n * np.arange(_HANN_TAPS.shape[0]))[:, None]
        self.hann_taps_floats = self.hann_taps.view(np.float64)  # (L + 2, 2L): real and imaginary parts
        self._local = threading.local()

    def work(self) -> _Work:
        """This thread's work arrays for the plan (created on first use)."""
        work = getattr(self._local, "work", None)
        if work is None:
            work = self._local.work = _Work(self)
        return work


class _Work:
    """One thread's work arrays for a plan, and the views into them that the analysis uses.

    Allocated once, so that a window costs no array allocations or view constructions on the usual path: at
    N = 2048 numpy's per-call overhead, not arithmetic, dominates the cost. For the same reason the analysis calls
    ufuncs with ``out`` positional and ``ndarray.dot`` rather than ``np.dot`` (which first goes through numpy's
    Python-level ``__array_function__`` dispatch).
    """

    def __init__(self, plan: _Plan) -> None:
        n, q, length, size, m = plan.n, plan.blocks, plan.block, plan.size, plan.cfar_blocks
        self.padded = np.zeros(q * length)  # the mean-removed window, zero-padded to whole blocks
        self.xt = self.padded[:n]
        self.xt_next, self.xt_previous = self.xt[1:], self.xt[:-1]
        self.equal = np.empty(n - 1, dtype=bool)
        self.blocks = self.padded.reshape(q, length)  # (Q, L)
        self.windowed = np.empty(n)
        self.spectrum_full = np.empty(n // 2 + 1, dtype=np.complex128)
        self.spectrum = self.spectrum_full[plan.e_lo : plan.e_hi + 1]  # the analysed region
        self.spectrum_floats = self.spectrum.view(np.float64)
        self.squares = np.empty(2 * size)
        self.squares_re, self.squares_im = self.squares[0::2], self.squares[1::2]
        self.residual_power = np.empty(size)  # first the measured power, then what the fitted tones leave of it
        self.band = self.residual_power[plan.s_lo : plan.s_hi + 1]
        self.power = np.empty(size)  # the measured power, when the residual has overwritten it
        self.cells = self.residual_power[: m * _BLOCK].reshape(m, _BLOCK)  # CFAR blocks
        padded_sums = np.zeros(m + 6)  # block sums with three empty blocks at each end
        self.sums = padded_sums[3 : 3 + m]
        self.pairs = np.empty(m + 5)  # blocks b−3 + b−2, …
        self.pairs_left, self.pairs_right = padded_sums[:-1], padded_sums[1:]
        self.pairs_low, self.pairs_high = self.pairs[:m], self.pairs[5:]
        self.level = np.empty(m)
        self.level_column = self.level[:, None]
        self.excess = np.empty((m, _BLOCK), dtype=bool)
        # Moments.
        self.phases = np.empty((q + length, 1), dtype=np.complex128)
        self.phases_a, self.phases_b = self.phases[:q], self.phases[q:]
        self.steps = np.empty((length, _MOMENTS), dtype=np.complex128)
        self.steps_floats = self.steps.view(np.float64)
        self.inner = np.empty((q, 2 * _MOMENTS))
        self.inner_complex = self.inner.view(np.complex128)
        self.inner_pairs = self.inner.reshape(-1, 2)
        self.moments = np.empty((_MOMENTS, 2))
        self.moments_complex = self.moments.view(np.complex128)[:, 0]
        # A tone's Hann spectrum over ±_MODEL bins.
        width = 2 * _MODEL + 1
        self.parameters = np.empty(6)
        self.half_phase = self.parameters[:2]
        self.coefficients = self.parameters[2:].view(np.complex128)
        self.inverse = np.empty((width + 2, 2))
        self.inverse_flat = self.inverse.reshape(-1)
        self.inverse_rows = self.inverse.T
        self.kernel = np.empty((2, 2 * width))
        self.kernel_complex = self.kernel.view(np.complex128)
        self.model = np.empty(width, dtype=np.complex128)
        self.region = np.empty(width, dtype=np.complex128)
        self.region_floats = self.region.view(np.float64)
        self.region_squares = np.empty(2 * width)
        self.region_re, self.region_im = self.region_squares[0::2], self.region_squares[1::2]


class _Moments:
    """The moments Z_p = Σ u^p x_m e^{jω_e m} of the mean-removed window at ω_e (their Taylor continuation to nearby
    ω is inlined in ``ToneEstimator._newton``)."""

    __slots__ = ("half", "omega", "z")

    def __init__(self, plan: _Plan, work: _Work, omega: float) -> None:
        phases = work.phases
        np.multiply(plan.phase_indices, omega, phases)
        np.exp(phases, phases)  # a_q, then b_r
        np.multiply(work.phases_b, plan.beta_powers, work.steps)  # b_r β_r^j
        work.blocks.dot(work.steps_floats, work.inner)  # Y[q, j]
        np.multiply(work.inner_complex, work.phases_a, work.inner_complex)  # a_q Y[q, j]
        plan.moment_weights.dot(work.inner_pairs, work.moments)
        self.z = work.moments_complex.tolist()
        self.omega = omega
        self.half = plan.half

    def correlations(self, omega: float) -> tuple[float, float]:
        """(C0, S0) at ``omega``: Σ x_m cos(ωm) and Σ x_m sin(ωm)."""
        z0, z1, z2, z3, z4, z5 = self.z
        t = 1j * (omega - self.omega) * self.half
        a0 = z0 + t * (z1 + t / 2 * (z2 + t / 3 * (z3 + t / 4 * (z4 + t / 5 * z5))))
        return a0.real, a0.imag


@dataclass(slots=True)
class _Fit:
    """A tone being fitted: frequency [rad/sample], linear coefficients, and the moments used."""

    omega: float
    a: float
    b: float
    moments: _Moments
    seed: float
    lo: float  # bounds of ω [rad/sample]
    hi: float
    wandered: bool = False
    energy: float = 0.0  # fitted energy a·C + b·S
    parent: _Fit | None = None  # for a harmonic: the mode it belongs to


class ToneEstimator:
    """Estimate the squeal tone(s) of windows of wheel-vibration samples (see the module docstring for the method).

    Parameters
    ----------
    sample_rate : float
        Sample rate [Hz], > 0.
    quantity : {"acceleration", "velocity", "displacement"}
        What the samples measure, in m/s², m/s or m; sets the conversion to the displacement amplitude X0.
    band : (float, float)
        Search band [Hz] for the wheel modes; its upper edge is clipped to 3 bins below Nyquist and its lower edge
        to 3 bins above DC.
    max_tones : int
        Most wheel modes reported per window, ≥ 1.
    window_size : int or None
        Window length [samples], ≥ ``MIN_WINDOW``, which lets everything be precomputed; then shorter windows are
        invalid ("too short") and longer ones a ValueError. None accepts any length (plans are cached per length).
    clip_level : float or None
        Saturation level of the sensor [measured quantity], > 0: a run of ``clip_run`` samples with
        |x| ≥ clip_level makes the window invalid. Independently of it, a run of ``clip_run`` samples at the
        window's own maximum or minimum value (far from the mean) is treated as saturation.
    clip_run : int
        Run length [samples] that counts as saturation, ≥ 2.
    detection_threshold : float
        Lowest coherent SNR η·N [dB] at which a component is reported as a tone (default 15 dB: a noise-only window
        exceeds it about once in 10³–10⁴ windows).
    peak_threshold : float
        Lowest ratio [dB] of a residual spectral peak to its local (CFAR) noise mean for it to be a further mode
        candidate or a harmonic.
    max_harmonics : int
        Highest harmonic order checked, ≥ 1 (1 disables harmonic detection).

    Notes
    -----
    ``analyse`` keeps its work arrays per thread (allocated on a thread's first window of a given length), so one
    estimator may serve several threads.
    """

    def __init__(
        self,
        sample_rate: float,
        *,
        quantity: Quantity = "acceleration",
        band: tuple[float, float] = (400.0, 10_000.0),
        max_tones: int = 2,
        window_size: int | None = None,
        clip_level: float | None = None,
        clip_run: int = 3,
        detection_threshold: float = 15.0,
        peak_threshold: float = 14.0,
        max_harmonics: int = 10,
    ) -> None:
        self.sample_rate = _require_positive_finite("sample_rate", sample_rate)
        if quantity not in QUANTITIES:
            raise ValueError(f"quantity must be one of {', '.join(QUANTITIES)}, got {quantity!r}")
        self.quantity: Quantity = quantity
        self._order = _DISPLACEMENT_ORDER[quantity]
        try:
            low, high = (float(edge) for edge in band)
        except (TypeError, ValueError):
            raise ValueError(f"band must be a pair (low, high) of frequencies [Hz], got {band!r}") from None
        nyquist = 0.5 * self.sample_rate
        if not (math.isfinite(low) and math.isfinite(high) and 0.0 <= low < high):
            raise ValueError(f"band must satisfy 0 <= low < high (finite, Hz), got {band!r}")
        if low >= nyquist:
            raise ValueError(f"band low edge must be below Nyquist = sample_rate / 2 = {nyquist:g} Hz, got {low:g}")
        self.band = (low, min(high, nyquist))
        self.max_tones = _require_int("max_tones", max_tones, 1)
        self.window_size = None if window_size is None else _require_int("window_size", window_size, MIN_WINDOW)
        self.clip_level = None if clip_level is None else _require_positive_finite("clip_level", clip_level)
        self.clip_run = _require_int("clip_run", clip_run, 2)
        self.max_harmonics = _require_int("max_harmonics", max_harmonics, 1)
        for name, value in (("detection_threshold", detection_threshold), ("peak_threshold", peak_threshold)):
            if not math.isfinite(float(value)):
                raise ValueError(f"{name} must be a finite number [dB], got {value!r}")
        self.detection_threshold = float(detection_threshold)
        self.peak_threshold = float(peak_threshold)
        self._min_coherent_snr = 10.0 ** (self.detection_threshold / 10.0)
        self._min_peak_ratio = 10.0 ** (self.peak_threshold / 10.0)
        self._inverse_peak_ratio = 1.0 / self._min_peak_ratio
        self._hertz_per_radian = self.sample_rate / (2.0 * math.pi)
        self._half_sample_rate = 0.5 * self.sample_rate
        self._plans: dict[int, _Plan] = {}
        self._fixed_plan: _Plan | None = None
        if self.window_size is not None:
            plan = self._fixed_plan = self._plan(self.window_size)
            if not plan.usable:
                raise ValueError(
                    f"band {self.band[0]:g}–{self.band[1]:g} Hz spans fewer than {MIN_BAND_BINS} usable bins of "
                    f"{plan.bin_width:g} Hz with window_size = {self.window_size} at sample_rate = "
                    f"{self.sample_rate:g} Hz: widen the band or lengthen the window"
                )

    def _plan(self, n: int) -> _Plan:
        plan = self._plans.get(n)
        if plan is None:
            if len(self._plans) >= 8:
                self._plans.pop(next(iter(self._plans)))
            plan = self._plans[n] = _Plan(n, self.sample_rate, self.band, self._min_peak_ratio)
        return plan

    # -- input checks -----------------------------------------------------------------------------------------
    def _as_samples(self, samples: np.ndarray) -> np.ndarray:
        x = np.asarray(samples)
        if x.dtype not in (np.float32, np.float64):
            raise ValueError(f"samples must be a float32 or float64 array, got dtype {x.dtype}")
        if x.ndim != 1:
            raise ValueError(f"samples must be one-dimensional, got shape {x.shape}")
        if self.window_size is not None and x.size > self.window_size:
            raise ValueError(f"samples must hold window_size = {self.window_size} samples, got {x.size}")
        return x

    def _invalid(self, reason: str, n: int) -> ToneAnalysis:
        return ToneAnalysis.invalid(reason, self.sample_rate, n)

    def _screen(self, x: np.ndarray) -> str | None:
        """Why the window cannot be analysed (non-finite, constant, saturated), or None."""
        top = float(np.maximum.reduce(x))
        bottom = float(np.minimum.reduce(x))
        if not math.isfinite(top - bottom):
            bad = int(np.count_nonzero(~np.isfinite(x)))
            return f"non-finite samples: {bad} NaN/Inf"
        if top == bottom:
            return "all-zero window" if top == 0.0 else f"constant window (value {top:g})"
        run = self.clip_run
        if self.clip_level is not None:
            level = self.clip_level * (1.0 - 1e-6)  # float32 rounding of the rail value
            mask = np.abs(x) >= level
            if np.count_nonzero(mask) >= run:
                longest = _longest_run(mask)
                if longest >= run:
                    return f"clipped: {longest} consecutive samples at |x| >= clip_level = {self.clip_level:g}"
        for value in (top, bottom):
            if np.count_nonzero(x == value) >= run:
                longest = _longest_run(x == value)
                if longest >= run:
                    # An extreme only counts as a rail if it is far from the bulk (a lone impulse on zeros is not).
                    mean = float(np.mean(x, dtype=np.float64))
                    spread = float(np.std(x, dtype=np.float64))
                    if abs(value - mean) >= 0.5 * spread:
                        return f"saturated: {longest} consecutive samples at the window's extreme value {value:g}"
        return None

    # -- analysis ---------------------------------------------------------------------------------------------
    def analyse(self, samples: np.ndarray) -> ToneAnalysis:
        """Analyse one window.

        Parameters
        ----------
        samples : ndarray
            1-D float32 or float64 samples in the measured quantity, oldest first.

        Returns
        -------
        ToneAnalysis
            Invalid (``valid=False``, no tones, a ``reason``) for NaN/Inf, constant or all-zero, saturated and too
            short windows.

        Raises
        ------
        ValueError
            For a non-float dtype, a non-1-D array, or more samples than ``window_size``.
        """
        x = samples
        if type(x) is np.ndarray and x.dtype is _FLOAT64 and x.ndim == 1 and x.size == self.window_size:
            n = x.size  # the usual window: a float64 array of window_size samples, whose plan is usable
            plan = self._fixed_plan
            double = True
        else:
            if type(x) is not np.ndarray or x.ndim != 1 or x.dtype not in _FLOATS or (
                    self.window_size is not None and x.size > self.window_size):
                x = self._as_samples(samples)
            n = x.size
            required = self.window_size or MIN_WINDOW
            if n < required:
                return self._invalid(f"too short: {n} samples, need {required}", n)
            plan = self._fixed_plan if n == self.window_size else self._plan(n)
            if not plan.usable:
                return self._invalid(
                    f"too short for the band: {n} samples give fewer than {MIN_BAND_BINS} bins in "
                    f"{self.band[0]:g}–{self.band[1]:g} Hz", n)
            double = x.dtype == np.float64
        mean = (x.dot(plan.ones) if double else float(np.add.reduce(x, dtype=np.float64))) / n
        if not math.isfinite(mean):
            return self._invalid(self._screen(x) or "samples too large (sum overflows)", n)
        work = plan.work()
        xt = work.xt
        if double:
            np.subtract(x, mean, xt)
        else:  # in float64, not float32 (a Python float does not promote)
            np.subtract(x, mean, out=xt, dtype=np.float64)
        # Saturation needs equal consecutive samples: without any (the usual case for real, noisy data) only the
        # energy has to be checked, which NaN and Inf make non-finite. (Equal samples stay equal without the mean;
        # the converse can fail by rounding, which only costs the exact screen.)
        if self.clip_level is not None or np.count_nonzero(np.equal(work.xt_next, work.xt_previous, work.equal)):
            reason = self._screen(x)
            if reason is not None:
                return self._invalid(reason, n)
        energy = float(xt.dot(xt))
        if not (math.isfinite(energy) and energy > 0.0):
            reason = self._screen(x) or ("constant window" if energy == 0.0 else "samples too large (energy overflows)")
            return self._invalid(reason, n)
        return self._analyse(plan, work, energy)

    def _analyse(self, plan: _Plan, work: _Work, energy: float) -> ToneAnalysis:
        n = plan.n
        np.multiply(work.xt, plan.window, work.windowed)
        _rfft(work.windowed, work.spectrum_full)
        squares = work.squares
        np.multiply(work.spectrum_floats, work.spectrum_floats, squares)
        np.add(work.squares_re, work.squares_im, work.residual_power)  # measured power, until _residual
        seed = self._seed(plan, work.residual_power, plan.s_lo + int(work.band.argmax()))
        mode = _Fit(seed, 0.0, 0.0, _Moments(plan, work, seed), seed, plan.omega_lo, plan.omega_hi, False, 0.0, None)
        self._newton(plan, work, mode, ())
        modes = [mode]
        residual_power, level, peaks = self._residual(plan, work, modes, measured=True)
        power = work.power
        if peaks:  # the measured power is needed again
            np.add(work.squares_re, work.squares_im, power)
        unresolved = False
        while peaks and len(modes) < self.max_tones:
            candidate = self._next_mode(plan, power, residual_power, peaks, modes)
            if candidate is None:
                break
            seed = self._seed(plan, residual_power, candidate)
            modes.append(self._fit(plan, work, seed, modes, plan.omega_lo, plan.omega_hi))
            self._sweep(plan, work, modes)
            collapsed = self._collapsed(plan, modes)
            if collapsed:  # the candidate was the skirt of a blend, not a separate mode
                modes.pop()
                unresolved = True
                self._sweep(plan, work, modes)
            self._joint_amplitudes(plan, modes)
            residual_power, level, peaks = self._residual(plan, work, modes)
            if collapsed:
                break
        # Other strong components leak into the modes' rectangular fit (a bias ∝ amplitude ratio / distance in bins,
        # tens of CRLB σ at high SNR for a harmonic at −18 dB): fit the significant harmonics, and any other peak
        # whose leakage matters, jointly with the modes. They are not reported as modes.
        fits = modes
        extras: list[_Fit] = []
        if peaks:
            extras = self._extras(plan, work, residual_power, level, peaks, modes)
            if extras:
                fits = modes + extras
                self._sweep(plan, work, extras + modes, sweeps=2)  # the extras first: each is fitted with all else held
                self._joint_amplitudes(plan, fits)
                # From here on only the bins near a mode are read (its main lobe and CFAR cells, ±31 bins): the
                # fits whose ±_MODEL-bin spectra reach them are enough.
                reach = _NEAR_MODE * plan.bin_omega_step
                near = [fit for fit in fits if any(abs(fit.omega - mode.omega) <= reach for mode in modes)]
                residual_power, level, _ = self._residual(plan, work, near, peaks=False)
        fitted = sum(fit.energy for fit in fits) if len(fits) > 1 else fits[0].energy
        noise_var = max(energy - fitted, 0.0) / (n - 1 - 3 * len(fits))
        floor = 1e-32 * energy / n  # float64 rounding: keeps σ and the SNR finite for noiseless windows

        tones: list[Tone] = []
        best_tonality = -math.inf
        last_block = level.size - 1
        s_lo, s_hi = plan.s_lo, plan.s_hi
        hertz = self._hertz_per_radian
        for fit in modes:
            omega, a, b = fit.omega, fit.a, fit.b
            index = round(omega * plan.bins_per_radian) - plan.e_lo
            if index < s_lo:
                index = s_lo
            elif index > s_hi:
                index = s_hi
            block = index // _BLOCK
            local_noise = level.item(block if block < last_block else last_block) * self._inverse_peak_ratio
            local_var = local_noise / plan.window_power
            if local_var < floor:
                local_var = floor
            amplitude2 = a * a + b * b
            eta = amplitude2 / (2.0 * local_var)
            # The Hann main lobe must hold the power the fitted tone predicts (Σ over 5 bins of the Hann kernel² is
            # 1.5 whatever the offset): a transient that the rectangular fit turns into a "tone" but the Hann
            # window hardly sees (e.g. an impulse at the window's edge) is no evidence of a tone.
            tone_power = 0.0625 * amplitude2 * n * n  # Hann peak-bin power (A·N/4)²
            lobe = sum(squares[2 * (index - _LOBE) : 2 * (index + _LOBE + 1)].tolist())  # measured power
            if tone_power > 0.0:
                share = lobe / (1.5 * tone_power)
                evidence = eta * share if share < 1.0 else eta
            else:
                evidence = 0.0
            frequency = omega * hertz
            khz = 1e-3 * frequency
            bandwidth = 25.0 + 75.0 * (1.0 + 1.4 * khz * khz) ** 0.69
            if bandwidth < plan.min_noise_bandwidth:
                bandwidth = plan.min_noise_bandwidth
            tonality = 10.0 * math.log10(
                (1e-300 if evidence < 1e-300 else evidence) * self._half_sample_rate / bandwidth)
            if tonality > best_tonality:
                best_tonality = tonality
            if evidence * n < self._min_coherent_snr:
                continue
            if fit.wandered:
                unresolved = True
            else:
                # A second mode inside the main lobe leaves residual there far above noise (unresolved).
                residual_lobe = sum(residual_power[index - _LOBE : index + _LOBE + 1].tolist())
                if residual_lobe > _UNRESOLVED_RATIO * (2 * _LOBE + 1) * local_noise and (
                        residual_lobe > _UNRESOLVED_FLOOR * tone_power):
                    unresolved = True
            harmonics = tuple(h.omega * hertz for h in fits if h.parent is fit) if extras else ()
            # Uncertainties: the Cramér–Rao bounds at the measured SNR (module docstring); ω in rad/sample.
            amplitude = math.sqrt(amplitude2)
            frequency_std = math.sqrt(12.0 / (eta * n * (n * n - 1.0))) * hertz
            amplitude_std = math.sqrt(2.0 * local_var / n)
            order = self._order
            displacement = amplitude / (2.0 * math.pi * frequency) ** order
            relative = math.hypot(amplitude_std / amplitude, order * frequency_std / frequency)
            phase = math.remainder(math.atan2(-b, a) - omega * plan.centre, 2.0 * math.pi)
            if phase <= -math.pi:
                phase += 2.0 * math.pi
            tone = _new(Tone)  # Tone(...) without the per-field object.__setattr__ of a frozen __init__
            tone.__dict__.update(
                frequency=frequency, amplitude=amplitude, displacement_amplitude=displacement, phase=phase, snr=eta,
                frequency_std=frequency_std, amplitude_std=amplitude_std,
                displacement_amplitude_std=displacement * relative, harmonics=harmonics,
                noise_std=math.sqrt(local_var), tonality=tonality)
            tones.append(tone)
        if len(tones) > 1:
            tones.sort(key=lambda tone: -tone.amplitude)
        reason = None
        if not tones:
            reason = "no tone above the detection threshold"
            unresolved = False
        elif unresolved:
            reason = (f"unresolved: a second mode closer than the resolution ({plan.bin_width:.3g} Hz) blends into "
                      "a reported tone")
        analysis = _new(ToneAnalysis)  # ToneAnalysis(...), as for Tone above
        analysis.__dict__.update(
            tones=tuple(tones), noise_std=math.sqrt(max(noise_var, floor)), tonality=best_tonality, valid=True,
            reason=reason, unresolved=unresolved, sample_rate=self.sample_rate, window_size=n)
        return analysis

    # -- pieces -----------------------------------------------------------------------------------------------
    @staticmethod
    def _seed(plan: _Plan, power: np.ndarray, index: int) -> float:
        """Coarse frequency [rad/sample] at a peak of a Hann power spectrum: exact 3-bin Hann interpolation.

        For a complex exponential the Hann magnitudes at the peak bin and its neighbours give the offset exactly,
        δ = 2(|H₊| − |H₋|)/(|H₋| + 2|H₀| + |H₊|); the image and noise leave an error that the fit removes.
        """
        if 0 < index < power.size - 1:
            lo, mid, hi = power[index - 1 : index + 2].tolist()
            lo, mid, hi = math.sqrt(lo), math.sqrt(mid), math.sqrt(hi)
        else:
            lo = math.sqrt(power[index - 1]) if index > 0 else 0.0
            mid = math.sqrt(power[index])
            hi = math.sqrt(power[index + 1]) if index + 1 < power.size else 0.0
        denominator = lo + 2.0 * mid + hi
        offset = 2.0 * (hi - lo) / denominator if denominator > 0.0 else 0.0
        offset = min(max(offset, -0.5), 0.5)
        return (plan.e_lo + index + offset) / plan.bins_per_radian

    def _fit(
        self, plan: _Plan, work: _Work, seed: float, others: list[_Fit], lo: float, hi: float,
        parent: _Fit | None = None,
    ) -> _Fit:
        fit = _Fit(seed, 0.0, 0.0, _Moments(plan, work, seed), seed, lo, hi, False, 0.0, parent)
        self._newton(plan, work, fit, others)
        return fit

    @staticmethod
    def _newton(plan: _Plan, work: _Work, fit: _Fit, others: list[_Fit]) -> None:
        """Maximise the concentrated LS objective J(ω) of ``fit`` with ``others`` held fixed; set ω, a, b, energy.

        Newton's method from the coarse frequency; it stops once a step is below 10⁻³ bin (the quadratic
        convergence leaves ~10⁻⁶ bin) and carries C, S to the last step by their Taylor series. After a step below
        10⁻² bin (most windows below ~30 dB SNR), one chord step (J' anew, the J'' of that step: no second
        derivatives) ends it; it leaves ~κ²·step³ with κ = J'''/2J'' below 1 per bin, ~10⁻⁶ bin again, for half the
        work of a Newton step.
        """
        n, half_n, two_over_n, curvature, tolerance, limit, h2 = plan.newton_constants
        h = half_n
        lo, hi = fit.lo, fit.hi
        omega = fit.omega
        moments = fit.moments
        sin, cos = math.sin, math.cos
        chord, j2 = False, -1.0
        chord_limit = 10.0 * tolerance
        # The other tones (held fixed): coefficients, mean over the window (a·D(w)/N, removed with the DC), and the
        # sines and cosines of w/2 and Nw/2.
        terms = []
        for o in others:
            if o.a == 0.0 and o.b == 0.0:  # not fitted yet: nothing to subtract
                continue
            shw, snw = sin(0.5 * o.omega), sin(half_n * o.omega)
            terms.append((o.a, o.b, o.a * (snw / shw) / n, shw, cos(0.5 * o.omega), snw, cos(half_n * o.omega)))
        for _ in range(_NEWTON_STEPS):
            z0, z1, z2, z3, z4, z5 = moments.z
            if chord:
                # The chord step: J' at ω, J'' of the last step (the second derivatives are not needed).
                t = 1j * h * (omega - moments.omega)
                t2, t3, t4 = 0.5 * t, _THIRD * t, 0.25 * t
                a0 = z0 + t * (z1 + t2 * (z2 + t3 * (z3 + t4 * (z4 + 0.2 * t * z5))))
                a1 = z1 + t * (z2 + t2 * (z3 + t3 * (z4 + t4 * z5)))
                c, s, cd, sd = a0.real, a0.imag, -h * a1.imag, h * a1.real
                sh, ch, sn, cn = sin(0.5 * omega), cos(0.5 * omega), sin(half_n * omega), cos(half_n * omega)
                dw = sn / sh
                dw1 = (n * cn * sh - sn * ch) / (2.0 * sh * sh)
                sh, ch, sn, cn = 2.0 * sh * ch, ch * ch - sh * sh, 2.0 * sn * cn, cn * cn - sn * sn  # at 2ω
                d2w = sn / sh
                d2w1 = (n * cn * sh - sn * ch) / (2.0 * sh * sh)
                p = half_n + 0.5 * d2w - dw * dw / n
                q = half_n - 0.5 * d2w
                pd = d2w1 - two_over_n * dw * dw1
                qd = -d2w1
                cp, sq = c / p, s / q
                step = -(cp * (2.0 * cd - cp * pd) + sq * (2.0 * sd - sq * qd)) / j2
                if step > limit:
                    step = limit
                elif step < -limit:
                    step = -limit
                if not lo <= omega + step <= hi:
                    step = min(max(omega + step, lo), hi) - omega
                c += step * cd
                s += step * sd
                p += step * pd
                q += step * qd
                omega += step
                break
            # C, S and derivatives at ω by the moments' Taylor series (_Moments.at, inlined).
            if omega == moments.omega:  # at the expansion point (the first step from the seed)
                a0, a1, a2 = z0, z1, z2
            else:
                t = 1j * h * (omega - moments.omega)
                t2, t3, t4 = 0.5 * t, _THIRD * t, 0.25 * t
                a0 = z0 + t * (z1 + t2 * (z2 + t3 * (z3 + t4 * (z4 + 0.2 * t * z5))))
                a1 = z1 + t * (z2 + t2 * (z3 + t3 * (z4 + t4 * z5)))
                a2 = z2 + t * (z3 + t2 * (z4 + t3 * z5))
            c0, s0, c1, s1, c2, s2 = a0.real, a0.imag, h * a1.real, h * a1.imag, h2 * a2.real, h2 * a2.imag
            # D(ω) and D(2ω) with their derivatives (_dirichlet, inlined) from the sines and cosines of ω/2, Nω/2.
            sh0, ch0, sn0, cn0 = sin(0.5 * omega), cos(0.5 * omega), sin(half_n * omega), cos(half_n * omega)
            v = n * cn0 * sh0 - sn0 * ch0
            dw = sn0 / sh0
            dw1 = v / (2.0 * sh0 * sh0)
            dw2 = sn0 * curvature / (4.0 * sh0) - v * ch0 / (2.0 * sh0 * sh0 * sh0)
            sh, ch, sn, cn = 2.0 * sh0 * ch0, ch0 * ch0 - sh0 * sh0, 2.0 * sn0 * cn0, cn0 * cn0 - sn0 * sn0  # at 2ω
            v = n * cn * sh - sn * ch
            d2w = sn / sh
            d2w1 = v / (2.0 * sh * sh)
            d2w2 = sn * curvature / (4.0 * sh) - v * ch / (2.0 * sh * sh * sh)
            for a, b, mu, shw, chw, snw, cnw in terms:
                # D(ω ∓ w) with derivatives, the half-angle sines and cosines by angle addition.
                sh, ch = sh0 * chw - ch0 * shw, ch0 * chw + sh0 * shw
                sn, cn = sn0 * cnw - cn0 * snw, cn0 * cnw + sn0 * snw
                v = n * cn * sh - sn * ch
                dm = sn / sh
                dm1 = v / (2.0 * sh * sh)
                dm2 = sn * curvature / (4.0 * sh) - v * ch / (2.0 * sh * sh * sh)
                sh, ch = sh0 * chw + ch0 * shw, ch0 * chw - sh0 * shw
                sn, cn = sn0 * cnw + cn0 * snw, cn0 * cnw - sn0 * snw
                v = n * cn * sh - sn * ch
                dp = sn / sh
                dp1 = v / (2.0 * sh * sh)
                dp2 = sn * curvature / (4.0 * sh) - v * ch / (2.0 * sh * sh * sh)
                c0 -= 0.5 * a * (dm + dp) - mu * dw
                c1 -= 0.5 * b * (dm1 - dp1)
                c2 -= -0.5 * a * (dm2 + dp2) + mu * dw2
                s0 -= 0.5 * b * (dm - dp)
                s1 -= -0.5 * a * (dp1 + dm1) + mu * dw1
                s2 -= 0.5 * b * (dp2 - dm2)
            # C = c0, C' = −s1, C'' = −c2; S = s0, S' = c1, S'' = −s2; P = Σ c̃², Q = Σ s² and derivatives.
            c, cd, cdd, s, sd, sdd = c0, -s1, -c2, s0, c1, -s2
            p = half_n + 0.5 * d2w - dw * dw / n
            q = half_n - 0.5 * d2w
            pd = d2w1 - two_over_n * dw * dw1
            qd = -d2w1
            pdd = 2.0 * d2w2 - two_over_n * (dw1 * dw1 + dw * dw2)
            qdd = -2.0 * d2w2
            cp, sq = c / p, s / q
            j1 = cp * (2.0 * cd - cp * pd) + sq * (2.0 * sd - sq * qd)
            j2 = ((2.0 * (cd * cd + c * cdd) - cp * (4.0 * cd * pd + c * pdd) + 2.0 * cp * cp * pd * pd) / p
                  + (2.0 * (sd * sd + s * sdd) - sq * (4.0 * sd * qd + s * qdd) + 2.0 * sq * sq * qd * qd) / q)
            step = -j1 / j2 if j2 < 0.0 else math.copysign(0.4 * limit, j1)  # 0.1 bin uphill
            if step > limit:
                step = limit
            elif step < -limit:
                step = -limit
            inside = lo <= omega + step <= hi
            if not inside or abs(step) < tolerance:
                if not inside:
                    step = min(max(omega + step, lo), hi) - omega
                c += step * (cd + 0.5 * step * cdd)
                s += step * (sd + 0.5 * step * sdd)
                p += step * pd
                q += step * qd
                omega += step
                break
            # A step below 10⁻² bin leaves κ·step² ≲ 10⁻⁴ bin (κ < 1/bin): one chord step then leaves ~κ²·step³.
            chord = j2 < 0.0 and not others and abs(step) < chord_limit
            omega += step
            if abs(omega - moments.omega) * h > _REACH:
                moments = fit.moments = _Moments(plan, work, omega)
        fit.omega = omega
        fit.wandered = abs(omega - fit.seed) > 6.0 * limit  # 1.5 bins
        fit.a = c / p
        fit.b = s / q
        fit.energy = fit.a * c + fit.b * s

    def _sweep(self, plan: _Plan, work: _Work, fits: list[_Fit], sweeps: int = _SWEEPS) -> None:
        """Block coordinate descent: refit each tone with the others subtracted until the frequencies settle."""
        for _ in range(sweeps):
            change = 0.0
            for i, fit in enumerate(fits):
                before = fit.omega
                self._newton(plan, work, fit, fits[:i] + fits[i + 1 :])
                change = max(change, abs(fit.omega - before))
            if change < 1e-4 * plan.bin_omega_step:
                break

    @staticmethod
    def _collapsed(plan: _Plan, fits: list[_Fit]) -> bool:
        """True when the newest fit ended within two bins of another (no longer a separate mode)."""
        newest = fits[-1].omega
        return any(abs(f.omega - newest) < 2.0 * plan.bin_omega_step for f in fits[:-1])

    def _extras(
        self, plan: _Plan, work: _Work, residual_power: np.ndarray, level: np.ndarray, peaks: list[int],
        modes: list[_Fit],
    ) -> list[_Fit]:
        """The significant residual peaks that are harmonics of a mode, or whose leakage would bias one, as fits
        seeded by interpolation (amplitude 0: the joint sweep that follows fits each with all the others held).

        A peak within half a bin of k·f (k = 2 .. max_harmonics) of a mode is its harmonic. Another peak r times a
        mode's amplitude, Δ bins away, shifts the mode's rectangular fit by about r/(πΔ) bin: it is fitted when that
        exceeds a fifth of the mode's CRLB σ (in bins), the strongest influence first, at most ``_MAX_NUISANCE``.
        """
        extras: list[_Fit] = []
        step = plan.bin_omega_step
        centres = [mode.omega * plan.bins_per_radian - plan.e_lo for mode in modes]
        influence_scale = []
        for mode, centre in zip(modes, centres, strict=True):
            amplitude2 = mode.a * mode.a + mode.b * mode.b
            coherent_snr = amplitude2 * plan.window_power * plan.n / max(
                2.0 * float(level[min(round(centre) // _BLOCK, level.size - 1)]) * self._inverse_peak_ratio, 1e-300)
            sigma_bins = math.sqrt(12.0 / max(coherent_snr, 1e-300)) / (2.0 * math.pi)
            influence_scale.append(1.0 / (0.2 * sigma_bins * math.pi * 0.25 * plan.n * math.sqrt(amplitude2) + 1e-300))
        nuisance: list[tuple[float, int]] = []
        fundamentals = [mode.omega * plan.bins_per_radian for mode in modes]  # absolute bins
        for index in peaks:
            value = residual_power[index]
            if not (value >= residual_power[index - 1] and value >= residual_power[index + 1]):
                continue
            seed = self._seed(plan, residual_power, index)
            position = seed * plan.bins_per_radian
            parent = None
            for mode, fundamental in zip(modes, fundamentals, strict=True):
                order = round(position / fundamental)
                if 2 <= order <= self.max_harmonics and abs(position - order * fundamental) <= 0.5:
                    parent = mode
                    break
            if parent is not None:
                lo, hi = max(seed - step, plan.edge_lo), min(seed + step, plan.edge_hi)
                extras.append(_Fit(seed, 0.0, 0.0, _Moments(plan, work, seed), seed, lo, hi, False, 0.0, parent))
                continue
            amplitude = math.sqrt(float(value))
            influence = max(amplitude * scale / max(abs(index - centre), 1.0)
                            for scale, centre in zip(influence_scale, centres, strict=True))
            if influence >= 1.0:
                nuisance.append((influence, index))
        for _, index in sorted(nuisance, reverse=True)[:_MAX_NUISANCE]:
            seed = self._seed(plan, residual_power, index)
            lo, hi = max(seed - step, plan.edge_lo), min(seed + step, plan.edge_hi)
            extras.append(_Fit(seed, 0.0, 0.0, _Moments(plan, work, seed), seed, lo, hi, False, 0.0, None))
        return extras

    @staticmethod
    def _joint_amplitudes(plan: _Plan, fits: list[_Fit]) -> None:
        """Solve the linear coefficients of all tones jointly at their frequencies (sets a, b, energy)."""
        n = plan.n
        k = len(fits)
        if k == 1:
            return  # the single-tone Newton result is already the least-squares solution
        gram_c = [[0.0] * k for _ in range(k)]
        gram_s = [[0.0] * k for _ in range(k)]
        yc = [0.0] * k
        ys = [0.0] * k
        half_n = 0.5 * n
        means = [math.sin(half_n * fit.omega) / math.sin(0.5 * fit.omega) for fit in fits]  # D(ω_i) = N × mean/a
        for i, fi in enumerate(fits):
            yc[i], ys[i] = fi.moments.correlations(fi.omega)
            for j in range(i, k):
                fj = fits[j]
                theta = fi.omega - fj.omega
                dm = math.sin(half_n * theta) / math.sin(0.5 * theta) if i != j else float(n)  # D(ω_i − ω_j)
                theta = fi.omega + fj.omega
                dp = math.sin(half_n * theta) / math.sin(0.5 * theta)  # D(ω_i + ω_j)
                gram_c[i][j] = gram_c[j][i] = 0.5 * (dm + dp) - means[i] * means[j] / n
                gram_s[i][j] = gram_s[j][i] = 0.5 * (dm - dp)
        a = _solve(gram_c, yc.copy())
        b = _solve(gram_s, ys.copy())
        for i, fit in enumerate(fits):
            fit.a, fit.b = a[i], b[i]
            fit.energy = fit.a * yc[i] + fit.b * ys[i]

    def _residual(
        self, plan: _Plan, work: _Work, fits: list[_Fit], measured: bool = False, peaks: bool = True
    ) -> tuple[np.ndarray, np.ndarray, list[int]]:
        """The Hann spectrum's power with the exact spectra of the fitted tones subtracted (±_MODEL bins).

        Works in ``work.residual_power``, which holds the measured power on entry if ``measured``.

        Returns the residual power over the region, the CFAR threshold per block of _BLOCK bins (``peak_threshold``
        times the noise mean of the blocks 2 and 3 away on either side), and (if ``peaks``) the bins whose residual
        exceeds the threshold of their block, away from the fitted tones' main lobes.
        """
        n = plan.n
        size = plan.size
        residual_power = work.residual_power
        if not measured:
            np.add(work.squares_re, work.squares_im, residual_power)
        spectrum = work.spectrum
        residual = spectrum  # each tone's model is subtracted from it; a copy when their regions overlap
        if len(fits) > 1:
            centres = sorted(round(fit.omega * plan.bins_per_radian) for fit in fits)
            if any(high - low <= 2 * _MODEL for low, high in itertools.pairwise(centres)):
                residual = spectrum.copy()
        for fit in fits:
            omega = fit.omega
            offset = omega * plan.bins_per_radian
            nearest = round(offset)
            centre = nearest - plan.e_lo
            i0 = centre - _MODEL
            i1 = centre + _MODEL
            if i0 >= 0 and i1 < size and abs(offset - nearest) > 1e-6:  # the usual case
                # D(ω ∓ ω_k) = (−1)^k sin(Nω/2) / sin((ω ∓ ω_k)/2): one shared numerator; the bin phase
                # (−1)^k e^{−jω_k (N−1)/2} = e^{jπk/N} is e^{jπ i0/N} (here) times the phase in plan.hann_taps.
                scale = 0.5 * math.sin(0.5 * n * omega) * plan.slice_phase[i0]
                minus, plus = scale * complex(fit.a, -fit.b), scale * complex(fit.a, fit.b)
                # (cos ω/2, sin ω/2) and the two coefficients, in one assignment
                work.parameters[:] = (math.cos(0.5 * omega), math.sin(0.5 * omega), minus.real, minus.imag,
                                      plus.real, plus.imag)
                inverse = work.inverse
                plan.half_trig[2 * i0 : 2 * i1 + 6].dot(work.half_phase, work.inverse_flat)  # sin((ω ∓ ω_k)/2)
                np.divide(1.0, inverse, inverse)
                work.inverse_rows.dot(plan.hann_taps_floats, work.kernel)  # Hann spectra of e^{±jωm}
                work.coefficients.dot(work.kernel_complex, work.model)
                region = work.region
                np.subtract(residual[i0 : i1 + 1], work.model, region)
                if residual is not spectrum:
                    residual[i0 : i1 + 1] = region
                np.multiply(work.region_floats, work.region_floats, work.region_squares)
                np.add(work.region_re, work.region_im, residual_power[i0 : i1 + 1])
                continue
            # Clipped at an end of the region, or on a bin.
            i0 = max(0, i0)
            i1 = min(size - 1, i1)
            if i1 < i0:
                continue
            if abs(offset - nearest) > 1e-6:
                scale = 0.5 * math.sin(0.5 * n * omega)
                coefficients = np.array((complex(scale * fit.a, -scale * fit.b), complex(scale * fit.a, scale * fit.b)))
                inverse = np.sin(plan.half_angles[:, i0 : i1 + 3] + 0.5 * omega)
                np.divide(1.0, inverse, inverse)
                rect = (coefficients @ inverse) * plan.bin_sign_phase[i0 : i1 + 3]
            else:  # on a bin: the general form copes with sin(0) = 0
                wk = plan.bin_omega[i0 : i1 + 3]
                rect = 0.5 * plan.bin_phase[i0 : i1 + 3] * (
                    complex(fit.a, -fit.b) * _dirichlet_array(omega - wk, n)
                    + complex(fit.a, fit.b) * _dirichlet_array(omega + wk, n)
                )
            # Hann taps (−¼, ½, −¼) on the rectangular spectrum: bins e_lo + i0 .. e_lo + i1.
            region = residual[i0 : i1 + 1] - (0.5 * rect[1:-1] - 0.25 * (rect[:-2] + rect[2:]))
            if residual is not spectrum:
                residual[i0 : i1 + 1] = region
            squares = region.view(np.float64) ** 2
            np.add(squares[0::2], squares[1::2], residual_power[i0 : i1 + 1])
        # CFAR: a block's noise mean is the mean power of the blocks 2 and 3 away on either side.
        cells = work.cells
        cells.dot(_ONES, work.sums)
        level = work.level  # threshold × noise mean, per block
        np.add(work.pairs_left, work.pairs_right, work.pairs)  # blocks b−3 + b−2, …, b+2 + b+3
        np.add(work.pairs_low, work.pairs_high, level)
        np.multiply(level, plan.cfar_scale, level)
        if not peaks:
            return residual_power, level, []
        excess = work.excess
        np.greater(cells, work.level_column, excess)
        if not np.count_nonzero(excess):  # the usual case: nothing stands out
            return residual_power, level, []
        excess[0, : _EDGE_BINS - 1] = False  # next to DC: the window's mean leaks there
        if not np.count_nonzero(excess):
            return residual_power, level, []
        excess.ravel()[size - _EDGE_BINS + 1 :] = False  # next to Nyquist
        for fit in fits:  # the fitted tones' main lobes
            lobe = round(fit.omega * plan.bins_per_radian) - plan.e_lo
            excess.ravel()[max(lobe - _GUARD, 0) : lobe + _GUARD + 1] = False
        return residual_power, level, np.flatnonzero(excess).tolist()

    def _next_mode(
        self, plan: _Plan, power: np.ndarray, residual_power: np.ndarray, peaks: list[int], modes: list[_Fit]
    ) -> int | None:
        """The strongest significant peak in the search band that may be a further mode, or None.

        By power, not by CFAR ratio (coloured rolling noise would favour a harmonic in a quiet part of the spectrum
        over its louder fundamental); excluded are harmonics of the modes and bins that are not local maxima of the
        measured spectrum (a mis-fit blend leaves residual skirts, not new maxima).
        """
        fundamentals = [mode.omega * plan.bins_per_radian for mode in modes]  # absolute bins
        best, best_power = None, 0.0
        for index in peaks:
            if not plan.s_lo <= index <= plan.s_hi:
                continue
            value = float(residual_power[index])
            if value <= best_power or not (power[index] >= power[index - 1] and power[index] >= power[index + 1]):
                continue
            position = index + plan.e_lo
            if any(2 <= round(position / f) <= self.max_harmonics and abs(position - round(position / f) * f) <= 2.5
                   for f in fundamentals):
                continue
            best, best_power = index, value
        return best


_FLOATS = (np.dtype(np.float64), np.dtype(np.float32))
_FLOAT64 = _FLOATS[0]
_HANN_TAPS = (np.eye(2 * _MODEL + 3, 2 * _MODEL + 1, -1) * 0.5 - 0.25 * (np.eye(2 * _MODEL + 3, 2 * _MODEL + 1)
              + np.eye(2 * _MODEL + 3, 2 * _MODEL + 1, -2))).astype(np.complex128)  # rect (L + 2) @ taps = Hann (L)
_BLOCK = 8  # bins per CFAR block
_ONES = np.ones(_BLOCK)
_MAX_NUISANCE = 3  # further components fitted (not reported) when their leakage matters
_NEAR_MODE = 64  # [bins] a fit this close to a mode reaches its lobe and CFAR cells (31 + _MODEL, with margin)
_UNRESOLVED_RATIO = 10.0  # main-lobe residual over its noise expectation
_UNRESOLVED_FLOOR = 1e-2  # and over the tone's peak-bin power (−20 dB): slow AM/FM leaves less, a second mode more


def estimate_tones(
    samples: np.ndarray,
    sample_rate: float,
    *,
    quantity: Quantity = "acceleration",
    band: tuple[float, float] = (400.0, 10_000.0),
    max_tones: int = 2,
) -> ToneAnalysis:
    """Analyse one window with a one-off :class:`ToneEstimator` (same parameters and result)."""
    return ToneEstimator(sample_rate, quantity=quantity, band=band, max_tones=max_tones).analyse(samples)
