# The old schema of a calibration output (drive.*): rejected, with the new names.
robot: "concic3"
drive:
  left:
    amplifier: {gain_A_per_V: 2.61, offset_A: -0.035}
std:
  drive:
    left:
      amplifier: {gain_A_per_V: 0.004, offset_A: 0.002}
