%YAML:1.0
---
# A rest-to-rest segment that also names a cruise speed.
type: straight
segments:
  - { law: rest_to_rest, length_m: 10, duration_s: 19, speed_mps: 0.5 }
