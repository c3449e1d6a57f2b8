%YAML:1.0
---
# Every key a simulation description takes, with every effect switched on at a plausible value for
# the reference camera (4.5 um pixels, 12-bit ADC, T = 10 in a 13.456 ms exposure).
# Delete an effect's entry to switch it off: an effect that is not listed is never computed.
# doc/simulation.md explains each key; cacti_simulate --description all_effects.yml --out DIR runs it.
name: all_effects
source:
   # playing_card | falling_balls | thrown_cards | static | video | scene_folder
   type: playing_card
   width: 256
   height: 256
   # built-in scenes: the fastest motion over one exposure, in pixels
   motion_px: 15
   # built-in scenes: the texture's seed
   seed: 1
# exposures to simulate
measurements: 4
# T
frames_per_exposure: 10
# one exposure; a sub-frame lasts exposure_ms / T
exposure_ms: 13.456
# the data range of the scene's frames
peak: 255
mask:
   # slm_random | slm_normalized | shifted_random | shifted_normalized
   design: shifted_normalized
   # normalized designs: P, the sub-frames each pixel is open
   open: 4
   # random designs: open where an N(0,1) draw exceeds it
   threshold: 0
   seed: 7
   # point samples per pixel and axis when a mask effect renders the mask
   area_samples: 4
sensor:
   # converts the effects' micrometres into pixels
   pixel_pitch_um: 4.5
   # quantization: 2^bits - 1 codes span the full well
   bit_depth: 12
   # saturation and the ADC's range, in electrons
   full_well_e: 10000
   # electrons an always-open pixel collects from a `peak` scene in one exposure
   signal_e: 10000
# noise and jitter; exposure k draws from its own stream
seed: 1
effects:
   # open lines every 32 rows, crossed by bars
   - { type: fiducials, every_rows: 32, arm: 2 }
   - { type: mask_misregistration, rotation_deg: 0.2, shift_um: [ 2.0, -1.0 ], magnification: [ 1.004, 0.997 ] }
   # Gaussian PSF of the printed edges
   - { type: mask_fabrication_blur, sigma_um: 1.0 }
   # the stage moves while a sub-frame integrates
   - { type: mask_motion_blur, samples_per_subframe: 8 }
   # rms timing error of each trigger pulse
   - { type: stage_jitter, sigma_us: 30 }
   # Poisson, in electrons
   - shot_noise
   # the well clips at full_well_e
   - saturation
   # Gaussian, e- rms
   - { type: read_noise, sigma_e: 3 }
   # the ADC rounds to bit_depth bits
   - quantization
