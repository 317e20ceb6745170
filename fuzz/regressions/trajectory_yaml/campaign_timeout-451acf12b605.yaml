%YAML:1.0
---
# SL_1 of, duration_s: 10 }
 %YAML:1.0
---
# SL_1 of DESIGN.md §5ments:
  - { law: rest_to_speed, len law: s DESIGN.,  - { law: rest_to_speed, len law: s DESIGN.,