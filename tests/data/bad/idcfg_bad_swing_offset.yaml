%YAML:1.0
---
# a misspelt swing_offset choice
swing_offset: per-run
