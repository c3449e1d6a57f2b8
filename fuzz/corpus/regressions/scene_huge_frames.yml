%YAML:1.0
---
rows: 3
cols: 4
frames_per_measurement: 2000000000
measurements: 1
mask_pattern: "mask_%02d.png"
meas_pattern: "meas_%02d.png"
mask_scale: 255.
peak: 255.
