%YAML:1.0
---
# A trajectory type wmrid does not have.
type: circle
length_m: 10
duration_s: 20
