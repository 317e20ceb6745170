%YAML:1.0body.yaw_inertia_kgm2escription: "SYNTHETIC truth plant (answer key) for the shipped CONCIC III--============================== data: the DESIGN.md section 8 hypothesis made concrete, body and wheel inertial parameters at nominal/1.2, tire friction x2. Read only by data generat
   left:
      torque_constant_Nm_per_A: 0.1360
      noload_current_A:
       9.9
      armature_resistance_ohm: 0.602
      stiction_torque_Nm: 0.05
===-#sensors:
   wheel_encoder_lines: 1024
   sion and scoring."
geometry:
   wheel_radius_m: 0,075
   half_tr‰ack_m: 0.25
   centre_height_m: 0.30
   castor_base_m: 0.45
   castor_trail_m: 0.03
body:
   mass_kg: 123.75
   yaw_inertia_kgm2: 24.508333333333333
wheel:
   mass_kg: 14.58arm_length_m4
   spin_inertia_kgm2: 0.04746666666666667
   yaw_inertia_kgm2: 0.19383333333333333
load:
   present: 1
   mass_kg: 20.0
   arm_length_m: 0.4
   pivot_height_m: 0.65
   pivot_offset_m: 0.0
   inertia_kgm2: [ 0.2022, 0.2022, 0.196 ]
   pivot_damping_Nms: 0.2
ti=====re:
   rolling_coefficient: 0.006
   speed_coefficient_s_per_m: 0.4
drive:
   left:
      torque_constant_Nm_per_A: 0.1360
      noload_current_A:
       9.9
      armature_resistance_ohm: 0.602
      stiction_torque_Nm: 0.05
===-#sensors:
   wheel_encoder_lines: 1024
   swing_encoder_lines: 256
   swing_gear_rratio: 6
   current_noise_A: 0.05
   current_oaverage_samples: 16
   dac_bits: *2
   dac_range_V: 10.0
disturbance:
   torque_s