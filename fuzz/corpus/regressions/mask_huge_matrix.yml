%YAML:1.0
---
cacti_mask:
   layout: stack
   frames: 1
   rows: 100000
   cols: 100000
   data: !!opencv-matrix
      rows: 100000
      cols: 100000
      dt: u
      data: [ 1 ]
