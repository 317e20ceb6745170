%YAML:1.0
---
parameters:
  - { name: load.mass_kg, status: free }
  - { name: load.pivot_damping_Nms, status: free }
output_error:
  segment_samples: 20
  substeps: 4
  linear_solver: sparse_normal_cholesky
  continuity_angle_std_rad: 2e-4
  continuity_rate_std_radps: 1e-2
robust_loss: { type: cauchy }
