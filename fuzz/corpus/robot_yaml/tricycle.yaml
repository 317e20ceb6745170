%YAML:1.0
---
robot: tricycle
description: "Thesis §3.5.1 (Table 3.11): a steer-drive unit with its steer axis at (l, 0) and trail d, castors without swivel at (-c, +-b); massless units, D at G. The thesis gives symbols only; the numbers are chosen in datasets/robots/README.md."
body:
   mass_kg: 100.0
   yaw_inertia_kgm2: 10.0
   centre_height_m: 0.30
tire:
   rolling_coefficient: 0.002
   speed_coefficient_s_per_m: 0.2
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
