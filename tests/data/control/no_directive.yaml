type: lane_change
length_m: 10
offset_m: 1
duration_s: 20
