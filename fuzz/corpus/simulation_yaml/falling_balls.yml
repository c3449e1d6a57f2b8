%YAML:1.0
---
# Falling balls, as in the reference paper's capture: large translation (about 60 px per exposure)
# with motion blur inside each sub-frame, seen by a noisy 12-bit sensor.
name: falling_balls
source: { type: falling_balls, width: 256, height: 256, motion_px: 60, seed: 1 }
measurements: 4
frames_per_exposure: 10
exposure_ms: 13.456
mask: { design: shifted_normalized, open: 4, seed: 7 }
sensor: { pixel_pitch_um: 4.5, bit_depth: 12, full_well_e: 10000, signal_e: 10000 }
effects:
   - shot_noise
   - { type: read_noise, sigma_e: 3 }
   - quantization
