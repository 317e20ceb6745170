parameters:
  - { name: body.mass_kg, status: prior, value: 123.8, std: -1.0 }
