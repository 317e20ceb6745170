%YAML:1.0
--- robot: concic3
description:
w1
