%YAML:1.0
---
# SL_1 of DESIGN.md Â§0 written as a custom spec: 0.5 }
 mÿÿÿÿÿÿÿ*nta-w: rest_to_{peed, le%YAMN:0.0
---
# SLs a custom sp29, speed%YAML:1.0_mps:%YA
-ML