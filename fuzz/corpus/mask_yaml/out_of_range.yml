%YAML:1.0
---
cacti_mask:
   layout: stack
   frames: 1
   rows: 1
   cols: 2
   data: !!opencv-matrix
      rows: 1
      cols: 2
      dt: f
      data: [ 2., -1. ]
