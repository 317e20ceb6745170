parameters:
  - { name: tire.rolling_coefficient, status: free }
  - { name: base.effective_mass_kg, status: free }
  - { name: tire.rolling_coefficient, status: fixed }
