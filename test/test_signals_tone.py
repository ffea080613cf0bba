"""Squeal tone estimator: accuracy at the Cramér–Rao bound, modes, harmonics, and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from frictiondamper_ros.signals import ToneAnalysis, ToneEstimator, critical_bandwidth, estimate_tones
from frictiondamper_ros.signals.tone.tone_fit import dirichlet

FS = 51200.0


def tones(n, components, noise=0.0, seed=0, offset=0.0):
    """Sum of a·cos(2π f t + φ) for (f, a, φ) in components, plus white noise of σ = noise and a DC offset."""
    t = np.arange(n) / FS
    x = np.full(n, offset)
    for frequency, amplitude, phase in components:
        x += amplitude * np.cos(2 * np.pi * frequency * t + phase)
    if noise:
        x += noise * np.random.default_rng(seed).standard_normal(n)
    return x


def crlb(n, eta):
    """√CRLB of frequency [Hz] and of amplitude per unit amplitude, real tone in white noise (Kay 1993, §3.7)."""
    return math.sqrt(12.0 / (eta * n * (n * n - 1.0))) * FS / (2 * math.pi), math.sqrt(1.0 / (eta * n))


def test_dirichlet_kernel_and_derivatives_match_the_sums():
    n = 512
    m = np.arange(n) - (n - 1) / 2
    for theta in (0.05, 1.3, 3.0, -0.7, 6.2):
        closed = dirichlet(theta, n)
        direct = (np.cos(theta * m).sum(), -(m * np.sin(theta * m)).sum(), -(m * m * np.cos(theta * m)).sum())
        scale = (n, n * n, n**3)
        assert np.allclose(np.array(closed) / scale, np.array(direct) / scale, rtol=0, atol=1e-12)


@pytest.mark.parametrize(("frequency", "quantity", "order"),
                         [(3159.4, "acceleration", 2), (790.5, "velocity", 1), (9881.2, "displacement", 0)])
def test_clean_off_bin_tone_is_exact(frequency, quantity, order):
    n = 2048
    x = tones(n, [(frequency, 2.5, 0.7)], offset=0.3)
    analysis = ToneEstimator(FS, quantity=quantity, window_size=n).analyse(x)
    assert analysis.valid and analysis.reason is None and not analysis.unresolved
    (tone,) = analysis.tones
    # Noiseless: the least-squares fit of the exact real-tone model recovers the tone to rounding.
    assert tone.frequency == pytest.approx(frequency, abs=1e-8)
    assert tone.amplitude == pytest.approx(2.5, rel=1e-12)
    assert tone.phase == pytest.approx(0.7, abs=1e-9)
    assert tone.displacement_amplitude == pytest.approx(2.5 / (2 * math.pi * frequency) ** order, rel=1e-12)
    assert tone.harmonics == ()
    # A naive FFT peak-pick is off by the bin quantisation and the scalloping loss (fails this test).
    spectrum = np.abs(np.fft.rfft(x))
    peak = int(np.argmax(spectrum[1:])) + 1
    assert abs(peak * FS / n - frequency) > 5.0  # 0.25 … 0.38 bin of 25 Hz
    assert abs(2 * spectrum[peak] / n - 2.5) > 0.05 * 2.5


def test_frequency_and_amplitude_at_the_cramer_rao_bound():
    n, eta = 2048, 10.0  # per-sample SNR 10 dB: η·N = 43 dB
    rng = np.random.default_rng(7)
    estimator = ToneEstimator(FS, window_size=n)
    sigma = math.sqrt(1.0 / (2 * eta))
    errors, amplitude_errors, naive, reported = [], [], [], []
    for _ in range(200):
        frequency = (rng.integers(20, 380) + rng.random()) * FS / n
        x = tones(n, [(frequency, 1.0, rng.uniform(-np.pi, np.pi))]) + sigma * rng.standard_normal(n)
        (tone,) = estimator.analyse(x).tones
        errors.append(tone.frequency - frequency)
        amplitude_errors.append(tone.amplitude - 1.0)
        reported.append(tone.frequency_std)
        spectrum = np.abs(np.fft.rfft(x * np.hanning(n)))
        k = int(np.argmax(spectrum[20:400])) + 20
        lo, mid, hi = spectrum[k - 1 : k + 2]
        naive.append((k + 2 * (hi - lo) / (lo + 2 * mid + hi)) * FS / n - frequency)  # Hann + 3-bin interpolation
    bound_f, bound_a = crlb(n, eta)
    # 200 trials estimate an RMSE to ±5 % (1/√(2·200)): an efficient estimator passes 1.3× by > 5σ, while
    # Hann + 3-bin interpolation (≈ 1.8× the bound, asserted below) fails it.
    assert np.sqrt(np.mean(np.square(errors))) <= 1.3 * bound_f
    assert np.sqrt(np.mean(np.square(amplitude_errors))) <= 1.3 * bound_a
    assert np.sqrt(np.mean(np.square(naive))) > 1.5 * bound_f
    assert abs(np.mean(errors)) < 0.3 * bound_f  # no bias (the mean of 200 has σ = bound/14)
    # The reported 1-σ is the bound at the measured SNR: within 10 % of the true bound on average.
    assert np.mean(reported) == pytest.approx(bound_f, rel=0.1)


def test_snr_noise_and_uncertainties_are_reported():
    n, sigma = 4096, 0.05
    x = tones(n, [(2000.3, 1.0, 0.0)], noise=sigma, seed=3)
    analysis = ToneEstimator(FS, quantity="acceleration", window_size=n).analyse(x)
    (tone,) = analysis.tones
    eta = 1.0 / (2 * sigma**2)
    # σ from about 40 Hann bins around the tone: ±25 % covers its sampling spread by more than 3σ.
    assert tone.noise_std == pytest.approx(sigma, rel=0.25)
    assert analysis.noise_std == pytest.approx(sigma, rel=0.05)  # broadband residual: N samples, ±2 %
    assert tone.snr == pytest.approx(eta, rel=0.6) and tone.snr_db == pytest.approx(10 * math.log10(tone.snr))
    bound_f, bound_a = crlb(n, tone.snr)
    assert tone.frequency_std == pytest.approx(bound_f, rel=1e-12)
    assert tone.amplitude_std == pytest.approx(bound_a * tone.amplitude, rel=1e-12)
    omega = 2 * math.pi * tone.frequency
    expected = tone.displacement_amplitude * math.hypot(tone.amplitude_std / tone.amplitude,
                                                        2 * tone.frequency_std / tone.frequency)
    assert tone.displacement_amplitude == pytest.approx(tone.amplitude / omega**2)
    assert tone.displacement_amplitude_std == pytest.approx(expected)
    bandwidth = max(critical_bandwidth(tone.frequency), 8 * FS / n)
    assert analysis.tonality == pytest.approx(tone.tonality)
    assert tone.tonality == pytest.approx(10 * math.log10(tone.snr * FS / (2 * bandwidth)), abs=0.05)


def test_float32_input_gives_the_same_tone():
    n = 2048
    x = tones(n, [(4321.0, 3.0, 1.0)], noise=0.01, seed=1)
    estimator = ToneEstimator(FS, window_size=n)
    a64 = estimator.analyse(x).tones[0]
    a32 = estimator.analyse(x.astype(np.float32)).tones[0]
    # float32 rounding (6e-8 relative) is far below the noise (σ/A = 3e-3).
    assert a32.frequency == pytest.approx(a64.frequency, abs=0.1 * a64.frequency_std)
    assert a32.amplitude == pytest.approx(a64.amplitude, abs=0.1 * a64.amplitude_std)


@pytest.mark.parametrize("seed", range(5))
def test_no_tone_in_broadband_noise(seed):
    n = 4096
    rng = np.random.default_rng(seed)
    white = rng.standard_normal(n)
    coloured = np.cumsum(rng.standard_normal(n))  # red noise: strong low-frequency content
    estimator = ToneEstimator(FS, window_size=n)
    for x in (white, coloured - coloured.mean()):
        analysis = estimator.analyse(x)
        assert analysis.valid and analysis.tones == ()
        # Noise-only tonality is about 0 dB or less; the detection thresholds sit at 10 dB and above.
        assert analysis.tonality < 5.0


def test_silence_and_single_impulses_are_not_tones():
    n = 2048
    estimator = ToneEstimator(FS, window_size=n)
    silence = estimator.analyse(np.zeros(n))
    assert not silence.valid and silence.tones == () and "zero" in silence.reason
    for position in (0, 1, 700, n - 1):
        impulse = np.zeros(n)
        impulse[position] = 5.0
        analysis = estimator.analyse(impulse)
        assert analysis.tones == () and not analysis.unresolved
        assert not analysis.tonality >= 5.0  # low or NaN, never a squeal


def test_harmonics_are_recognised_not_reported_as_modes():
    n = 4096
    f = 1234.5
    x = tones(n, [(f, 1.0, 0.2), (2 * f, 0.2, 1.0), (3 * f, 0.1, -2.0)], noise=1e-3, seed=2)
    analysis = ToneEstimator(FS, window_size=n, max_tones=2).analyse(x)
    (tone,) = analysis.tones
    assert tone.frequency == pytest.approx(f, abs=5 * tone.frequency_std)
    assert len(tone.harmonics) == 2
    # Harmonic frequencies come from the 3-bin interpolation: well within a tenth of a bin (1.25 Hz).
    assert tone.harmonics == pytest.approx([2 * f, 3 * f], abs=0.1)


def test_two_close_modes_are_reported_unresolved():
    n = 4096
    bin_width = FS / n
    f = 3000.0
    for separation, ratio in ((0.5, 1.0), (0.8, 0.6), (1.2, 0.5)):
        x = tones(n, [(f, 1.0, 0.0), (f + separation * bin_width, ratio, 1.0)], noise=1e-3, seed=4)
        analysis = ToneEstimator(FS, window_size=n).analyse(x)
        assert analysis.unresolved, separation
        assert "unresolved" in analysis.reason
        assert len(analysis.tones) == 1  # one blended tone, never a wrong pair


def test_two_separated_modes_are_both_reported():
    n = 4096
    bin_width = FS / n
    components = [(2500.0, 1.0, 0.3), (2500.0 + 6.4 * bin_width, 0.3, -1.0)]
    x = tones(n, components, noise=1e-3, seed=5)
    analysis = ToneEstimator(FS, window_size=n, max_tones=2).analyse(x)
    assert not analysis.unresolved
    first, second = analysis.tones
    for tone, (frequency, amplitude, _) in zip((first, second), components, strict=True):
        assert tone.frequency == pytest.approx(frequency, abs=5 * tone.frequency_std)
        assert tone.amplitude == pytest.approx(amplitude, abs=5 * tone.amplitude_std)
    assert len(ToneEstimator(FS, window_size=n, max_tones=1).analyse(x).tones) == 1


def test_second_tone_twenty_db_weaker_does_not_bias_the_primary():
    n = 2048
    bin_width = FS / n
    rng = np.random.default_rng(11)
    estimator = ToneEstimator(FS, window_size=n)
    eta = 1000.0  # 30 dB: the second tone (10 dB per sample) is detected and fitted jointly
    sigma = math.sqrt(1.0 / (2 * eta))
    errors = []
    for _ in range(100):
        f1 = (rng.integers(40, 300) + rng.random()) * bin_width
        f2 = f1 + rng.choice([-1, 1]) * (5 + 10 * rng.random()) * bin_width
        x = tones(n, [(f1, 1.0, rng.uniform(-3, 3)), (f2, 0.1, rng.uniform(-3, 3))]) + sigma * rng.standard_normal(n)
        errors.append(estimator.analyse(x).tones[0].frequency - f1)
    # 100 trials: RMSE known to ±7 %; the joint fit stays at the bound (1.3× leaves > 4σ).
    assert np.sqrt(np.mean(np.square(errors))) <= 1.3 * crlb(n, eta)[0]


def test_estimate_tones_matches_the_estimator():
    n = 1024
    x = tones(n, [(5000.5, 1.0, 0.0)], noise=0.01, seed=6)
    assert estimate_tones(x, FS) == ToneEstimator(FS).analyse(x)


# -- bad input ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("samples", "reason"),
    [
        (np.r_[np.nan, np.ones(2047)], "non-finite"),
        (np.r_[np.random.default_rng(0).standard_normal(2047), np.inf], "non-finite"),
        (np.r_[-np.inf, np.random.default_rng(0).standard_normal(2047)], "non-finite"),
        (np.zeros(2048), "all-zero"),
        (np.full(2048, 9.81), "constant"),
        (np.clip(3 * np.sin(np.arange(2048) * 0.2), -2.0, 2.0), "saturated"),
        (np.clip(3 * np.sin(np.arange(2048) * 0.2), -5.0, 2.0), "saturated"),  # one rail only
        (np.ones(100), "too short"),
    ],
)
def test_bad_windows_are_invalid_with_a_reason(samples, reason):
    estimator = ToneEstimator(FS, window_size=2048)
    analysis = estimator.analyse(samples)
    assert isinstance(analysis, ToneAnalysis)
    assert not analysis.valid and analysis.tones == () and reason in analysis.reason
    assert math.isnan(analysis.tonality) and math.isnan(analysis.noise_std)


def test_clip_level_marks_runs_at_the_rail():
    x = np.clip(tones(2048, [(1000.0, 3.0, 0.0)], noise=0.01), -2.5, 2.5).astype(np.float32)
    analysis = ToneEstimator(FS, clip_level=2.5).analyse(x)
    assert not analysis.valid and "clip_level" in analysis.reason
    assert ToneEstimator(FS, clip_level=10.0).analyse(tones(2048, [(1000.0, 3.0, 0.0)], noise=0.01)).valid


def test_window_shorter_than_the_minimum_or_the_band():
    assert "too short" in ToneEstimator(FS).analyse(np.random.default_rng(0).standard_normal(32)).reason
    narrow = ToneEstimator(FS, band=(1000.0, 1100.0))  # 100 Hz band: 4 bins need N ≥ 2048
    assert "too short for the band" in narrow.analyse(np.random.default_rng(0).standard_normal(256)).reason


@pytest.mark.parametrize(
    ("samples", "match"),
    [
        (np.ones(2048, dtype=np.int16), "float32 or float64"),
        (np.ones(2048, dtype=np.complex128), "float32 or float64"),
        (np.ones((2, 1024)), "one-dimensional"),
        (np.ones(4096), "window_size = 2048"),
    ],
)
def test_wrong_arrays_raise(samples, match):
    with pytest.raises(ValueError, match=match):
        ToneEstimator(FS, window_size=2048).analyse(samples)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"sample_rate": 0.0}, "sample_rate must be a finite number > 0"),
        ({"sample_rate": float("nan")}, "sample_rate"),
        ({"quantity": "jerk"}, "quantity must be one of acceleration, velocity, displacement"),
        ({"band": (5000.0, 400.0)}, "band must satisfy"),
        ({"band": (30000.0, 40000.0)}, "below Nyquist"),
        ({"band": "wide"}, "band must be a pair"),
        ({"max_tones": 0}, r"max_tones must be an integer in \[1"),
        ({"window_size": 32}, r"window_size must be an integer in \[64"),
        ({"window_size": 256, "band": (1000.0, 1100.0)}, "fewer than 4 usable bins"),
        ({"clip_level": -1.0}, "clip_level"),
        ({"clip_run": 1}, "clip_run"),
        ({"detection_threshold": float("inf")}, "detection_threshold"),
    ],
)
def test_bad_parameters_raise(kwargs, match):
    arguments = {"sample_rate": FS, **kwargs}
    with pytest.raises(ValueError, match=match):
        ToneEstimator(arguments.pop("sample_rate"), **arguments)


def test_threads_sharing_an_estimator_get_the_results_of_one_thread():
    # The work arrays are per thread: concurrent windows must not see each other's intermediate results.
    import threading

    n = 2048
    estimator = ToneEstimator(FS, window_size=n)
    windows = [tones(n, [(800.0 + 97.3 * k, 1.0, 0.1 * k), (2.1 * (800.0 + 97.3 * k), 0.2, 0.0)], noise=0.01, seed=k)
               for k in range(8)]
    expected = [estimator.analyse(x) for x in windows]
    results: dict[int, list[ToneAnalysis]] = {}

    def worker(index):
        results[index] = [estimator.analyse(x) for _ in range(20) for x in windows]

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(3)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    for got in results.values():
        assert got == expected * 20


def test_small_linear_solve_matches_numpy():
    # The joint amplitudes use a Python elimination for their few unknowns; it must agree with LAPACK.
    from frictiondamper_ros.signals.tone.tone_fit import solve_small

    rng = np.random.default_rng(3)
    for k in range(1, 7):
        for _ in range(20):
            matrix = rng.standard_normal((k, k)) + k * np.eye(k)
            rhs = rng.standard_normal(k)
            x = solve_small(matrix.tolist(), rhs.tolist())
            assert np.allclose(x, np.linalg.solve(matrix, rhs), rtol=1e-12, atol=1e-12)
    with pytest.raises(np.linalg.LinAlgError):
        solve_small([[1.0, 2.0], [2.0, 4.0]], [1.0, 1.0])


def test_results_are_ordinary_named_tuples():
    # Results are ordinary NamedTuples: exactly their fields, rebuilt equal and equally hashed, immutable.
    x = tones(2048, [(1234.5, 1.0, 0.2), (2469.0, 0.2, 1.0)], noise=1e-3, seed=2)
    analysis = ToneEstimator(FS, window_size=2048).analyse(x)
    (tone,) = analysis.tones
    assert tone.harmonics
    for result in (analysis, tone):
        cls = type(result)
        assert tuple(result._asdict()) == cls._fields
        assert cls(**result._asdict()) == result and hash(cls(**result._asdict())) == hash(result)
        assert result._replace(tonality=0.0).tonality == 0.0 and result.tonality != 0.0
        with pytest.raises(AttributeError):
            result.tonality = 0.0


@pytest.mark.parametrize("n", [100, 2048, 3000])  # 3000 and 100: blocks zero-padded at the end
def test_block_moments_match_the_direct_sums(n):
    # Z_p = Σ u^p x_m e^{jωm}, u = 2m/N, m centred: the block decomposition (two real products) against the sums.
    from frictiondamper_ros.signals.tone.moments import MomentBasis, MomentBuffers, Moments

    basis = MomentBasis(n)
    buffers = MomentBuffers(basis)
    x = np.random.default_rng(n).standard_normal(n)
    buffers.centred[:] = x - x.mean()
    m = np.arange(n) - (n - 1) / 2
    for omega in (0.05, 0.7, 2.9):
        z = np.array(Moments(basis, buffers, omega).z)
        direct = np.array([np.sum((2 * m / n) ** p * buffers.centred * np.exp(1j * omega * m)) for p in range(6)])
        # Rounding of sums of N terms of size ~1: well below 1e-9 of the largest moment.
        assert np.allclose(z, direct, rtol=0, atol=1e-9 * np.abs(direct).max())


@pytest.mark.parametrize("n", [100, 2048, 3001])  # even and odd: FFTPACK's half-complex order differs at the end
def test_hann_spectrum_in_place_is_numpys_rfft(n):
    # hann_power_spectrum transforms its windowed buffer in place (scipy.fftpack); its views must hold the spectrum.
    from frictiondamper_ros.signals.tone.spectrum import SpectrumBuffers, SpectrumGrid, hann_power_spectrum

    grid = SpectrumGrid(n, FS, (400.0, 10_000.0))
    buffers = SpectrumBuffers(grid, np.random.default_rng(n).standard_normal(n))
    hann_power_spectrum(grid, buffers)
    expected = np.fft.rfft(buffers.centred * grid.window)[grid.e_lo : grid.e_hi + 1]
    scale = np.abs(expected).max()
    assert np.allclose(buffers.spectrum / scale, expected / scale, rtol=0, atol=1e-13)
    assert np.allclose(buffers.residual_power, np.abs(expected) ** 2, rtol=1e-12, atol=1e-12 * scale**2)


def test_two_modes_and_a_harmonic_are_recovered():
    # Issue 24 item 5's case: two modes 9.3 bins apart and the first's -18 dB second harmonic, 47 dB per sample.
    n = 4096
    bin_width = FS / n
    f1, f2 = 2500.0, 2500.0 + 9.3 * bin_width
    components = [(f1, 1.0, 0.3), (f2, 0.3, -1.0), (2 * f1, 0.125, 2.0)]
    analysis = ToneEstimator(FS, window_size=n).analyse(tones(n, components, noise=3e-3, seed=7))
    assert analysis.reason is None and not analysis.unresolved
    first, second = analysis.tones
    # 5 σ of the reported CRLB: a fit biased by the other components' leakage (tens of σ when one is left out)
    # fails, noise alone exceeds it about once in 10⁶.
    for tone, (frequency, amplitude, _) in zip((first, second), components[:2], strict=True):
        assert tone.frequency == pytest.approx(frequency, abs=5 * tone.frequency_std)
        assert tone.amplitude == pytest.approx(amplitude, abs=5 * tone.amplitude_std)
    # The harmonic is fitted jointly (its σ at -18 dB is 8× the mode's, ~3e-4 Hz); a tenth of a bin (1.25 Hz)
    # is what the 3-bin seed alone guarantees, so this only checks it is the harmonic, not its leakage.
    assert first.harmonics == pytest.approx([2 * f1], abs=0.1) and second.harmonics == ()


def test_close_modes_with_a_harmonic_are_still_unresolved():
    # A harmonic must not hide a blend: two modes within 1.2 bins stay one tone, flagged unresolved.
    n = 4096
    bin_width = FS / n
    f = 3000.0
    for separation in (0.5, 1.2):
        components = [(f, 1.0, 0.0), (f + separation * bin_width, 0.5, 1.0), (2 * f, 0.125, 2.0)]
        analysis = ToneEstimator(FS, window_size=n).analyse(tones(n, components, noise=1e-3, seed=4))
        assert analysis.unresolved and "unresolved" in analysis.reason, separation
        assert len(analysis.tones) == 1


def _bench_estimator():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_estimator.py"
    spec = importlib.util.spec_from_file_location("bench_estimator", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_benchmark_fisher_bounds_are_kays_for_one_tone_and_couple_for_close_tones():
    # The benchmark's exact CRLB (Fisher matrix of tones + offset) against Kay's single-tone closed form, which a
    # lone tone between bins attains up to O(1/N) terms of the offset and the Dirichlet kernel (rtol 1e-2).
    bench = _bench_estimator()
    n, sigma = 4096, 0.05
    eta = 1.0 / (2.0 * sigma**2)
    frequency_bound, amplitude_bound = bench.fisher_bounds(n, np.array([0.3 + 0.4 * 2 * np.pi / n]), np.ones(1),
                                                           np.array([0.7]), sigma)
    assert frequency_bound[0] == pytest.approx(math.sqrt(12.0 / (eta * n * (n * n - 1.0))), rel=1e-2)
    assert amplitude_bound[0] == pytest.approx(math.sqrt(2.0 * sigma**2 / n), rel=1e-2)
    # A weaker tone one bin away couples (the bound of the strong one rises by ~30 %), 6 bins away hardly (< 1 %):
    # why the benchmark uses the Fisher matrix rather than the single-tone bound.
    alone, _ = bench.fisher_bounds(n, np.array([0.3]), np.ones(1), np.array([0.7]), sigma)
    ratios = [bench.fisher_bounds(n, np.array([0.3, 0.3 + bins * 2 * np.pi / n]), np.array([1.0, 0.5]),
                                  np.array([0.7, -0.4]), sigma)[0][0] / alone[0] for bins in (1.0, 6.0)]
    assert ratios[0] > 1.2 and 1.0 < ratios[1] < 1.01


def test_the_benchmark_floor_takes_each_stage_once(monkeypatch):
    # bench_estimator --floor claims one Newton step per component: its fits sit at the joint optimum,
    # so refine_frequency with the other two held stops after its first evaluation (counted here), and the
    # frequencies do not move by more than Newton's stopping step.
    from frictiondamper_ros.signals.tone import moments, spectrum, tone_fit

    bench = _bench_estimator()
    n = 4096
    grid = spectrum.SpectrumGrid(n, FS, ToneEstimator(FS, window_size=n).band)
    basis = moments.MomentBasis(n)
    buffers = moments.MomentBuffers(basis)
    x = next(x for x in bench.cost_windows(n, "two+harmonic") if bench.all_fitted(ToneEstimator(FS, window_size=n)
                                                                                   .analyse(x)))
    fits = bench._floor_fits(x, grid, basis, buffers)
    evaluations = []
    fit_terms = tone_fit._fit_terms
    monkeypatch.setattr(tone_fit, "_fit_terms", lambda *args: evaluations.append(1) or fit_terms(*args))
    newton = tone_fit.NewtonConstants.for_length(n)
    before = [fit.omega for fit in fits]
    for i, fit in enumerate(fits):
        tone_fit.refine_frequency(basis, buffers, fit, fits[:i] + fits[i + 1 :], newton)
    assert len(fits) == 3 and len(evaluations) == 3
    assert max(abs(fit.omega - omega) for fit, omega in zip(fits, before, strict=True)) < newton.tolerance
    stage_times, per_fft, count = bench.stage_floor(n, passes=1)
    assert len(stage_times) == len(bench.FLOOR_STAGES) and count > 0 and per_fft > 0.0
