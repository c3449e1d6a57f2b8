%YAML:1.0
---
cacti_mask:
   layout: spiral
   frames: 1
   rows: 1
   cols: 1
   data: !!opencv-matrix
      rows: 1
      cols: 1
      dt: f
      data: [ 1. ]
