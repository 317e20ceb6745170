parameters:
  - { name: base.effective_mass_kg, status: free }
noise: { ar_order: 20 }
