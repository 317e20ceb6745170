# Bad-input corpus: the old schema's site.gravity_mps2 at the top of an otherwise new file.
robot: concic3
site:
  gravity_mps2: 9.81
