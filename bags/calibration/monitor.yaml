# The monitor's configuration for bags/calibration: the ring's friction left at the usual 0.5 / 0.35 (the rig's
# is 0.30 / 0.21); the wheel mode as the rig's (wheel.* and excitation.saturation_velocity are calibration's).
/**:
  ros__parameters:
    damper:
      mass: 2.0
      natural_frequency: 800.0
      damping_ratio: 0.0
      static_friction_coefficient: 0.5
      dynamic_friction_coefficient: 0.35
      normal_force: 100.0
    wheel:
      modal_mass: 20.0
      natural_frequency: 3200.0
      damping_ratio: 0.001
    excitation:
      saturation_velocity: 0.05
