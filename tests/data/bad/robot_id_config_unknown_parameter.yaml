%YAML:1.0
---
# An identification config for datasets/robots/tricycle.yaml naming a parameter the tricycle does not have (no load).
parameters:
  - { name: "body.mass_kg", status: free }
  - { name: "load.mass_kg", status: free }
