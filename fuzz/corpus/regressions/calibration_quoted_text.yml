%YAML:1.0
---
cacti_calibration:
   format: "cacti_calibration 1"
   sensor_width: 2
   sensor_height: 2
   frames: 2
   stage_step: 1.
   design_file: "design.yml"
   origin: [ 1, 0 ]
   fiducial_spacing: 8
   fiducial_arm: 2
   pitch_um: 4.5
   geometry:
      rotation_deg: 0.25
      shift_px: [ 0.5, -0.25 ]
      magnification: [ 1., 1.01 ]
      k1: 0.
   sigma:
      rotation_deg: 1.e-3
      shift_px: [ 1.e-2, 1.e-2 ]
      magnification: [ 1.e-4, 1.e-4 ]
      k1: 0.
   fit:
      final_cost: 0.125
      rms_px: 0.05
      inliers: 2
      outliers: 1
      usable: 1
      message: '"a"b"'
      residuals_px: [ 0.01, 0.02, 0.9 ]
      inlier_mask: [ 1, 1, 0 ]
   design:
      layout: shifted
      frames: 2
      rows: 3
      cols: 3
      data: !!opencv-matrix
         rows: 3
         cols: 4
         dt: u
         data: [ 1, 0, 1, 1, 0, 0, 1, 0, 1, 1, 0, 1 ]
