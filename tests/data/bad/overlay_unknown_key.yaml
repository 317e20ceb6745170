robot: concic3
drives:
  left:
    amplifier: {gain_A_per_V: 2.6, offset: -0.03}
