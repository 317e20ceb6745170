%YAML:1.0
---
robot: tricycle
description: "Synthetic truth of datasets/robots/tricycle.yaml for the identification tests: the thesis §6.7 hypothesis (inertial parameters of body and wheels at nominal / 1.2, tire friction coefficients x2; lateral friction of slipping wheels x0.8); everything else as the nominal file."
body:
   mass_kg: 83.33333333
   yaw_inertia_kgm2: 8.333333333
   centre_height_m: 0.30
tire:
   rolling_coefficient: 0.004
   speed_coefficient_s_per_m: 0.4
wheels:
   front:
      type: steer_drive
      position_m: [ 0.5, 0.0 ]
      radius_m: 0.1
      offset_m: 0.05
      drive: front_drive
      steer: front_steer
   right:
      type: fixed
      position_m: [ -0.3, -0.3 ]
      radius_m: 0.1
   left:
      type: fixed
      position_m: [ -0.3, 0.3 ]
      radius_m: 0.1
drives:
   front_drive:
      torque_constant_Nm_per_A: 0.129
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
   front_steer:
      torque_constant_Nm_per_A: 0.05
      noload_current_A:
         forward: [ 0.3, 0.05, 0.0 ]
         reverse: [ -0.3, 0.05, 0.0 ]
      amplifier:
         gain_A_per_V: 1.0
         offset_A: 0.0
         peak_current_A: 25.0
         continuous_current_A: 12.5
      gear_ratio: 9.9
      armature_resistance_ohm: 0.602
      stiction_torque_Nm: 0.05
