%YAML:1.0
---
type: lane_change
length_m: 10
duration_s: 20
