%YAML:1.0
---
# SL_1 of DEллллллллллллллллллллллллллллллллллллs: 0.5 }
  - { law: speed_to_r 30,tion_s: 10 }
 5 }
  - { law: speed_to_rest, length_m: 5, duration_s> 13, speed_mps: 0.5 }
