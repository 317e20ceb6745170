%YAML:1.0
---
# A lane change of zero length.
type: lane_change
length_m: 0
offset_m: 1
duration_s: 20
