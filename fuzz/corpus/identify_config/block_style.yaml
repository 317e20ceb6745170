parameters:
  - name: base.effective_mass_kg
  - name: tire.speed_coefficient_s_per_m
    status: free
solver:
  max_iterations: 20
  threads: 1
  function_tolerance: 1e-8
  gradient_tolerance: 1e-10
  parameter_tolerance: 1e-8
  linear_solver: dense_normal_cholesky
identifiability:
  max_relative_std: 0.2
  weak_relative_std: 0.05
chunk_samples: 10
wheel_difference_span: 1
min_contact_speed_mps: 0.02
