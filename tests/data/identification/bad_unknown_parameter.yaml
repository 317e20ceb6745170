parameters:
  - { name: base.effective_mass_kg, status: free }
  - { name: body.masss_kg, status: free }
