%YAML:1.0
---
cacti_calibration:
   format: "cacti_calibration 1"
   sensor_width: 2
   sensor_height: 1
   frames: 2
   stage_step: 1.
   design_file: ""
   origin: [ 0, 0 ]
   fiducial_spacing: 0
   fiducial_arm: 0
   pitch_um: 0.
   geometry:
      rotation_deg: 0.
      shift_px: [ 0., 0. ]
      magnification: [ 1., 1. ]
      k1: 0.
   sigma:
      rotation_deg: 0.
      shift_px: [ 0., 0. ]
      magnification: [ 0., 0. ]
      k1: 0.
   fit:
      final_cost: 0.
      rms_px: 0.
      inliers: 0
      outliers: 0
      usable: 0
      message: ""
      residuals_px: []
      inlier_mask: []
   measured:
      layout: stack
      frames: 2
      rows: 1
      cols: 2
      data: !!opencv-matrix
         rows: 2
         cols: 2
         dt: f
         data: [ 0.5, 1., 0., 0.75 ]
