%YAML:1.0
---
# A static scene: nothing moves, so every sub-frame is the same image. The easy case for every
# solver, and the one that shows what the sensor's noise alone costs.
name: static
source: { type: static, width: 256, height: 256, seed: 1 }
measurements: 2
frames_per_exposure: 10
mask: { design: shifted_normalized, open: 4, seed: 7 }
effects:
   - shot_noise
   - { type: read_noise, sigma_e: 3 }
