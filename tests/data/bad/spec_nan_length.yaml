%YAML:1.0
---
type: lane_change
length_m: .nan
offset_m: 1
duration_s: 20
