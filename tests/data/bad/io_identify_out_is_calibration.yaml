%YAML:1.0
---
robot: "concic3"
description: "bench calibration (wmrid calibrate) of the drives; std: standard errors from ceres::Covariance, (J^T W J)^-1 with the robust loss's IRLS weights W, scaled by the weighted residual variance s^2 = sum(w r^2) / (sum(w) - n_coef)"
drives:
  left:
    torque_constant_Nm_per_A: 0.12876708163190914
    noload_current_A:
      forward: [0.6290434235099787, 0.07344914912759265, -0.0021314562057799546]
      reverse: [-0.5976781131845588, 0.05956539746358098, 0.0014751289516259293]
    amplifier:
      gain_A_per_V: 1.2674468378852526
      offset_A: -0.010014430151004828
      peak_current_A: 24.999
  right:
    torque_constant_Nm_per_A: 0.1289931121215125
    noload_current_A:
      forward: [0.5566965486890035, 0.054482371384668334, -0.0013227581561358825]
      reverse: [-0.4749648706995531, 0.055029112586697716, 0.0012983542618068417]
    amplifier:
      gain_A_per_V: 1.2695042204985039
      offset_A: -0.057251279322541565
      peak_current_A: 24.996
std:
  drives:
    left:
      torque_constant_Nm_per_A: 0.00017054429484596395
      noload_current_A:
        forward: [0.00967583337841178, 0.002639233536339845, 0.000152332326401574]
        reverse: [0.012490522586024193, 0.003264566982975577, 0.00018388680244958545]
      amplifier:
        gain_A_per_V: 8.635677883696813e-05
        offset_A: 0.0009420376317797076
        peak_current_A: 0.002768874620973124
    right:
      torque_constant_Nm_per_A: 0.0001714353727350891
      noload_current_A:
        forward: [0.005980368208876757, 0.001516478084359509, 8.229873030136583e-05]
        reverse: [0.0072883461188567806, 0.0019964302490526136, 0.00011542534600645153]
      amplifier:
        gain_A_per_V: 9.526390023953831e-05
        offset_A: 0.0010677335684289757
        peak_current_A: 0.003055050463304164
