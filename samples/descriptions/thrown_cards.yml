%YAML:1.0
---
# A deck of cards thrown apart: rotation and arbitrary motion. The mask sits slightly off the pixel
# grid and the stage moves continuously, so reconstructing with ideal_mask.yml shows model mismatch.
name: thrown_cards
source: { type: thrown_cards, width: 256, height: 256, motion_px: 30, seed: 1 }
measurements: 4
frames_per_exposure: 10
mask: { design: shifted_normalized, open: 4, seed: 7 }
effects:
   - { type: mask_misregistration, rotation_deg: 0.1, shift_um: [ 1.5, 0.5 ], magnification: 1.002 }
   - mask_motion_blur
