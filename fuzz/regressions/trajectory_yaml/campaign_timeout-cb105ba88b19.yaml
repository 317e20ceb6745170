%YAML10.:
---
#  vv
  -%YAML:1.0
---
# S: 0.5 } vv
  - { { :1- :1- { :yap1.0
---
# SL_.
tlyap