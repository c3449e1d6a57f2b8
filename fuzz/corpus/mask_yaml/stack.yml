%YAML:1.0
---
cacti_mask:
   layout: stack
   frames: 2
   rows: 2
   cols: 3
   data: !!opencv-matrix
      rows: 4
      cols: 3
      dt: f
      data: [ 1., 0., 1., 0., 1., 0., 0., 0., 1., 1., 1., 0. ]
