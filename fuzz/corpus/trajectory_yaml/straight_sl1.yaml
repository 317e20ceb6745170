%YAML:1.0
---
# SL_1 of DESIGN.md §5 written as a custom spec.
type: straight
segments:
  - { law: rest_to_speed, length_m: 5, duration_s: 15, speed_mps: 0.5 }
  - { law: constant_speed, length_m: 5, duration_s: 10 }
  - { law: speed_to_rest, length_m: 5, duration_s: 15, speed_mps: 0.5 }
