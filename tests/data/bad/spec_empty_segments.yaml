%YAML:1.0
---
# A straight trajectory without segments.
type: straight
segments: []
