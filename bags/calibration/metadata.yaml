rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 4480000000
  starting_time:
    nanoseconds_since_epoch: 1767225600020000000
  message_count: 1125
  topics_with_message_count:
  - topic_metadata:
      name: /vibration
      type: std_msgs/msg/Float32MultiArray
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_0599f6f85b4bfca379873a0b4375a0aca022156bd2d7021275d116ed1fa8bfe0
    message_count: 225
  - topic_metadata:
      name: /damper/applied_normal_force
      type: std_msgs/msg/Float64
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a
    message_count: 225
  - topic_metadata:
      name: /rig/wheel_amplitude
      type: std_msgs/msg/Float64
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a
    message_count: 225
  - topic_metadata:
      name: /rig/frequency
      type: std_msgs/msg/Float64
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a
    message_count: 225
  - topic_metadata:
      name: /rig/ring_power
      type: std_msgs/msg/Float64
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a
    message_count: 225
  compression_format: ''
  compression_mode: ''
  relative_file_paths:
  - calibration_0.mcap
  files:
  - path: calibration_0.mcap
    starting_time:
      nanoseconds_since_epoch: 1767225600020000000
    duration:
      nanoseconds: 4480000000
    message_count: 1125
  custom_data:
    frictiondamper.truth.sample_rate: '51200.0'
    frictiondamper.truth.chunk_samples: '1024'
    frictiondamper.truth.seed: '11'
    frictiondamper.truth.initial_amplitude: 1e-10
    frictiondamper.truth.simulation.steps_per_cycle: '16'
    frictiondamper.truth.wheel.modal_mass: '20.0'
    frictiondamper.truth.wheel.natural_frequency: '3200.0'
    frictiondamper.truth.wheel.damping_ratio: '0.001'
    frictiondamper.truth.excitation.negative_damping_ratio: '0.0014'
    frictiondamper.truth.excitation.saturation_velocity: '0.05'
    frictiondamper.truth.ring.mass: '2.0'
    frictiondamper.truth.ring.natural_frequency: '800.0'
    frictiondamper.truth.ring.damping_ratio: '0.0'
    frictiondamper.truth.ring.static_friction_coefficient: '0.3'
    frictiondamper.truth.ring.dynamic_friction_coefficient: '0.21'
    frictiondamper.truth.actuator.initial_force: '100.0'
    frictiondamper.truth.actuator.time_constant: '0.05'
    frictiondamper.truth.actuator.max_rate: '5000.0'
    frictiondamper.truth.actuator.min_force: '1.0'
    frictiondamper.truth.actuator.max_force: '5000.0'
    frictiondamper.truth.noise.sensor_rms: '3.0'
    frictiondamper.truth.realtime.warn_lag_chunks: '5'
    frictiondamper.truth.realtime.error_lag_chunks: '25'
    frictiondamper.truth.diagnostics_period: '1.0'
    frictiondamper.truth.schedule: '[(2.5, 60.0)]'
  ros_distro: jazzy
