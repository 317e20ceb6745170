%YAML:1.0
---
robot: skid_steer_4w
description: "Synthetic truth of datasets/robots/skid_steer_4w.yaml for the identification tests: the thesis §6.7 hypothesis (inertial parameters of body and wheels at nominal / 1.2, tire friction coefficients x2; lateral friction of slipping wheels x0.8); everything else as the nominal file."
body:
   mass_kg: 51.66666667
   yaw_inertia_kgm2: 4.583333333
   centre_height_m: 0.25
tire:
   rolling_coefficient: 0.04
   speed_coefficient_s_per_m: 0.2
wheels:
   left_front:
      type: slipping
      position_m: [ 0.3, 0.275 ]
      radius_m: 0.13
      mass_kg: 1.666666667
      spin_inertia_kgm2: 0.01666666667
      yaw_inertia_kgm2: 0.009166666667
      drive: left_front
      lateral_friction:
         coulomb_coefficient: 0.4
         viscous_Ns_per_m: 4
         smoothing_speed_mps: 0.05
   right_front:
      type: slipping
      position_m: [ 0.3, -0.275 ]
      radius_m: 0.13
      mass_kg: 1.666666667
      spin_inertia_kgm2: 0.01666666667
      yaw_inertia_kgm2: 0.009166666667
      drive: right_front
      lateral_friction:
         coulomb_coefficient: 0.4
         viscous_Ns_per_m: 4
         smoothing_speed_mps: 0.05
   left_rear:
      type: slipping
      position_m: [ -0.3, 0.275 ]
      radius_m: 0.13
      mass_kg: 1.666666667
      spin_inertia_kgm2: 0.01666666667
      yaw_inertia_kgm2: 0.009166666667
      drive: left_rear
      lateral_friction:
         coulomb_coefficient: 0.4
         viscous_Ns_per_m: 4
         smoothing_speed_mps: 0.05
   right_rear:
      type: slipping
      position_m: [ -0.3, -0.275 ]
      radius_m: 0.13
      mass_kg: 1.666666667
      spin_inertia_kgm2: 0.01666666667
      yaw_inertia_kgm2: 0.009166666667
      drive: right_rear
      lateral_friction:
         coulomb_coefficient: 0.4
         viscous_Ns_per_m: 4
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
