%YAML:1.0
---
cacti_mask:
   frames: 3
   :rows 2
