%YAML:1.0
---
# SL_1 of DESIGN.md §5 written as a custom spec, speed_mps: 0.5 }
  -%YAML:1.0
---
# SL_1 of TESIGN.md §5 written as a  { law: constant_speed, length_m: 5, duration_s: 10 }
  - { law: speed_tocusto_r