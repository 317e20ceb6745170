parameters:
  - { name: base.effective_mass_kg, status: free }
solver: { max_iter: 20 }
