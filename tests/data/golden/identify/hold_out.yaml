%YAML:1.0
---
robot: "concic3"
description: "identified by wmrid identify (equation error); base values distributed by 'scale'"
body:
  mass_kg: 123.4823480283982
  yaw_inertia_kgm2: 24.56536854005149
  centre_height_m: 0.3
  centre_of_mass_m: [0.0, 0.0, 0.0]
tire:
  rolling_coefficient: 0.003981891860505416
  speed_coefficient_s_per_m: 0.40570422605701434
wheels:
  left:
    type: "drive"
    position_m: [0.0, 0.25]
    radius_m: 0.075
    mass_kg: 14.551791855198443
    spin_inertia_kgm2: 0.047364003661263046
    yaw_inertia_kgm2: 0.19428441762720083
    drive: "left"
  right:
    type: "drive"
    position_m: [0.0, -0.25]
    radius_m: 0.075
    mass_kg: 14.551791855198443
    spin_inertia_kgm2: 0.047364003661263046
    yaw_inertia_kgm2: 0.19428441762720083
    drive: "right"
  front:
    type: "castor"
    position_m: [0.45, 0.0]
    radius_m: 0.075
    offset_m: 0.03
  rear:
    type: "castor"
    position_m: [-0.45, 0.0]
    radius_m: 0.075
    offset_m: 0.03
load:
  present: true
  mass_kg: 20.155885683404104
  arm_length_m: 0.39690786139174167
  pivot_height_m: 0.65
  pivot_offset_m: 0.0
  inertia_kgm2: [0.2269254076030407, 0.2022, 0.196]
  pivot_damping_Nms: 0.20076081264345383
drives:
  left:
    torque_constant_Nm_per_A: 0.12876708163190914
    noload_current_A:
      forward: [0.6290434235099787, 0.07344914912759265, -0.0021314562057799546]
      reverse: [-0.5976781131845588, 0.05956539746358098, 0.0014751289516259293]
    amplifier:
      gain_A_per_V: 1.2674468378852526
      offset_A: -0.010014430151004828
      peak_current_A: 24.999
      continuous_current_A: 12.5
    gear_ratio: 9.9
    armature_resistance_ohm: 0.602
    stiction_torque_Nm: 0.05
  right:
    torque_constant_Nm_per_A: 0.1289931121215125
    noload_current_A:
      forward: [0.5566965486890035, 0.054482371384668334, -0.0013227581561358825]
      reverse: [-0.4749648706995531, 0.055029112586697716, 0.0012983542618068417]
    amplifier:
      gain_A_per_V: 1.2695042204985039
      offset_A: -0.057251279322541565
      peak_current_A: 24.996
      continuous_current_A: 12.5
    gear_ratio: 9.9
    armature_resistance_ohm: 0.602
    stiction_torque_Nm: 0.05
sensors:
  wheel_encoder_lines: 1024.0
  swing_encoder_lines: 256.0
  swing_gear_ratio: 6.0
  current_noise_A: 0.05
  current_average_samples: 16.0
  dac_bits: 12.0
  dac_range_V: 10.0
disturbance:
  torque_std_Nm: 0.0
  correlation_time_s: 0.05
control:
  period_s: 0.1
std:
  tire:
    rolling_coefficient: 1.8422198369667603e-05
    speed_coefficient_s_per_m: 0.008715685939853177
  load:
    mass_kg: 0.23959475333473276
    pivot_damping_Nms: 0.0012276408941012044
