%YAML:1.0
image_width: 512
image_height: 512
distortion_model: fisheye
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 300., 0., 255.5, 0., 300., 255.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 4
   cols: 1
   dt: d
   data: [ 0.0034823894, 0.00071503484, -0.0020532361, 0.00020293673 ]
