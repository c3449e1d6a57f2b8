%YAML:1.0
---
name: tiny
source: "fuzz folder"
rows: 3
cols: 4
frames_per_measurement: 2
measurements: 1
mask_pattern: "mask_%02d.png"
meas_pattern: "meas_%02d.png"
mask_scale: 1.
peak: 255.
