# A complete CONCIC III parameter file for the datasets tests, in the robot-description schema
# (datasets/robots/README.md): every key. Hand-written, without a %YAML directive, with comments
# and flow maps; the values are CONCIC III-like, not the shipped set (params_old_schema.yaml holds
# the same values in the old schema).
robot: "concic3"
description: "datasets test fixture"
body: {mass_kg: 148.5, yaw_inertia_kgm2: 29.41, centre_height_m: 0.3}
tire:
  rolling_coefficient: 0.015
  speed_coefficient_s_per_m: 0.05
wheels:
  left:
    type: drive
    position_m: [0, 0.25]
    radius_m: 0.075
    mass_kg: 12.1
    spin_inertia_kgm2: 0.35
    yaw_inertia_kgm2: 0.05
    drive: left
  right:
    type: drive
    position_m: [0, -0.25]
    radius_m: 0.075
    mass_kg: 12.1
    spin_inertia_kgm2: 0.35
    yaw_inertia_kgm2: 0.05
    drive: right
  front: {type: castor, position_m: [0.4, 0], radius_m: 0.075, offset_m: 0.03}   # swivel castor
  rear: {type: castor, position_m: [-0.4, 0], radius_m: 0.075, offset_m: 0.03}
load:
  present: true
  mass_kg: 20
  arm_length_m: 0.4
  pivot_height_m: 0.65
  pivot_offset_m: 0
  inertia_kgm2: [0.05, 0.05, 0.01]
  pivot_damping_Nms: 0.1
drives:
  left:
    torque_constant_Nm_per_A: 1.2
    noload_current_A:
      forward: [0.52, 0.031, -0.0004]
      reverse: [-0.5, 0.03, 0.0003]
    amplifier: {gain_A_per_V: 2.5, offset_A: 0.02, peak_current_A: 25, continuous_current_A: 12.5}
    gear_ratio: 9.9
    armature_resistance_ohm: 0.602
    stiction_torque_Nm: 0.05
  right:
    torque_constant_Nm_per_A: 1.2
    noload_current_A:
      forward: [0.55, 0.029, -0.0003]
      reverse: [-0.53, 0.028, 0.0004]
    amplifier:
      gain_A_per_V: 2.48
      offset_A: -0.01
      peak_current_A: 25
      continuous_current_A: 12.5
    gear_ratio: 9.9
    armature_resistance_ohm: 0.602
    stiction_torque_Nm: 0.05
sensors:
  wheel_encoder_lines: 1024
  swing_encoder_lines: 256
  swing_gear_ratio: 6
  current_noise_A: 0.05
  current_average_samples: 16
  dac_bits: 12
  dac_range_V: 10
disturbance:
  torque_std_Nm: 0.2
  correlation_time_s: 0.5
control:
  period_s: 0.1
std:
  body:
    mass_kg: 0.15
  load:
    inertia_kgm2: [0.001, 0.002, 0.003]
