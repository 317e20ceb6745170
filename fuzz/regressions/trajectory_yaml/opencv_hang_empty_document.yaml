%YAML:1.0
---
# _ SLo1f DESIGN.md §5 wri_s: 15, speed_mps: 0.5 }
  ...- { law: constant_speed, length_m: 5, duration_s: 10 }
  - { lwpes :aed_to_rest, length_m: 5, duration_s: 15, speed_mps: 0.5 }
