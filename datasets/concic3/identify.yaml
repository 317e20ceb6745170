%YAML:1.0
---
# Default config of `wmrid identify` (the same as wmrid::id::DefaultConfig()).
description: "identifiable set of DESIGN.md section 3: base combinations, tire friction, load"
# Each parameter: a scalar schema name of DESIGN.md section 3 or a base.* combination;
# status free | fixed | prior; value: start (free), held value (fixed) or prior mean; std: prior sigma.
# Not listed: held at the --params (+ --calibration) value. K_t, amplifier lines and no-load
# curves come from the calibration file: the currents cannot separate K_t from the masses.
parameters:
  - { name: base.effective_mass_kg, status: free }
  - { name: base.effective_yaw_inertia_kgm2, status: free }
  - { name: tire.rolling_coefficient, status: free }
  - { name: tire.speed_coefficient_s_per_m, status: free }
  - { name: load.mass_kg, status: free }
  - { name: base.load_first_moment_kgm, status: free }
  - { name: load.pivot_damping_Nms, status: free }
  # The load's equation is homogeneous in (F, J, c): only F/J (the pendulum frequency) and c/J are
  # excited, so J is held at its --params value.
  - { name: base.load_swing_inertia_kgm2, status: fixed }
  # A weighed mass would enter as a prior, e.g.
  # - { name: body.mass_kg, status: prior, value: 123.8, std: 1.0 }
# How a base value is spread over the physical parameters of the written file:
# scale: m_D, m_w, I2w by one factor (M11), then I3D, I1w by one factor (M22); body: the body absorbs it.
distribution: scale
# dac: I = clamp(g V + o) from the calibrated line; readback: the logged current
current: dac
# acceleration (ForwardDynamics) | current (InverseDynamics)
residual_form: acceleration
# reference: instrumental variables after the least-squares fit, from the logs' references (closed
# loop) and the model's swing (the swing encoder's quantization); logs without reference columns
# instrument their wheel rows themselves | none: least squares only
instruments: { type: reference, iterations: 20 }
# wheel accelerations by second differences over +-3 periods
wheel_difference_span: 3
# wheel rows used only while every wheel rolls faster than this
min_contact_speed_mps: 0.01
# AR order of an optional whitening pass (0: none); rows of the sandwich covariance's flat-top kernel
# swing_covariance: quantization (the swing rows' part of it from the swing encoder's step: sigma
# 0.93-0.94 of the spread over 50 seeds) | kernel (their scores, Bartlett: 3-4x too wide)
noise: { ar_order: 2, hac_lags: 12, swing_covariance: quantization }
# per_run: a constant offset of each run's logged swing angle (the encoder's zero; the floor
# quantization, half a count low) estimated beside the parameters | none: the logged angle is the angle
swing_offset: per_run
# include: the calibration file's covariance of the drive constants goes into sigma (std = hypot of
# the fit's and the calibration's part, S Sigma_c S' with S the estimates' sensitivity to them;
# a calibration without one is warned: calibration_covariance_missing) | ignore: the fit's sigma alone
calibration_covariance: include
# none | huber | cauchy (scale in whitened units)
robust_loss: { type: none, scale: 3.0 }
identifiability: { max_relative_std: 0.10, weak_relative_std: 0.03 }
# The verdict: a fitted run's whitened residual rms above max_whitened_rms or lag-1 autocorrelation
# beyond +-max_lag1_autocorrelation, or a validated channel's fit below min_validation_fit_percent,
# fails the model adequacy gate: exit 3 (on_failure: error) or warnings (warn). A mean read-back
# current off the calibrated DAC line by more than max_readback_offset_A (and 5 of its sigma) is warned.
adequacy: { max_whitened_rms: 2.0, max_lag1_autocorrelation: 0.6, min_validation_fit_percent: 0, max_readback_offset_A: 0.05, on_failure: error }
chunk_samples: 50
# dense_normal_cholesky: the normal equations of the 8 columns (Ceres's choice for many rows and few
# parameters; the same estimates as dense_qr to 9 digits, 1-hour log 3.6 s against 4.1 s)
solver: { max_iterations: 50, threads: 2, linear_solver: dense_normal_cholesky }
# Output error (--method output-error; identification/include/wmrid/identification/output_error.hpp):
# shooting segments of 10 periods, 1 RK4 step per period (4 at rest), the floor disturbance as
# process noise (its std per wheel estimated from the residuals, starting at 0.01 N m, re-estimated
# twice after one solver iteration each), defect std beyond it 1e-5 rad and 1e-4 rad/s.
output_error:
  segment_samples: 10
  substeps: 1
  linear_solver: sparse_schur
  noise: process
  disturbance_std_Nm: 0.01
  disturbance_passes: 2
  disturbance_pass_iterations: 1
  continuity_angle_std_rad: 1e-5
  continuity_rate_std_radps: 1e-4
