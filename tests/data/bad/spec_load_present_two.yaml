%YAML:1.0
---
# A load flag that is neither 0 nor 1.
type: lane_change
length_m: 10
offset_m: 1
duration_s: 20
load: { present: 2, mass_kg: 20, arm_length_m: 0.4, pivot_height_m: 0.65 }
