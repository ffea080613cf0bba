# Single-mode curve squeal: rolling noise, an exponential onset, a steady part with slow frequency drift and
# amplitude modulation, an exponential decay and rolling noise again.
# Regenerate: frictiondamper simulate bags/curve_squeal/scenario.yaml -o bags/curve_squeal --overwrite
name: curve_squeal
description: >
  Tight curve, one axial wheel mode (0,5) squealing at about 3.2 kHz: axial acceleration amplitude 600 m/s²
  (displacement 1.5 µm) over broadband rolling noise of 3 m/s² RMS.
start_time: 2026-03-02T08:15:00Z
seed: 1
sample_rate: 51200.0
chunk_samples: 1024
squeal_threshold: 5.0   # m/s²: a tone this strong stands ~15 dB over the rolling noise in its critical band (the detector's default on-threshold)
rolling_noise: {rms: 3.0, corner_frequency: 1500.0, order: 2}
sensor_noise_rms: 0.3
modes:
  - {name: axial_0_5, harmonics: [0.12, 0.04]}
segments:
  - duration: 1.5
  - duration: 0.4
    modes:
      axial_0_5: {frequency: 3215.0, amplitude: [5.0, 600.0], growth: exponential}
  - duration: 2.5
    modes:
      axial_0_5: {frequency: [3215.0, 3240.0], amplitude: 600.0, modulation_depth: 0.15, modulation_frequency: 1.3}
  - duration: 0.4
    modes:
      axial_0_5: {frequency: 3240.0, amplitude: [600.0, 2.0], growth: exponential}
  - duration: 1.2
