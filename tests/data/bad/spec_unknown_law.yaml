%YAML:1.0
---
type: straight
segments:
  - { law: teleport, length_m: 5, duration_s: 15 }
