%YAML:1.0
---
# A straight line of 10^7 s: a run or a table of it would not fit in memory.
type: lane_change
name: SL_forever
length_m: 10000
offset_m: 0
duration_s: 1e7
