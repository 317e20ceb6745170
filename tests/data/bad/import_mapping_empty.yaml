%YAML:1.0
---
# Bad-input corpus: a mapping file with nothing in it.
