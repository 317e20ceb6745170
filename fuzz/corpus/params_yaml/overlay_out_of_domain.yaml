robot: concic3
tire:
  rolling_coefficient: -0.5
