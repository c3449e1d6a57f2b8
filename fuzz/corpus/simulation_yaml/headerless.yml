name: card
source: { type: playing_card }
frames_per_exposure: 8
mask: { design: slm_random, threshold: 0.5, seed: 4294967297 }
effects: [ fiducials, { type: mask_misregistration, rotation_deg: 1, shift_um: 2, magnification: [ 1, 1.01 ] } ]
