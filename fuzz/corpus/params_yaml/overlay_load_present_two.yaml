robot: concic3
load:
  present: 2
