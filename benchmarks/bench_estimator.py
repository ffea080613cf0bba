"""Squeal tone estimator against the Cramér–Rao bound, and its cost.

Monte Carlo over frequencies between bins (uniform fractional offset), random phase and per-sample SNR
η = A²/(2σ²) from −10 dB to +40 dB, for N = 2048 and 4096 at 51.2 kHz. For each cell it prints the frequency and
amplitude RMSE and bias as multiples of √CRLB (Kay 1993, §3.7: var(ω̂) ≥ 12/(η N (N²−1)), var(Â) ≥ 2σ²/N), the
outlier rate (no tone reported, or a frequency error above one bin; RMSE and bias are over the other trials), and
for reference the RMSE of Hann + 3-bin interpolation. Then the case of a second tone 20 dB weaker, 5 to 20 bins
away, and the cost.

Cost: CPU time of this thread (``time.thread_time``, so other processes on a shared machine do not count) per
analysed window, as a multiple of one ``numpy.fft.rfft`` of the same window timed the same way in the same run: each
pass times the rfft of every window, then the analysis of every window; the figure is the median over the passes
of the per-window means (no best-of). The windows are one tone between 600 Hz and 9.5 kHz at per-sample SNR from
−13 to +47 dB. The same for windows that also hold a harmonic (−18 dB), a second mode, or both (two tones with a
harmonic: issue 24 asks ≤ 6 rfft-equivalents there), which take the joint-fit path. Real time: the signals chain
the monitor pipeline runs (``StreamBuffer`` in 1024-sample chunks, ``ToneEstimator.analyse``, ``SquealDetector``)
over a stream at 51.2 kHz with the pipeline's default window 4096 and hop 2048 (and 2048 / 1024), as stream seconds
per CPU second, for a squeal tone and for one with a harmonic.

Two modes and a harmonic (issue 24 item 5): the second mode 10.5 dB weaker, 6 to 30 bins away, and the first's
−18 dB second harmonic, η of the first from 10 to 40 dB; each component's RMSE over its √CRLB from the exact Fisher
matrix of the three tones (tones a few bins apart couple: the single-tone bound would flatter the estimator).

Targets (issue 4): RMSE ≤ 1.05 √CRLB wherever η·N ≥ 20 dB with ≤ 1 % outliers; ≤ 1.1 with the second tone;
≤ 5 rfft-equivalents per window on one tone; ≥ 200× real time. Issue 24 item 5: ≤ 1.05 √CRLB for each component
of two modes with a harmonic, in ≤ 6 rfft-equivalents per window; the cost is also given over only those windows
of the mixed-SNR set in which all three were fitted (in the noisiest ones the harmonic or the second mode is below
the CFAR threshold and the window takes the cheaper one- or two-component path).

Run: ``.venv/bin/python benchmarks/bench_estimator.py [--trials 3000] [--seed 1] [--passes 41]`` (80 s by default at
load average 5 on the 2-core machine). A Monte Carlo ratio from T trials has a standard error of about 1/√(2T)
(1.3 % at 3000).

Floor: ``--floor`` times the stages of a window with two modes and a harmonic each once, with the estimator's own
functions (``stage_floor``), beside the whole analysis of one tone and of the three components: what the cost of
this design cannot go below however few Newton steps, sweeps and residual spectra it took.

A/B: ``--baseline CHECKOUT [--passes 15]`` only compares the cost per window with the estimator of another checkout
(a directory holding ``frictiondamper_ros``, e.g. ``/work/base``), both in this process, timed in alternating
passes over the same windows; it prints the best pass of each in microseconds per window and their ratio (best-of,
unlike the medians above: on a shared machine the best pass is the one least disturbed).
"""

from __future__ import annotations

import argparse
import cProfile
import importlib
import math
import pstats
import sys
import time
from pathlib import Path

import numpy as np

from frictiondamper_ros.signals import SquealDetector, StreamBuffer, ToneEstimator
from frictiondamper_ros.signals.tone import moments, report, residual, spectrum, tone_fit
from frictiondamper_ros.signals.tone.results import DISPLACEMENT_ORDER

FS = 51200.0
SIZES = (2048, 4096)
SNRS_DB = (-10, -5, 0, 5, 10, 20, 30, 40)
BATCH = 250
#: Cost cases: kind of window, label, target [rfft-equivalents] (issue 4: one tone; issue 24 item 5: two tones with
#: a harmonic, which the mixed-SNR set flatters, so the windows where all three were fitted count too).
COST_CASES = (("tone", "one tone", 5.0), ("harmonic", "with a -18 dB harmonic", None),
              ("two", "with a second mode", None), ("two+harmonic", "two tones, a harmonic", 6.0),
              ("two+harmonic, all fitted", "two tones, a harmonic, fitted", 6.0))


def bounds(n: int, eta: float) -> tuple[float, float]:
    """√CRLB of frequency [Hz] and amplitude (unit amplitude) for a real tone in white noise."""
    sigma2 = 1.0 / (2.0 * eta)
    return math.sqrt(12.0 / (eta * n * (n * n - 1.0))) * FS / (2.0 * math.pi), math.sqrt(2.0 * sigma2 / n)


def draw(rng: np.random.Generator, n: int, count: int, estimator: ToneEstimator, second: bool):
    """Random tones between bins inside the band (and optionally a second tone 20 dB weaker, 5–20 bins away)."""
    k_lo, k_hi = estimator.search_bins(n)
    low, high = k_lo + 25, k_hi - 25
    bins = rng.integers(low, high, count) + rng.random(count)
    phases = rng.uniform(-np.pi, np.pi, count)
    t = np.arange(n)
    x = np.cos(2.0 * np.pi * bins[:, None] * t / n + phases[:, None])
    if second:
        offset = rng.choice([-1.0, 1.0], count) * rng.uniform(5.0, 20.0, count)
        x += 0.1 * np.cos(2.0 * np.pi * (bins + offset)[:, None] * t / n + rng.uniform(-np.pi, np.pi, count)[:, None])
    return bins * FS / n, x


def hann_interpolation(x: np.ndarray, n: int, lo: int, hi: int) -> np.ndarray:
    """Frequencies [Hz] by the Hann-window 3-bin interpolation (the reference the issue quotes at ≈ 1.8×)."""
    spectrum = np.abs(np.fft.rfft(x * np.hanning(n + 1)[:-1], axis=1))
    k = lo + np.argmax(spectrum[:, lo : hi + 1], axis=1)
    rows = np.arange(x.shape[0])
    left, mid, right = spectrum[rows, k - 1], spectrum[rows, k], spectrum[rows, k + 1]
    return (k + 2.0 * (right - left) / (left + 2.0 * mid + right)) * FS / n


def monte_carlo(n: int, eta_db: float, trials: int, rng: np.random.Generator, *, second: bool = False) -> dict:
    estimator = ToneEstimator(FS, window_size=n)
    k_lo, k_hi = estimator.search_bins(n)
    eta = 10.0 ** (eta_db / 10.0)
    sigma = math.sqrt(1.0 / (2.0 * eta))
    freq_errors, amp_errors, reference = [], [], []
    outliers = 0
    for start in range(0, trials, BATCH):
        count = min(BATCH, trials - start)
        truth, clean = draw(rng, n, count, estimator, second)
        noisy = clean + sigma * rng.standard_normal(clean.shape)
        reference.append(hann_interpolation(noisy, n, k_lo, k_hi) - truth)
        for frequency, x in zip(truth, noisy, strict=True):
            tones = estimator.analyse(x).tones
            if not tones or abs(tones[0].frequency - frequency) > FS / n:
                outliers += 1
                continue
            freq_errors.append(tones[0].frequency - frequency)
            amp_errors.append(tones[0].amplitude - 1.0)
    bound_f, bound_a = bounds(n, eta)
    f = np.array(freq_errors)
    a = np.array(amp_errors)
    ref = np.concatenate(reference)
    ref = ref[np.abs(ref) <= FS / n]
    return {
        "n": n, "eta_db": eta_db, "eta_n_db": eta_db + 10.0 * math.log10(n),
        "f_rmse": math.sqrt(np.mean(f**2)) / bound_f, "f_bias": np.mean(f) / bound_f,
        "a_rmse": math.sqrt(np.mean(a**2)) / bound_a, "a_bias": np.mean(a) / bound_a,
        "outliers": outliers / trials, "hann": math.sqrt(np.mean(ref**2)) / bound_f,
    }


def fisher_bounds(n: int, omegas: np.ndarray, amplitudes: np.ndarray, phases: np.ndarray,
                  sigma: float) -> tuple[np.ndarray, np.ndarray]:
    """√CRLB of each component's frequency [rad/sample] and amplitude for a sum of real tones plus an offset in
    white noise of σ, from the exact Fisher matrix (Kay 1993, §3.9): tones a few bins apart couple, so the
    single-tone bound would flatter the estimator."""
    m = np.arange(n) - 0.5 * (n - 1)
    angle = omegas[:, None] * m + phases[:, None]
    columns = [np.cos(angle), -amplitudes[:, None] * m * np.sin(angle), -amplitudes[:, None] * np.sin(angle)]
    jacobian = np.vstack([np.vstack(columns), np.ones((1, n))]).T  # (N, 3K + 1): A_i, ω_i, φ_i, offset
    covariance = np.linalg.inv(jacobian.T @ jacobian) * sigma**2
    k = omegas.size
    diagonal = np.sqrt(np.diag(covariance))
    return diagonal[k : 2 * k], diagonal[:k]


def component_estimates(analysis, omegas: np.ndarray) -> list | None:
    """The reported (f1, f2, f_harmonic [Hz], A1, A2) nearest the true (ω1, ω2, 2ω1) [rad/sample], or None unless
    both modes and the harmonic are reported, each within a bin."""
    hertz = FS / (2.0 * math.pi)
    if len(analysis.tones) != 2:
        return None
    modes = [min(analysis.tones, key=lambda tone, w=w: abs(tone.frequency - w * hertz)) for w in omegas[:2]]
    harmonics = [h for tone in analysis.tones for h in tone.harmonics]
    if modes[0] is modes[1] or not harmonics:
        return None
    frequencies = [modes[0].frequency, modes[1].frequency, min(harmonics, key=lambda h: abs(h - omegas[2] * hertz))]
    if any(abs(f - w * hertz) > FS / analysis.window_size for f, w in zip(frequencies, omegas, strict=True)):
        return None
    return [*frequencies, modes[0].amplitude, modes[1].amplitude]


def monte_carlo_components(n: int, eta_db: float, trials: int, rng: np.random.Generator) -> dict:
    """Two modes (the second 10.5 dB weaker, 6–30 bins away) and the first's −18 dB second harmonic, random phases,
    per-sample SNR η of the first: the RMSE of each component's frequency (and of the modes' amplitudes) over
    √(mean exact CRLB), and the share of trials in which the estimator did not report both modes and the harmonic
    within a bin (outliers, left out of the RMSE)."""
    estimator = ToneEstimator(FS, window_size=n)
    k_lo, k_hi = estimator.search_bins(n)
    sigma = math.sqrt(1.0 / (2.0 * 10.0 ** (eta_db / 10.0)))
    hertz = FS / (2.0 * math.pi)
    amplitudes = np.array([1.0, 0.3, 0.125])
    t = np.arange(n) - 0.5 * (n - 1)
    squared, bound2 = np.zeros(5), np.zeros(5)  # f1, f2, f_harmonic, A1, A2
    outliers = 0
    for _ in range(trials):
        k1 = rng.uniform(k_lo + 40, 0.5 * k_hi - 10)  # the harmonic below the band's top
        k2 = k1 + rng.choice([-1.0, 1.0]) * rng.uniform(6.0, 30.0)
        omegas = np.array([k1, k2, 2.0 * k1]) * (2.0 * math.pi / n)
        phases = rng.uniform(-np.pi, np.pi, 3)
        x = (amplitudes[:, None] * np.cos(omegas[:, None] * t + phases[:, None])).sum(axis=0)
        estimates = component_estimates(estimator.analyse(x + sigma * rng.standard_normal(n)), omegas)
        if estimates is None:
            outliers += 1
            continue
        frequency_bounds, amplitude_bounds = fisher_bounds(n, omegas, amplitudes, phases, sigma)
        squared += np.square(np.array(estimates) - np.concatenate((omegas * hertz, amplitudes[:2])))
        bound2 += np.square(np.concatenate((frequency_bounds * hertz, amplitude_bounds[:2])))
    return {"n": n, "eta_db": eta_db, "ratios": np.sqrt(squared / np.maximum(bound2, 1e-300)),
            "outliers": outliers / trials}


def cost_windows(n: int, kind: str = "tone", count: int = 60) -> list[np.ndarray]:
    """Windows for the cost: one tone at mixed SNR ("tone"), plus a harmonic ("harmonic"), a second mode ("two"), or
    both ("two+harmonic": issue 24's two tones with a harmonic of the first)."""
    rng = np.random.default_rng(123)
    t = np.arange(n) / FS
    windows = []
    for _ in range(count):
        frequency = rng.uniform(600.0, 9500.0)
        x = np.cos(2 * np.pi * frequency * t + rng.uniform(-3, 3))
        x += 10 ** rng.uniform(-2.5, 0.5) * rng.standard_normal(n)
        if kind in ("harmonic", "two+harmonic"):
            x += 0.125 * np.cos(2 * np.pi * 2 * frequency * t + rng.uniform(-3, 3))
        if kind in ("two", "two+harmonic"):
            x += 0.3 * np.cos(2 * np.pi * (frequency + rng.choice([-1, 1]) * rng.uniform(6, 30) * FS / n) * t)
        windows.append(x)
    return windows


def all_fitted(analysis) -> bool:
    """Whether an analysis reports two modes and a harmonic (the windows whose noise hid neither)."""
    return len(analysis.tones) == 2 and any(tone.harmonics for tone in analysis.tones)


def cost_window_set(n: int, kind: str) -> list[np.ndarray]:
    """``cost_windows`` for ``kind``; for "two+harmonic, all fitted" only those of "two+harmonic" in which the
    estimator reported both modes and the harmonic: at the noisiest windows' SNR the harmonic or the second mode is
    below the CFAR threshold and the window takes a cheaper path, which the mixed set's mean hides."""
    if kind != "two+harmonic, all fitted":
        return cost_windows(n, kind)
    estimator = ToneEstimator(FS, window_size=n)
    return [x for x in cost_windows(n, "two+harmonic") if all_fitted(estimator.analyse(x))]


def cost(n: int, passes: int, kind: str = "tone") -> tuple[float, float, float, float, int]:
    """CPU seconds per window of the analysis and of numpy's rfft (medians over interleaved passes), the 10 % and
    90 % quantiles of the per-pass ratio, and the number of windows."""
    estimator = ToneEstimator(FS, window_size=n)
    xs = cost_window_set(n, kind)
    for x in xs:  # plans, work arrays and caches
        estimator.analyse(x)
        np.fft.rfft(x)
    analyse_times, fft_times = [], []
    for _ in range(passes):
        start = time.thread_time()
        for x in xs:
            np.fft.rfft(x)
        fft_times.append((time.thread_time() - start) / len(xs))
        start = time.thread_time()
        for x in xs:
            estimator.analyse(x)
        analyse_times.append((time.thread_time() - start) / len(xs))
    ratios = np.array(analyse_times) / np.array(fft_times)
    return (float(np.median(analyse_times)), float(np.median(fft_times)), float(np.quantile(ratios, 0.1)),
            float(np.quantile(ratios, 0.9)), len(xs))


def real_time(n: int, hop: int, harmonic: bool, seconds: float = 10.0, runs: int = 5,
              chunk: int = 1024) -> tuple[float, float, float]:
    """Stream seconds per CPU second of StreamBuffer + ToneEstimator + SquealDetector, as in the monitor pipeline, over
    a squeal that comes and goes (half of each second) over white noise: a tone near 3.2 kHz drifting by ±0.2 % (and
    a −18 dB second harmonic if ``harmonic``, which takes the joint-fit path). Median, lowest and highest of ``runs``
    runs: a run's total CPU time includes whatever the hypervisor steals from this virtual CPU."""
    rng = np.random.default_rng(7)
    total = int(seconds * FS) // chunk * chunk
    t = np.arange(total) / FS
    phase = 2 * np.pi * 3200.0 * (t - 0.002 / (2 * np.pi * 0.7) * np.cos(2 * np.pi * 0.7 * t))
    squeal = 2.0 * np.cos(phase) + (0.25 * np.cos(2 * phase + 0.5) if harmonic else 0.0)
    stream = 0.05 * rng.standard_normal(total) + (np.sin(np.pi * t) > 0) * squeal
    chunks = np.split(stream, total // chunk)
    factors = []
    for _ in range(runs):
        estimator = ToneEstimator(FS, window_size=n)
        buffer = StreamBuffer(n, hop)
        detector = SquealDetector(on_threshold=15.0, off_threshold=10.0)
        estimator.analyse(stream[:n])
        start = time.thread_time()
        for piece in chunks:
            for window in buffer.push(piece):
                detector.update(estimator.analyse(window.samples))
        factors.append(total / FS / (time.thread_time() - start))
    return float(np.median(factors)), min(factors), max(factors)


#: The estimator's costly steps, as (label, module file, function): their call counts per window are the cost in
#: operations, which load on a shared machine cannot change (unlike the timed ratio above).
OPERATIONS = (("FFTs", "~", "r2r_fftpack"), ("moment passes", "moments.py", "__init__"),
              ("Newton steps", "tone_fit.py", "_fit_terms"), ("residual spectra", "residual.py", "residual_spectrum"),
              ("joint solves", "tone_fit.py", "joint_amplitudes"))


def operation_counts(n: int, kind: str) -> tuple[dict[str, float], int]:
    """Calls per window of each of ``OPERATIONS`` over ``cost_window_set(n, kind)`` (exact counts by cProfile;
    ``joint_amplitudes`` returns at once for a lone tone, so only windows with several fits count there), and the
    number of windows."""
    estimator = ToneEstimator(FS, window_size=n)
    xs = cost_window_set(n, kind)
    profile = cProfile.Profile()
    profile.runcall(lambda: [estimator.analyse(x) for x in xs])
    calls = pstats.Stats(profile).stats  # (file, line, function) -> (primitive calls, calls, ...)
    counts = {}
    for label, file, function in OPERATIONS:
        counts[label] = sum(value[1] for (path, _, name), value in calls.items()
                            if path.endswith(file) and function in name) / len(xs)
    return counts, len(xs)


#: The stages of a window with two modes and a harmonic, each run once (no Newton iteration, no sweep): what this
#: design cannot do with less (``stage_floor``). The CFAR finds the weaker components only once the strongest is
#: subtracted, hence two residual spectra.
FLOOR_STAGES = ("mean removal and Hann spectrum (one rfft)",
                "residual spectrum of the first mode (finds the other two)", "three moment passes",
                "one Newton step per component, the other two held", "one joint amplitude solve",
                "one residual spectrum of the three fits, with its CFAR", "the report of two modes and a harmonic")
#: Runs of each stage per window and pass (its time is their mean: a stage takes a few microseconds).
FLOOR_REPEATS = 10


def _floor_fits(x: np.ndarray, grid: spectrum.SpectrumGrid, basis: moments.MomentBasis,
                buffers: moments.MomentBuffers) -> list | None:
    """The three components of ``x`` as ``ToneFit``s from the frequencies the estimator reports, swept to the joint
    optimum (where one Newton step ends each search), with their joint amplitudes; None unless all three are
    reported."""
    n = grid.n
    analysis = ToneEstimator(FS, window_size=n).analyse(x)
    if not all_fitted(analysis):
        return None
    radians = 2.0 * math.pi / FS
    modes = [tone_fit.ToneFit.at_seed(basis, buffers, tone.frequency * radians, grid.omega_lo, grid.omega_hi)
             for tone in analysis.tones]
    parent = next(mode for mode, tone in zip(modes, analysis.tones, strict=True) if tone.harmonics)
    harmonic_hz = next(tone.harmonics[0] for tone in analysis.tones if tone.harmonics)
    harmonic = tone_fit.ToneFit.at_seed(basis, buffers, harmonic_hz * radians, grid.edge_lo, grid.edge_hi, parent)
    fits = [*modes, harmonic]
    np.subtract(x, x.mean(), buffers.centred)
    for fit in fits:
        fit.moments = moments.Moments(basis, buffers, fit.omega)
    tone_fit.sweep(basis, buffers, fits, tone_fit.NewtonConstants.for_length(n), sweeps=8)  # to the fixed point
    tone_fit.joint_amplitudes(fits, n)
    return fits


def stage_floor(n: int, passes: int) -> tuple[list[float], float, int]:
    """CPU seconds per window of each of ``FLOOR_STAGES`` (medians over passes interleaved with numpy's rfft of the
    same windows, as ``cost``), the rfft's, and the number of windows: the "two tones, a harmonic, fitted" windows
    with the estimator's own stage functions, each stage once. Their sum is the least this design's window can
    cost, whatever the number of Newton steps, sweeps and residual spectra the estimator takes."""
    estimator = ToneEstimator(FS, window_size=n)
    grid = spectrum.SpectrumGrid(n, FS, estimator.band)
    basis = moments.MomentBasis(n)
    buffers = moments.MomentBuffers(basis)
    spectra = spectrum.SpectrumBuffers(grid, buffers.centred)
    peak_ratio = 10.0 ** (estimator.peak_threshold / 10.0)
    tables = residual.ResidualTables(grid, peak_ratio)
    residual_buffers = residual.ResidualBuffers(tables, spectra)
    newton = tone_fit.NewtonConstants.for_length(n)
    settings = report.ReportSettings(FS, DISPLACEMENT_ORDER["acceleration"],
                                     10.0 ** (estimator.detection_threshold / 10.0), 1.0 / peak_ratio)
    windows = [(x, fits) for x in cost_windows(n, "two+harmonic") if (fits := _floor_fits(x, grid, basis, buffers))]

    def front(x, fits):
        np.subtract(x, x.dot(grid.ones) / n, buffers.centred)
        buffers.centred.dot(buffers.centred)
        spectrum.hann_power_spectrum(grid, spectra)

    def residual_first(x, fits):
        residual.residual_spectrum(grid, tables, residual_buffers, spectra, fits[:1], measured=True)

    def moment_passes(x, fits):
        for fit in fits:
            fit.moments = moments.Moments(basis, buffers, fit.omega)

    def newton_steps(x, fits):
        for i, fit in enumerate(fits):
            tone_fit.refine_frequency(basis, buffers, fit, fits[:i] + fits[i + 1 :], newton)

    def joint(x, fits):
        tone_fit.joint_amplitudes(fits, n)

    def residual_step(x, fits):
        residual.residual_spectrum(grid, tables, residual_buffers, spectra, fits, measured=True)

    def report_step(x, fits):
        report.report(grid, spectra.squares, spectra.residual_power, residual_buffers.threshold, fits[:2], fits[2:],
                      1e-4, 1e-30, False, settings)

    stages = (front, residual_first, moment_passes, newton_steps, joint, residual_step, report_step)
    for x, fits in windows:  # plans, work arrays, and each fit's state for the steps that follow
        for stage in stages:
            stage(x, fits)
    times: list[list[float]] = [[] for _ in stages]
    fft_times = []
    for _ in range(passes):
        start = time.thread_time()
        for x, _fits in windows:
            np.fft.rfft(x)
        fft_times.append((time.thread_time() - start) / len(windows))
        totals = [0.0] * len(stages)
        for x, fits in windows:  # each stage on its own window's spectrum, repeated (none changes its inputs)
            for i, stage in enumerate(stages):
                start = time.thread_time()
                for _ in range(FLOOR_REPEATS):
                    stage(x, fits)
                totals[i] += (time.thread_time() - start) / FLOOR_REPEATS
        for elapsed, total in zip(times, totals, strict=True):
            elapsed.append(total / len(windows))
    return [float(np.median(t)) for t in times], float(np.median(fft_times)), len(windows)


def main_floor(passes: int) -> int:
    """The stage floor of two modes with a harmonic against issue 24's ≤ 6 rfft-equivalents."""
    print("Floor of a window with two modes and a harmonic: each stage once, with the estimator's own functions "
          f"(CPU time of this thread, median of {passes} passes interleaved with numpy.fft.rfft of the same windows)")
    for n in SIZES:
        stage_times, per_fft, count = stage_floor(n, passes)
        for label, seconds in zip(FLOOR_STAGES, stage_times, strict=True):
            print(f"  N={n} {label:57s} {seconds * 1e6:6.1f} us  {seconds / per_fft:5.2f} rfft-equivalents")
        total = sum(stage_times)
        print(f"  N={n} {'sum (' + str(count) + ' windows; rfft ' + format(per_fft * 1e6, '.1f') + ' us)':57s} "
              f"{total * 1e6:6.1f} us  {total / per_fft:5.2f} rfft-equivalents (issue 24: <= 6)")
        for kind, label in (("tone", "whole analysis, one tone"), ("two+harmonic, all fitted",
                                                                    "whole analysis, two modes and a harmonic")):
            per_window, per_fft, _, _, _ = cost(n, passes, kind)
            print(f"  N={n} {label:57s} {per_window * 1e6:6.1f} us  {per_window / per_fft:5.2f} rfft-equivalents")
    return 0


def load_estimator(checkout: str) -> type:
    """``ToneEstimator`` of another checkout (the directory that holds its ``frictiondamper_ros``), imported beside
    this one: its ``frictiondamper_ros`` modules are imported afresh from ``checkout``, then this checkout's are put
    back (the loaded classes keep their own modules)."""
    package = Path(checkout).resolve()
    if not (package / "frictiondamper_ros" / "__init__.py").is_file():
        raise SystemExit(f"--baseline: no frictiondamper_ros package in {package}")

    def ours(name: str) -> bool:
        return name == "frictiondamper_ros" or name.startswith("frictiondamper_ros.")

    saved = {name: module for name, module in sys.modules.items() if ours(name)}
    for name in saved:
        del sys.modules[name]
    sys.path.insert(0, str(package))
    try:
        return importlib.import_module("frictiondamper_ros.signals").ToneEstimator
    finally:
        sys.path.remove(str(package))
        for name in [name for name in sys.modules if ours(name)]:
            del sys.modules[name]
        sys.modules.update(saved)


def compare_cost(baseline: type, n: int, passes: int, kind: str = "tone") -> tuple[float, float]:
    """Best-of-``passes`` CPU seconds per window of ``baseline``'s estimator and of this one, timed alternately in
    the same passes (so both see the same load), over the same windows."""
    xs = cost_window_set(n, kind)
    estimators = (baseline(FS, window_size=n), ToneEstimator(FS, window_size=n))
    for estimator in estimators:  # plans, work arrays and caches
        for x in xs:
            estimator.analyse(x)
    best = [math.inf, math.inf]
    for _ in range(passes):
        for i, estimator in enumerate(estimators):
            start = time.thread_time()
            for x in xs:
                estimator.analyse(x)
            best[i] = min(best[i], (time.thread_time() - start) / len(xs))
    return best[0], best[1]


def main_baseline(checkout: str, passes: int) -> int:
    """The A/B cost table against another checkout's estimator."""
    baseline = load_estimator(checkout)
    print(f"Cost per window, A/B in one process: base {baseline.analyse.__code__.co_filename}, new "
          f"{ToneEstimator.analyse.__code__.co_filename}; CPU time of this thread, best of {passes} alternating "
          "passes over 60 windows")
    for kind, label, _ in COST_CASES:
        for n in SIZES:
            base, new = compare_cost(baseline, n, passes, kind)
            print(f"  {label:29s} N={n}: base {base * 1e6:6.1f} us, new {new * 1e6:6.1f} us, new/base {new / base:.3f}")
    return 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--trials", type=int, default=3000, help="Monte Carlo trials per cell (default 3000)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--passes", type=int, help="timing passes per cost figure (default 41; 15 with --baseline)")
    parser.add_argument("--baseline", metavar="CHECKOUT",
                        help="only compare the cost with the estimator of another checkout (e.g. /work/base), in "
                             "this process: best of --passes alternating passes, microseconds per window and ratio")
    parser.add_argument("--floor", action="store_true",
                        help="only the stage floor of two modes with a harmonic (each stage once) in rfft-equivalents")
    args = parser.parse_args()
    if args.baseline:
        return main_baseline(args.baseline, args.passes or 15)
    if args.floor:
        return main_floor(args.passes or 41)
    args.passes = args.passes or 41
    rng = np.random.default_rng(args.seed)
    failures = []

    error = 1 / math.sqrt(2 * args.trials)
    print(f"Single tone in white noise, {args.trials} trials per cell (ratios to √CRLB; ±{error:.1%} Monte Carlo "
          "error)")
    header = f"{'N':>5} {'η dB':>5} {'ηN dB':>6} | {'f RMSE':>6} {'f bias':>7} | {'A RMSE':>6} {'A bias':>7} | " \
             f"{'outl.':>6} | {'Hann3':>6}"
    print(header)
    print("-" * len(header))
    for n in SIZES:
        for eta_db in SNRS_DB:
            r = monte_carlo(n, eta_db, args.trials, rng)
            in_target = r["eta_n_db"] >= 20.0
            ok = r["f_rmse"] <= 1.05 and r["a_rmse"] <= 1.05 and r["outliers"] <= 0.01
            if in_target and not ok:
                failures.append(f"N={n} η={eta_db} dB")
            print(f"{n:>5} {eta_db:>5} {r['eta_n_db']:>6.1f} | {r['f_rmse']:>6.3f} {r['f_bias']:>+7.3f} | "
                  f"{r['a_rmse']:>6.3f} {r['a_bias']:>+7.3f} | {r['outliers']:>6.2%} | {r['hann']:>6.2f}"
                  + ("" if ok or not in_target else "  <- above target"))
    print()
    print("Second tone 20 dB weaker, 5-20 bins away (primary's ratios to its √CRLB; target <= 1.1)")
    print(header)
    print("-" * len(header))
    for n in SIZES:
        for eta_db in (0, 10, 20, 30, 40):
            r = monte_carlo(n, eta_db, args.trials // 2, rng, second=True)
            ok = r["f_rmse"] <= 1.1 and r["a_rmse"] <= 1.1 and r["outliers"] <= 0.01
            if not ok:
                failures.append(f"second tone N={n} η={eta_db} dB")
            print(f"{n:>5} {eta_db:>5} {r['eta_n_db']:>6.1f} | {r['f_rmse']:>6.3f} {r['f_bias']:>+7.3f} | "
                  f"{r['a_rmse']:>6.3f} {r['a_bias']:>+7.3f} | {r['outliers']:>6.2%} | {r['hann']:>6.2f}"
                  + ("" if ok else "  <- above target"))
    print()
    print("Two modes (the second 10.5 dB weaker, 6-30 bins away) and the first's -18 dB harmonic; each component's "
          "RMSE over the exact (Fisher) √CRLB; target <= 1.05")
    header2 = f"{'N':>5} {'η dB':>5} | {'f1':>6} {'f2':>6} {'f 2·f1':>6} | {'A1':>6} {'A2':>6} | {'outl.':>6}"
    print(header2)
    print("-" * len(header2))
    for n in SIZES:
        for eta_db in (10, 20, 30, 40):
            r = monte_carlo_components(n, eta_db, args.trials // 2, rng)
            ok = bool(np.all(r["ratios"] <= 1.05)) and r["outliers"] <= 0.01
            if not ok:
                failures.append(f"two modes and a harmonic N={n} η={eta_db} dB")
            print(f"{n:>5} {eta_db:>5} | " + " ".join(f"{v:>6.3f}" for v in r["ratios"][:3]) + " | "
                  + " ".join(f"{v:>6.3f}" for v in r["ratios"][3:]) + f" | {r['outliers']:>6.2%}"
                  + ("" if ok else "  <- above target"))
    print()
    print(f"Cost per window: CPU time of this thread, median of {args.passes} interleaved passes over 60 windows, "
          "as a multiple of numpy.fft.rfft of the same windows in the same passes (10-90 % of the per-pass ratio)")
    for kind, label, target in COST_CASES:
        for n in SIZES:
            per_window, per_fft, low, high, count = cost(n, args.passes, kind)
            ratio = per_window / per_fft
            print(f"  {label:29s} N={n}: {per_window * 1e6:6.1f} us/window, rfft {per_fft * 1e6:5.1f} us: "
                  f"{ratio:5.2f} rfft-equivalents ({low:.2f}-{high:.2f})" + (f", {count} windows" if count != 60
                                                                             else ""))
            if target is not None and ratio > target:
                failures.append(f"cost {label} N={n}: {ratio:.2f} rfft-equivalents (target {target:g})")
    print("Operations per window (exact call counts, the same on any machine and load)")
    for kind, label, _ in COST_CASES:
        for n in SIZES:
            counts, count = operation_counts(n, kind)
            print(f"  {label:29s} N={n}: " + ", ".join(f"{value:4.2f} {name}" for name, value in counts.items()))
    print("Real time at 51.2 kHz (StreamBuffer + ToneEstimator + SquealDetector, 1024-sample chunks, CPU time; "
          "squeal half the time; median of 5 runs of 10 s, lowest-highest)")
    for n, hop in ((4096, 2048), (2048, 1024)):
        for harmonic in (False, True):
            factor, low, high = real_time(n, hop, harmonic)
            target = " (pipeline default; target >= 200x)" if (n, hop) == (4096, 2048) else ""
            label = "squeal with a -18 dB harmonic" if harmonic else "squeal tone"
            print(f"  window {n}, hop {hop}, {label:29s}: {factor:5.0f}x real time ({low:.0f}-{high:.0f}){target}")
            if (n, hop) == (4096, 2048) and factor < 200.0:
                failures.append(f"real time window {n} hop {hop} ({label}): {factor:.0f}x")
    print()
    print("targets met" if not failures else "above target: " + "; ".join(failures))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
