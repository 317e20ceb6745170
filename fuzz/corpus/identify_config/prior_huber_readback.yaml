%YAML:1.0
---
description: "weighed body mass as a prior, Huber loss, read-back currents"
parameters:
  - { name: base.effective_mass_kg, status: free }
  - { name: base.effective_yaw_inertia_kgm2, status: free, value: 30 }
  - { name: body.mass_kg, status: prior, value: 123.8, std: 1.0 }
  - { name: tire.rolling_coefficient, status: fixed, value: 0.015 }
distribution: body
current: readback
residual_form: current
robust_loss: { type: huber, scale: 2.5 }
noise: { ar_order: 2, hac_lags: 0 }
