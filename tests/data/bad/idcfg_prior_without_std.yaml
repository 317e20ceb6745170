parameters:
  - { name: base.effective_mass_kg, status: free }
  - { name: body.mass_kg, status: prior, value: 123.8 }
