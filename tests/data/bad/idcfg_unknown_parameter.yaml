%YAML:1.0
---
parameters:
  - { name: base.effective_mass_kg, status: free }
  - { name: body.colour, status: free }
