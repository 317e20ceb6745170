%YAML:1.0
---
 DESIGN.%YAML:1.0
--‘
# L:# SL_1 of DESIGN.%a# SL_1 of DESI SL_1 of DESIGN.%YAML:1.0
--‘
# L:#of DESIGN.%YAML:1.0
--‘
# L:# SL_1 of DESIGGN.%YAML:1.0
--‘
# L:#of DESIGN.%YAML:1.0
--‘
# L:# SL_1 of DESIGN.%a ritten as a custom spec.
type: st$l a