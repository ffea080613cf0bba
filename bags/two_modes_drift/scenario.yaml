# Two squealing modes with frequency drift, harmonics and a 0.2 s sensor dropout; the second mode takes over.
# Regenerate: frictiondamper simulate bags/two_modes_drift/scenario.yaml -o bags/two_modes_drift --overwrite
name: two_modes_drift
description: >
  Axial mode (0,4) at about 2.1 kHz starts first and drifts down; mode (0,7) at about 4.9 kHz starts later,
  drifts up and becomes the stronger one. Harmonics up to the 4th; the sensor link drops 0.2 s of chunks.
start_time: 2026-03-02T09:40:00Z
seed: 2
sample_rate: 51200.0
chunk_samples: 1024
squeal_threshold: 5.0   # m/s²: a tone this strong stands ~15 dB over the rolling noise in its critical band (the detector's default on-threshold)
rolling_noise: {rms: 4.0, corner_frequency: 1800.0, order: 2}
sensor_noise_rms: 0.3
modes:
  - {name: axial_0_4, harmonics: [0.2, 0.06, 0.02]}
  - {name: axial_0_7, harmonics: [0.1]}
segments:
  - duration: 1.0
  - duration: 0.3
    modes:
      axial_0_4: {frequency: 2140.0, amplitude: [10.0, 500.0], growth: exponential}
  - duration: 0.9
    modes:
      axial_0_4: {frequency: [2140.0, 2130.0], amplitude: 500.0, modulation_depth: 0.1, modulation_frequency: 0.8}
  - duration: 0.3
    modes:
      axial_0_4: {frequency: [2130.0, 2126.0], amplitude: 500.0}
      axial_0_7: {frequency: 4870.0, amplitude: [5.0, 300.0], growth: exponential}
  - duration: 0.5
    modes:
      axial_0_4: {frequency: [2126.0, 2120.0], amplitude: 500.0}
      axial_0_7: {frequency: [4870.0, 4876.0], amplitude: [300.0, 450.0]}
  - duration: 0.2
    dropout: true
    modes:
      axial_0_4: {frequency: [2120.0, 2118.0], amplitude: [500.0, 480.0]}
      axial_0_7: {frequency: [4876.0, 4878.0], amplitude: [450.0, 480.0]}
  - duration: 1.4
    modes:
      axial_0_4: {frequency: [2118.0, 2105.0], amplitude: [480.0, 350.0]}
      axial_0_7: {frequency: [4878.0, 4905.0], amplitude: [480.0, 700.0], modulation_depth: 0.1,
                  modulation_frequency: 2.1}
  - duration: 0.4
    modes:
      axial_0_4: {frequency: 2105.0, amplitude: [350.0, 2.0], growth: exponential}
      axial_0_7: {frequency: 4905.0, amplitude: [700.0, 2.0], growth: exponential}
  - duration: 1.0
