 YAML:1.0
---
# SL_1 of DESIGN.%YAML:1.0
--‘
# L:1.0
---
# SL_1 of DESIGN.%YAML:1.0
---
# LC_2 oritten as a ritten as0
---
# SL_1 of DESIGN.%YAML:1.0
--‘
# L:1.0
---
# SL_1 of DESIGN.%YAML:1.0
---
# LC_2o tirten as a ritten as a custom spec.
type: st$l a custom spec.
type: st$lanº