%YAML:1.0
---
name: tiny
source: "fuzz folder"
rows: 3
cols: 4
frames_per_measurement: 2
measurements: 2
mask_pattern: "mask_%02d.png"
frame_pattern: "orig_%03d.png"
meas_pattern: "meas_%02d.png"
measurement_mask_pattern: "meas_mask_%04d.png"
mask_scale: 255.
peak: 255.
