# Closed loop over loopback DDS: wheel_rig squeals at a fixed normal force, squeal_monitor measures it, then its
# normal-force control is enabled and the squeal dies. Recorded by:
#   frictiondamper demo --closed-loop -o bags/closed_loop --overwrite
# The rig's mode is 1.6 kHz at 25.6 kHz (not the 3.2 kHz reference wheel at 51.2 kHz): the event-driven simulator
# costs per stick/slip switch, two per wheel cycle, and at 1.6 kHz it keeps ~3x real time on a loaded 2-core
# machine next to the monitor (the reference wheel: 1.4-2.4x, too close to 1 for a robust test).
name: closed_loop
description: >
  Wheel mode 1.6 kHz (M = 20 kg, zeta_w = 0.1 %, zeta_n = 0.4 %, v_s = 50 mm/s) with the 2 kg, 800 Hz ring
  (zeta = 0, mu_s = 0.5, mu_d = 0.35) at 20 N: a saturated squeal of 4.56 um (sliding, 0.204 W). Control enabled
  after 1.5 s of squeal windows: N tracks N_opt(X) at <= 100 N/s, the squeal dies when N passes the fold
  (~55 N), and the command relaxes to 2 N.
establish: 1.5          # [s] of squeal windows before control.enabled is set
after: 4.5              # [s] recorded after enabling
rig:                    # wheel_rig parameters (the rest: config/wheel_rig.yaml defaults)
  sample_rate: 25600.0
  chunk_samples: 1024
  seed: 3
  initial_amplitude: 4.0e-6
  wheel: {natural_frequency: 1600.0}
  actuator: {initial_force: 20.0, time_constant: 0.05, max_rate: 5000.0, min_force: 1.0, max_force: 5000.0}
  noise: {sensor_rms: 3.0}
monitor:                # squeal_monitor parameters (the rest: config/squeal_monitor.yaml)
  sample_rate: 25600.0
  window_size: 2048
  hop: 1024
  gap_tolerance: 0.1
  timing_jitter: 0.02   # [s] the rig publishes from a timer of half a chunk (20 ms): chunk times trail by up to that
  damper: {mass: 2.0, natural_frequency: 800.0, damping_ratio: 0.0, static_friction_coefficient: 0.5,
           dynamic_friction_coefficient: 0.35, normal_force: 20.0}
  control: {enabled: false, min_force: 2.0, max_force: 3000.0, max_rate: 100.0, gain: 1.0, hold_time: 0.2}
