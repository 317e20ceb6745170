%YAML:1.0
---
# LC_2 of DESIGN.md §5 written as a custom spec.
type: lane_change
name: LC_2_custom
length_m: 10
offset_m: 1.0
duration_s: 20
load: { mass_kg: 20, arm_length_m: 0.4, pivot_height_m: 0.65 }
