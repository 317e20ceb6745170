%YAML:1.0
---
# A lane change with an infinite lateral offset.
type: lane_change
length_m: 10
offset_m: .inf
duration_s: 20
