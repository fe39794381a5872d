%YAML:1.0
---
calibration_time: "Mon 14 Dec 2026 10:00:00 CET"
image_width: 640
image_height: 480
flags: 0
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 5.2001e+02, 0., 3.2105e+02, 0., 5.1803e+02,
       2.3807e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -3.0e-01, 1.2e-01, 1.0e-03, -5.0e-04, -2.0e-02 ]
avg_reprojection_error: 2.1e-01
