%YAML:1.0
---
type: straight
segments:
  - { law: rest_to_speed, length_m: 5, duration_s: 15, speed_mps: 0.5 }
