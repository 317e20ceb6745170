%YAML:1.0
---
type: lane_change
length_m: 10
offset_m: 1
duration_s: 20
speed_mps: 1
