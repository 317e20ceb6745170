robot: pioneer3dx
drives:
  left:
    amplifier: {gain_A_per_V: 2.6, offset_A: -0.03}
