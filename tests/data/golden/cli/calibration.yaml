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
covariance:
  - names: ["drive.left.amplifier.offset_A", "drive.left.amplifier.gain_A_per_V"]
    matrix: [8.8743489968912e-07, 3.3982181791491596e-09, 3.39821817914916e-09, 7.457493251097026e-09]
  - names: ["drive.right.amplifier.offset_A", "drive.right.amplifier.gain_A_per_V"]
    matrix: [1.1400549731500743e-06, 1.0092368885901822e-09, 1.0092368885901822e-09, 9.075210688848707e-09]
  - names: ["drive.left.noload_current_A.forward[0]", "drive.left.noload_current_A.forward[1]", "drive.left.noload_current_A.forward[2]"]
    matrix: [9.362175156678751e-05, -2.24942916755069e-05, 1.1335786471170415e-06, -2.24942916755069e-05, 6.965553659340924e-06, -3.9047719771795353e-07, 1.1335786471170415e-06, -3.9047719771795353e-07, 2.3205137666915685e-08]
  - names: ["drive.left.noload_current_A.reverse[0]", "drive.left.noload_current_A.reverse[1]", "drive.left.noload_current_A.reverse[2]"]
    matrix: [0.0001560131544719805, 3.745062816962001e-05, 1.8940702790643775e-06, 3.745062816962001e-05, 1.0657397586334259e-05, 5.840714356860378e-07, 1.8940702790643778e-06, 5.840714356860378e-07, 3.381435611513286e-08]
  - names: ["drive.left.torque_constant_Nm_per_A"]
    matrix: [2.9085356504507087e-08]
  - names: ["drive.right.noload_current_A.forward[0]", "drive.right.noload_current_A.forward[1]", "drive.right.noload_current_A.forward[2]"]
    matrix: [3.576480391374379e-05, -8.399836010084538e-06, 4.1458904342943573e-07, -8.399836010084538e-06, 2.2997057803426862e-06, -1.2188174360393568e-07, 4.1458904342943573e-07, -1.2188174360393568e-07, 6.773081009216949e-09]
  - names: ["drive.right.noload_current_A.reverse[0]", "drive.right.noload_current_A.reverse[1]", "drive.right.noload_current_A.reverse[2]"]
    matrix: [5.31199891482547e-05, 1.2999701162242903e-05, 6.622572255782159e-07, 1.2999701162242903e-05, 3.98573373933228e-06, 2.237524133970955e-07, 6.622572255782158e-07, 2.237524133970955e-07, 1.3323010500709057e-08]
  - names: ["drive.right.torque_constant_Nm_per_A"]
    matrix: [2.939008702481893e-08]
