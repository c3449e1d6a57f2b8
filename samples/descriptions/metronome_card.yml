%YAML:1.0
---
# A playing card on a metronome, as in the reference paper: small translation, about 15 px per
# exposure. Noiseless: the coded images are exactly those of the sensing operator.
name: metronome_card
source: { type: playing_card, width: 256, height: 256, motion_px: 15, seed: 1 }
measurements: 4
frames_per_exposure: 10
mask: { design: shifted_normalized, open: 4, seed: 7 }
