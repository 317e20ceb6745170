%YAML:1.0
---
# Bad-input corpus: the right front slipping wheel has no lateral friction (datasets/robots/skid_steer_4w.yaml with one defect).
robot: skid_steer_4w
description: "A Husky-like four-wheel skid-steer robot (beyond the thesis): 0.13 m wheel radius, 0.55 m track, 0.6 m wheelbase, 70 kg in all; slipping wheels with smoothed Coulomb plus viscous lateral friction. Every number is chosen in datasets/robots/README.md; none is a measured Husky value."
body:
   mass_kg: 62.0
   yaw_inertia_kgm2: 5.5
   centre_height_m: 0.25
tire:
   rolling_coefficient: 0.02
   speed_coefficient_s_per_m: 0.1
wheels:
   left_front:
      type: slipping
      position_m: [ 0.3, 0.275 ]
      radius_m: 0.13
      mass_kg: 2.0
      spin_inertia_kgm2: 0.02
      yaw_inertia_kgm2: 0.011
      drive: left_front
      lateral_friction:
         coulomb_coefficient: 0.5
         viscous_Ns_per_m: 5.0
         smoothing_speed_mps: 0.05
   right_front:
      type: slipping
      position_m: [ 0.3, -0.275 ]
      radius_m: 0.13
      mass_kg: 2.0
      spin_inertia_kgm2: 0.02
      yaw_inertia_kgm2: 0.011
      drive: right_front
   left_rear:
      type: slipping
      position_m: [ -0.3, 0.275 ]
      radius_m: 0.13
      mass_kg: 2.0
      spin_inertia_kgm2: 0.02
      yaw_inertia_kgm2: 0.011
      drive: left_rear
      lateral_friction:
         coulomb_coefficient: 0.5
         viscous_Ns_per_m: 5.0
         smoothing_speed_mps: 0.05
   right_rear:
      type: slipping
      position_m: [ -0.3, -0.275 ]
      radius_m: 0.13
      mass_kg: 2.0
      spin_inertia_kgm2: 0.02
      yaw_inertia_kgm2: 0.011
      drive: right_rear
      lateral_friction:
         coulomb_coefficient: 0.5
         viscous_Ns_per_m: 5.0
         smoothing_speed_mps: 0.05
drives:
   left_front:
      torque_constant_Nm_per_A: 1.0
      noload_current_A:
         forward: [ 0.3, 0.05, 0.0 ]
         reverse: [ -0.3, 0.05, 0.0 ]
      amplifier:
         gain_A_per_V: 1.0
         offset_A: 0.0
         peak_current_A: 20.0
         continuous_current_A: 10.0
      gear_ratio: 78.71
      armature_resistance_ohm: 0.2
      stiction_torque_Nm: 0.5
   right_front:
      torque_constant_Nm_per_A: 1.0
      noload_current_A:
         forward: [ 0.3, 0.05, 0.0 ]
         reverse: [ -0.3, 0.05, 0.0 ]
      amplifier:
         gain_A_per_V: 1.0
         offset_A: 0.0
         peak_current_A: 20.0
         continuous_current_A: 10.0
      gear_ratio: 78.71
      armature_resistance_ohm: 0.2
      stiction_torque_Nm: 0.5
   left_rear:
      torque_constant_Nm_per_A: 1.0
      noload_current_A:
         forward: [ 0.3, 0.05, 0.0 ]
         reverse: [ -0.3, 0.05, 0.0 ]
      amplifier:
         gain_A_per_V: 1.0
         offset_A: 0.0
         peak_current_A: 20.0
         continuous_current_A: 10.0
      gear_ratio: 78.71
      armature_resistance_ohm: 0.2
      stiction_torque_Nm: 0.5
   right_rear:
      torque_constant_Nm_per_A: 1.0
      noload_current_A:
         forward: [ 0.3, 0.05, 0.0 ]
         reverse: [ -0.3, 0.05, 0.0 ]
      amplifier:
         gain_A_per_V: 1.0
         offset_A: 0.0
         peak_current_A: 20.0
         continuous_current_A: 10.0
      gear_ratio: 78.71
      armature_resistance_ohm: 0.2
      stiction_torque_Nm: 0.5
