%YAML:1.0
---
cacti_mask:
   layout: shifted
   frames: 3
   rows: 2
   cols: 2
   data: !!opencv-matrix
      rows: 2
      cols: 4
      dt: u
      data: [ 1, 0, 0, 1, 0, 1, 1, 0 ]
