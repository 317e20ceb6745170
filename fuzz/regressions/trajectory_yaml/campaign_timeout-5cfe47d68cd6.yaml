%YAML:1%YAML:1.0
---
# SL_ aw: rest_to_speed, length_m:25, duration_s: 30, speed_mps: 0.5 }
  - { law: speed_to_rest, length_m: 25, duration_s: 30, speed_mps: 0.5 }
5 }
  - { law: speed_to_rest, length_m: 25, duration_s: 30, speed_mps: 0.5 }
