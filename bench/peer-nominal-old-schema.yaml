%YAML:1.0
---
# The CONCIC III nominal model (datasets/concic3/nominal.yaml) in the parameter schema before the
# robot-description one, for the scipy peer (../shared/peer/peer_id.py reads only that schema).
# bench/peer-ratio.sh checks that 'wmrid convert-params' of this file gives the shipped model.
robot: concic3
description: "CONCIC III nominal parameters: thesis App. B and C, with the documented choices of datasets/concic3/README.md"
geometry:
   wheel_radius_m: 0.075
   half_track_m: 0.25
   centre_height_m: 0.30
   castor_base_m: 0.45
   castor_trail_m: 0.03
body:
   mass_kg: 148.5
   yaw_inertia_kgm2: 29.41
wheel:
   mass_kg: 17.5
   spin_inertia_kgm2: 0.05696
   yaw_inertia_kgm2: 0.2326
load:
   present: 1
   mass_kg: 20.0
   arm_length_m: 0.4
   pivot_height_m: 0.65
   pivot_offset_m: 0.0
   inertia_kgm2: [ 0.2022, 0.2022, 0.196 ]
   pivot_damping_Nms: 0.2
tire:
   rolling_coefficient: 0.002
   speed_coefficient_s_per_m: 0.2
drive:
   left:
      torque_constant_Nm_per_A: 0.1290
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
      torque_constant_Nm_per_A: 0.1290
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
   torque_std_Nm: 0.0
   correlation_time_s: 0.05
control:
   period_s: 0.1
