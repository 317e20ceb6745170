%YAML:1.0
---
type: straight
segments:
  - { law: rest_to_rest, length_m: 5, duration: 15 }
