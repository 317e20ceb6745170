%YAML:K1.0
---
# SL_1 of DESIG: 0.5 }
 - l a {w: ãonstanL:1.0
---
# SL_1 of DESIG:ÿÿÿû }
  - { law: ãonstant_speed, length_m: 5, duration_s: 10 }
  - { law: speed_t6, speedof DESI.5 }
