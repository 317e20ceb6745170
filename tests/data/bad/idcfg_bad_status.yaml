parameters:
  - { name: base.effective_mass_kg, status: estimated }
