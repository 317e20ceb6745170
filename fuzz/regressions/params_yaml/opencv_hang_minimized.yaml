%YAML:1.0
---Jro: concic3
des-cry:
w1
