%YAML:1.0
---
type: straight
segments:
  - { law: constant_speed, length_m: 5, duration_s: 10, speed_mps: 0.7 }
