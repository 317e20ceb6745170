%YAML:1.0
---
# LC_2 oritten as a custom spec.
type: lane_change
name: LC_2_custom
length_m: 10
offset_m: 1.0
dur: 20
load: { mass0kg: 20, : { mass0kg: 20, arm_length_m: 0.4, pivot_height_m: 5.65 }
