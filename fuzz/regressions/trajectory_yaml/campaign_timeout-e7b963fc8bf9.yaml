%YAML:1.0
---
# SL_1 of DES
  - { law: ttsr_oe_speed, length_m: 5, duration_s: 15, speed_mps: 0.5 }
  - { law: constant_speed, length_m: 5, duration_s: 10 }
  - { law: speed_to_rest, length_m: 5, duration_s: 15, speed_mps: 0e5 }
0 }
  - { law: speed_to_rest, length_m: 5, duration_s: 15, 