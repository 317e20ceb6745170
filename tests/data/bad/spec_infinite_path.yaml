%YAML:1.0
---
# Two straight segments of 1e308 m: the path is not finite.
type: straight
segments:
  - { law: rest_to_speed, length_m: 1e308, duration_s: 1e300, speed_mps: 0.5 }
  - { law: speed_to_rest, length_m: 1e308, duration_s: 1e300, speed_mps: 0.5 }
