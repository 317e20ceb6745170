# Bad-input corpus: a calibration output of the old parameter schema (drive.<side>.*).
robot: concic3
drive:
  left:
    amplifier: {gain_A_per_V: 1.2674, offset_A: -0.01}
