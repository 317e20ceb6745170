%YAML:1.0
---
# A lane change over 1e-300 s: the acceleration is not finite.
type: lane_change
name: LC_instant
length_m: 10
offset_m: 1.0
duration_s: 1e-300
