%YAML:1.0
---
cacti_mask:
   layout: stack
   frames: 65536
   rows: 65536
   cols: 1
   data: !!opencv-matrix
      rows: 1
      cols: 1
      dt: u
      data: [ 1 ]
