%YAML:1.0
---
# Bad-input corpus: no tire section, shared or per unit.
robot: differential_drive
description: "Thesis §3.5.2 (Table 3.16): drive-only wheels at (0, +-b), castors with swivel at (+-l, 0), trail d, no load. The thesis gives symbols only; the numbers are CONCIC III's nominal ones (datasets/robots/README.md)."
body:
   mass_kg: 148.5
   yaw_inertia_kgm2: 29.41
   centre_height_m: 0.30
wheels:
   left:
      type: drive
      position_m: [ 0.0, 0.25 ]
      radius_m: 0.075
      mass_kg: 17.5
      spin_inertia_kgm2: 0.05696
      yaw_inertia_kgm2: 0.2326
      drive: left
   right:
      type: drive
      position_m: [ 0.0, -0.25 ]
      radius_m: 0.075
      mass_kg: 17.5
      spin_inertia_kgm2: 0.05696
      yaw_inertia_kgm2: 0.2326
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
drives:
   left:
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
   right:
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
