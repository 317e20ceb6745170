%YAML:1.0
---
robot: concic3
description: "SYNTHETIC truth plant (answer key) for the shipped CONCIC III data: the DESIGN.md section 8 hypothesis made concrete, body and wheel inertial parameters at nominal/1.2, tire friction x2. Read only by data generation and scoring."
body:
   mass_kg: 123.75
   yaw_inertia_kgm2: 24.508333333333333
   centre_height_m: 0.30
tire:
   rolling_coefficient: 0.006
   speed_coefficient_s_per_m: 0.4
wheels:
   left:
      type: drive
      position_m: [ 0.0, 0.25 ]
      radius_m: 0.075
      mass_kg: 14.583333333333334
      spin_inertia_kgm2: 0.04746666666666667
      yaw_inertia_kgm2: 0.19383333333333333
      drive: left
   right:
      type: drive
      position_m: [ 0.0, -0.25 ]
      radius_m: 0.075
      mass_kg: 14.583333333333334
      spin_inertia_kgm2: 0.04746666666666667
      yaw_inertia_kgm2: 0.19383333333333333
      drive: right
   front:
      type: castor
      position_m: [ 0.45, 0.0 ]
      radius_m: 0.075
      offset_m: 0.03
   rear:
      type: castor
      position_m: [ -0.45, 0.0 ]
      radius_m: 0.075
      offset_m: 0.03
load:
   present: 1
   mass_kg: 20.0
   arm_length_m: 0.4
   pivot_height_m: 0.65
   pivot_offset_m: 0.0
   inertia_kgm2: [ 0.2022, 0.196 ]
   pivot_damping_Nms: 0.2
drives:
   left:
      torque_constant_Nm_per_A: 0.1360
      noload_current_A:
         forward: [ 0.6232, 0.0737, -0.0021 ]
         reverse: [ -0.5951, 0.0599, 0.0015 ]
      amplifier:
         gain_A_per_V: 1.2675
         offset_A: -0.0094
         peak_current_A: 25.0
         continuous_current_A: 12.5
      gear_ratio: 9.9
      armature_resistance_ohm: 0.602
      stiction_torque_Nm: 0.05
   right:
      torque_constant_Nm_per_A: 0.1360
      noload_current_A:
         forward: [ 0.5476, 0.0561, -0.0014 ]
         reverse: [ -0.4798, 0.0547, 0.0013 ]
      amplifier:
         gain_A_per_V: 1.2695
         offset_A: -0.0584
         peak_current_A: 25.0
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
   dac_range_V: 10.0
disturbance:
   torque_std_Nm: 0.03
   correlation_time_s: 0.5
control:
   period_s: 0.1
