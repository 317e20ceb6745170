robot: concic3
drive:
  left:
    amplifier: {gain_A_per_V: 2.6, : -0.03}
