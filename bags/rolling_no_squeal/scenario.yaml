# Rolling without squeal: broadband rolling noise rising with speed, no tonal component.
# Regenerate: frictiondamper simulate bags/rolling_no_squeal/scenario.yaml -o bags/rolling_no_squeal --overwrite
name: rolling_no_squeal
description: >
  Straight track, train accelerating: rolling noise from 2 to 6 m/s² RMS, no squeal anywhere (the detector must
  stay silent).
start_time: 2026-03-02T10:05:00Z
seed: 3
sample_rate: 51200.0
chunk_samples: 1024
squeal_threshold: 5.0   # m/s²: a tone this strong stands ~15 dB over the rolling noise in its critical band (the detector's default on-threshold)
rolling_noise: {rms: 2.0, corner_frequency: 2000.0, order: 2}
sensor_noise_rms: 0.3
segments:
  - duration: 1.0
  - duration: 2.0
    rolling_noise_rms: [2.0, 6.0]
  - duration: 1.0
    rolling_noise_rms: 6.0
