parameters:
  - { name: base.effective_mass_kg }
current: tachometer
