"""Squeal tone estimation at the Cramér–Rao bound, from one window of wheel-vibration samples.

Method, per window of N samples (time index centred, m = n − (N − 1)/2, so the Fisher information of frequency and
phase decouples and the cosine and sine columns are orthogonal), one module per step:

1. ``spectrum`` — the seed: candidate search on the Hann-windowed spectrum (one ``rfft``) in the search band,
   clipped below Nyquist; coarse frequency from the 3-bin Hann interpolation of the magnitudes.
2. ``tone_fit`` (on ``moments``) — least-squares refinement: the real-signal fit of ``a·cos(ωm) + b·sin(ωm) + d``
   (the maximum-likelihood estimator in white Gaussian noise), the linear parameters eliminated in closed form,
   Newton's method on the frequency from six moments evaluated once and carried by their Taylor series, so a tone
   costs one pass over the samples. No image bias at any SNR.
3. ``residual`` and ``components`` — further components: the Hann spectrum of the fitted tones is subtracted in
   closed form; residual peaks above a cell-averaging CFAR noise mean are further modes, harmonics, or leakage
   that would bias a mode; all are fitted jointly (block coordinate descent, then the joint linear amplitudes).
4. ``tone_uncertainty`` — local noise σ from the residual spectrum around each tone, SNR, the Cramér–Rao bounds
   and the tonality (tone-to-noise ratio, ECMA-418-1).
5. ``report`` — ``Tone`` and ``ToneAnalysis`` results (``results``), modes only, largest first; unresolved blends
   flagged.

``estimator`` holds ``ToneEstimator``, which validates its parameters, caches the per-length tables and runs the
steps; ``screening`` rejects unusable windows (NaN/Inf, constant, saturated).

Cost (``benchmarks/bench_estimator.py``, CPU time over one ``numpy.fft.rfft`` of the same window): a window with one
tone and nothing else standing out costs about six rffts at N = 2048 and four and a half at 4096 (measured 6.1 and
4.3 on a quiet 2-core machine): one rfft, one pass of block moments, usually one Newton step (plus a chord step
below ~30 dB SNR) in Python floats, the tone's Hann spectrum over ±16 bins and the block CFAR, all in preallocated
per-thread arrays (numpy's per-call overhead, not arithmetic, is most of it at N = 2048). A harmonic or a second
mode adds the joint fit: a moment pass, a residual spectrum and about three (harmonic) to six (second mode) Newton
steps in block-coordinate sweeps, about twice the one-tone cost; two modes with a harmonic take three moment
passes, three residual spectra and about fifteen Newton steps, about four and a half times it, against a floor of
8.1 rffts at 4096 for those stages taken once each (``--floor``; ``docs/benchmarks.md`` has the measured figures
and operation counts).

References
----------
D. C. Rife and R. R. Boorstyn, "Single-tone parameter estimation from discrete-time observations", IEEE Trans.
Inf. Theory 20 (1974) 591–598. S. M. Kay, Fundamentals of Statistical Signal Processing, Vol. I: Estimation Theory,
Prentice Hall 1993, §3.7 and §7. ECMA-418-1, Psychoacoustic metrics for ITT equipment — Part 1: Prominent discrete
tones (2nd ed.), Ecma International 2022.
"""

from frictiondamper_ros.signals.tone.estimator import MIN_WINDOW, ToneEstimator, estimate_tones
from frictiondamper_ros.signals.tone.results import QUANTITIES, Quantity, Tone, ToneAnalysis, critical_bandwidth
from frictiondamper_ros.signals.tone.spectrum import MIN_BAND_BINS, MIN_NOISE_BINS

__all__ = [
    "MIN_BAND_BINS",
    "MIN_NOISE_BINS",
    "MIN_WINDOW",
    "QUANTITIES",
    "Quantity",
    "Tone",
    "ToneAnalysis",
    "ToneEstimator",
    "critical_bandwidth",
    "estimate_tones",
]
