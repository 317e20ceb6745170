%YAML:1.0
---
# the closed-loop refinement named wrongly
instruments: { type: references }
