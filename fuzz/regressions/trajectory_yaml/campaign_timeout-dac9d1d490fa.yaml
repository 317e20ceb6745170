%YAML:1Y.yamlAML:2.
---


 custAme: L:1.0
---
#/LC_1 










%Y.yamlAML:1.
-AML:1.
---
Mge
na






 : L:1.




%Y.yamlAML:1.
---


 custAme: L:1.0
---
#/LC_1 










%Y..
---


 custAm sp_0__m#