
 -- straight1.0
---
#t SLO2  DEL:1.0
-.-