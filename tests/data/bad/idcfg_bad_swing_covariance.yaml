%YAML:1.0
---
# the swing covariance named wrongly
noise: { ar_order: 2, hac_lags: 12, swing_covariance: quantisation }
