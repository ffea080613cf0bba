# Parameters of the wheel_rig node (ROS 2 parameter-file format): the coupled wheel + ring damper simulated in
# real time (frictiondamper_ros/scenario/rig.py). Defaults: the reference wheel of the coupled-wheel result
# (physics/coupled: 3.2 kHz, M/m = 10, net negative damping 0.3 %, v_s = 50 mm/s) and the README's 2 kg 800 Hz ring.
#   ros2 run frictiondamper_ros wheel_rig --ros-args --params-file config/wheel_rig.yaml
# SI units. `ros2 param describe /wheel_rig <name>` prints each one's description and range; read-only ones are
# fixed at start-up, the others are validated as a whole on every change (like the monitor's).
/**:
  ros__parameters:
    sample_rate: 51200.0                    # Sample rate of the accelerometer [Hz].
    chunk_samples: 1024                     # Samples per vibration chunk [samples].
    seed: 0                                 # Seed of the sensor noise [-].
    initial_amplitude: 1.0e-6             # Wheel displacement amplitude at the start [m] (u = 0, du/dt = omega_w X): above the catch amplitude of the initial force, the squeal saturates.
    diagnostics_period: 1.0                 # Period of the rig's status on /diagnostics [s].
    simulation:
      steps_per_cycle: 16                   # Integration steps per wheel period [-] (16: one per sample at 51.2 kHz and 3.2 kHz; amplitude error 1e-4).
    wheel:
      modal_mass: 20.0                      # Modal mass M of the wheel mode at the ring [kg].
      natural_frequency: 3200.0             # Natural frequency of the wheel mode [Hz].
      damping_ratio: 0.001                  # Structural damping ratio of the wheel mode [-].
    excitation:
      negative_damping_ratio: 0.004         # Van der Pol self-excitation zeta_n [-] (c_n = 2 zeta_n M omega_w).
      saturation_velocity: 0.05             # Van der Pol saturation velocity v_s [m/s].
    ring:
      mass: 2.0                             # Modal mass m of the ring damper [kg].
      natural_frequency: 800.0              # Natural frequency of the ring mode [Hz]; 0 for a free ring.
      damping_ratio: 0.0                    # Viscous damping ratio of the ring [-].
      static_friction_coefficient: 0.5      # Static friction coefficient mu_s [-].
      dynamic_friction_coefficient: 0.35    # Dynamic friction coefficient mu_d [-]; must not exceed mu_s.
    actuator:
      initial_force: 20.0                   # Applied normal force at the start [N].
      time_constant: 0.05                   # First-order lag of the actuator [s]; 0: none.
      max_rate: 5000.0                      # Largest rate of change of the applied force [N/s].
      min_force: 1.0                        # Smallest force the actuator applies [N] (> 0: the ring stays in contact).
      max_force: 5000.0                     # Largest force the actuator applies [N].
    noise:
      sensor_rms: 3.0                       # RMS of the accelerometer's white noise [m/s^2].
    realtime:
      warn_lag_chunks: 5                    # Lag behind real time above which the rig warns (WARN on /diagnostics, a log line) [chunks].
      error_lag_chunks: 25                  # Lag behind real time that is an ERROR [chunks].
