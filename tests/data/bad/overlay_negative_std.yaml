robot: concic3
drives:
  left:
    amplifier: {gain_A_per_V: 2.6}
std:
  drives:
    left:
      amplifier: {gain_A_per_V: -0.01}
