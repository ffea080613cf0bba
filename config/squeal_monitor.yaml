# Parameters of the squeal_monitor node (ROS 2 parameter-file format; the /** key applies them to a monitor of
# any name and namespace, e.g. one per wheel under ros2 launch):
#   ros2 run frictiondamper_ros squeal_monitor --ros-args --params-file config/squeal_monitor.yaml
# SI units throughout (REP-103). `ros2 param describe /squeal_monitor <name>` prints each one's description and range.
/**:                               # every node that loads the file, whatever its name and namespace
  ros__parameters:
    sample_rate: 51200.0            # [Hz] sample rate of the vibration stream (a change resets the stream)
    measured_quantity: acceleration # acceleration [m/s^2] | velocity [m/s] | displacement [m]
    channel: 0                      # channel index when the Float32MultiArray layout carries several channels
    window_size: 4096               # [samples] analysis window (80 ms at 51.2 kHz, 12.5 Hz resolution)
    hop: 2048                       # [samples] between consecutive windows (50 % overlap: 25 windows/s)
    max_chunk_size: 65536           # [samples] larger chunks are rejected as bad input
    queue_depth: 50                 # [chunks] subscription queue (read-only: fixed at start-up)
    hardware_id: ""                 # sensor or wheel id in the statuses (the launch file sets the wheel name)
    diagnostics_period: 1.0         # [s] one summary status per period on /diagnostics (per-window records: ~/windows)
    gap_tolerance: 0.05             # [s] chunk-time jump beyond the samples' duration that counts as a gap (dropouts of 3+ chunks; below that, scheduling jitter)
    sample_rate_tolerance: 0.05     # [-] observed-vs-configured sample rate mismatch that rejects windows (0: chunk-time checks off)
    timing_jitter: 0.004            # [s] +/- jitter of chunk times tolerated; a chunk 2x this off its sample count's timeline is an error
    sensor_range: 10000.0           # [measured quantity] sensor full scale (m/s^2 here, ~1000 g): samples beyond it reject the chunk
    band:
      min_frequency: 400.0          # [Hz] lower edge of the squeal search band
      max_frequency: 10000.0        # [Hz] upper edge (clipped below Nyquist)
    max_tones: 2                    # wheel modes reported per window (1 or 2)
    detection:
      on_threshold: 15.0            # [dB] tonality at or above which a window counts as squealing
      off_threshold: 10.0           # [dB] tonality below which a window counts as quiet (hysteresis)
      on_windows: 2                 # consecutive squealing windows to declare squeal
      off_windows: 3                # consecutive quiet windows to end it
    # A steel ring damper in the groove under the rim of a ~0.9 m freight/metro wheel, pressed by its own preload.
    damper:
      mass: 2.0                     # [kg] ring's modal mass
      natural_frequency: 800.0      # [Hz] ring bending mode with the wheel mode's nodal diameters
      damping_ratio: 0.01           # [-] internal damping of a steel ring
      static_friction_coefficient: 0.5   # [-] dry steel on steel
      dynamic_friction_coefficient: 0.35 # [-] gamma = 0.7 (paper, Appendix A)
      normal_force: 1500.0          # [N] contact force between ring and wheel
    growth:
      windows: 8                    # squeal windows the growth rate (slope of ln amplitude, squeal/growth_rate) is fitted over
    # Normal-force control (frictiondamper_ros/monitor/control.py): while squeal is detected, command the optimal
    # normal force on damper/normal_force_command; hold when uncertain or quiet for hold_time, then relax to min_force.
    control:
      enabled: false                # off by default: `ros2 param set /squeal_monitor control.enabled true`
      min_force: 5.0                # [N] smallest command (the command relaxes to it without squeal)
      max_force: 5000.0             # [N] largest command
      max_rate: 200.0               # [N/s] largest rate of change of the command
      gain: 1.0                     # [-] command = gain x optimal normal force
      hold_time: 0.2                # [s] without publishable squeal before relaxing
    # Calibration (frictiondamper_ros/monitor/calibration.py): after each squeal event, the ring's friction from the
    # saturated amplitude and the event's negative damping from its growth, on ~/calibration and /diagnostics.
    calibration:
      enabled: false                # off by default: `ros2 param set /squeal_monitor calibration.enabled true`
      events: 5                     # events the tracked friction coefficient is made of
      forgetting: 0.7               # [-] weight per event of age; a change beyond 3 sigma restarts the track
      apply: false                  # predictions and the command use the calibrated friction once identified
      quiet_windows: 5              # windows without a squealing tone that end an event
      delay: 2.0                    # [s] stream time after an event's end at which its calibration is applied
    # The wheel mode calibration takes as known (the wheel_rig's names).
    wheel:
      modal_mass: 20.0              # [kg] modal mass of the wheel mode at the ring
      natural_frequency: 3200.0     # [Hz]
      damping_ratio: 0.001          # [-] structural damping of the wheel mode
    excitation:
      saturation_velocity: 0.05     # [m/s] van der Pol saturation velocity of the squeal's self-excitation
