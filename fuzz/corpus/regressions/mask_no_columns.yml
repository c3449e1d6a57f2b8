%YAML:1.0
---
cacti_mask:
   layout: shifted
   frames: 3
   rows: 1
   cols: 0
   data: !!opencv-matrix
      rows: 1
      cols: 2
      dt: u
      data: [ 1, 0 ]
