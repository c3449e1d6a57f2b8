%YAML:1.0
---
cacti_mask: 3
