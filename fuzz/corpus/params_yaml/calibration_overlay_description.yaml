# A partial file as calibration writes it: only the keys it fitted, with their std.
robot: "concic3"
drives:
  left:
    amplifier: {gain_A_per_V: 2.61, offset_A: -0.035}
std:
  drives:
    left:
      amplifier: {gain_A_per_V: 0.004, offset_A: 0.002}
