# A wheel-rig run for calibration: the rig's ring friction (mu_s = 0.30) and self-excitation (zeta_n = 0.0014) are
# not the monitor's configuration (bags/calibration/monitor.yaml: mu_s = 0.5, zeta_n unknown). Onset at 100 N, a plateau, the force lowered to
# 60 N at 2.5 s, a second plateau. The truth is in metadata.yaml's custom_data (frictiondamper.truth.*).
# Recorded by (ROS-free; the same rig core as the wheel_rig node):
#   python -c "from frictiondamper_ros.scenario.rig_recording import record_scenario; record_scenario('bags/calibration/scenario.yaml', 'bags/calibration', overwrite=True)"
name: calibration
duration: 4.5           # [s]
schedule:               # [[time s, commanded force N], ...] after the initial force
  - [2.5, 60.0]
rig:                    # wheel_rig parameters (the rest: their defaults, the reference wheel and ring)
  seed: 11
  initial_amplitude: 1.0e-10
  excitation: {negative_damping_ratio: 0.0014, saturation_velocity: 0.05}
  ring: {static_friction_coefficient: 0.3, dynamic_friction_coefficient: 0.21}
  actuator: {initial_force: 100.0}
  noise: {sensor_rms: 3.0}
